"""The report text of one DEM pair (Figs. 6-8): its measures as tables and lines of facts.

Every function takes what :mod:`replication.figures.dem_pair_figure` loaded (a pair dataset,
its ``agreement``, its seeds' pairs, the tier's run specs) and returns Markdown lines; the
reductions are ``replication.dem``'s, the tables :func:`replication.report.markdown.table`'s.
What the measures mean and why they are there: ``docs/reading_the_report.md``.
"""
from __future__ import annotations

from replication.datasets import engine_of, spec_of
from replication.dem import clearance, overlap, pair_summary, statistics
from replication.dem.agreement import phase_means

from .markdown import table

#: Where a report section points for how to read a pair's measures.
DOCS = "docs/reading_the_report.md#figs-6-8-one-dem-pair"
#: [-] parts of the half turn in a pair's own phase table, and in its seeds' phase curves
PHASE_PARTS = 6
SEED_PHASE_PARTS = 12
#: What ``hub_gap`` gives, in the words of a report.
HUB_GAP_WORDS = ("z_b/L - z_s/L over the sixths of the half turn, lowest to highest (negative: "
                 "the big bar rides lower)")
#: Where each engine holds a bed at rest: a step of its own in YADE, the builder's last phase in
#: LAMMPS.
HOLD_SCRIPTS = {"yade": "`yade_scripts/rest_bed.py`",
                "lammps": "the hold phase of `lammps_scripts/build_bed.py`"}


def gap_text(lo: float, hi: float) -> str:
    """A range of hub gaps (``pair_summary.hub_gaps``), "lowest to highest"."""
    return f"{lo:+.3f} to {hi:+.3f}"


def hub_gap(ds) -> str:
    """The big hub's height less the small one's, z/L, over the sixths of the half turn of the
    steady window (``pair_summary.hub_gaps``): "lowest to highest" as markdown text."""
    return gap_text(*pair_summary.hub_gaps(ds))


def window_line(agr: dict) -> str:
    """The steady window of ``agr`` (``agreement``) and the half turns it holds."""
    return (f"Steady window t~ in [{agr['window'][0]:.2f}, {agr['window'][1]:.2f}]: the last "
            f"{agr['half_turns']} whole half turn(s) of the bar (T_half = pi sqrt(g~) = "
            f"{agr['T_half']:.3f}) after the transient (see `replication.dem.agreement`).")


def agreement_table(agr: dict) -> list[str]:
    """The steady means of both tests, their ratio and the curves' discrepancies."""
    rows = [(label, f"{m['small']:.4g}", f"{m['big']:.4g}", f"{m['ratio']:.4f}",
             f"{m['mean_diff_over_rms']:+.3f}", f"{m['rms_rel']:.3f}",
             f"{m['smoothed_rms_rel']:.3f}")
            for label, m in (("P~", agr["P_tilde"]), ("V~", agr["V_tilde"]))]
    return table(("quantity", "<.>_small", "<.>_big", "big / small", "(<.>_b - <.>_s) / RMS_s",
                  "RMS diff / RMS_s (raw)", "same, smoothed over T_half"), rows)


def runs_line(ds) -> str:
    """How the two runs ended, the grains they lost and their wall time."""
    removed = [int(ds["removed_grains"].sel(size=s)) for s in ("small", "big")]
    wall = [float(ds["run_wall_time"].sel(size=s)) / 60 for s in ("small", "big")]
    return (f"Runs stopped by: {ds.attrs.get('stop_reason_small')} (small), "
            f"{ds.attrs.get('stop_reason_big')} (big); grains removed (left the domain): "
            f"{removed[0]} / {removed[1]}; run wall time {wall[0]:.1f} / {wall[1]:.1f} min.")


def overlap_line(runs: dict) -> str:
    """The contact overlaps the tier's stiffness allows in both tests, from their specs
    ``runs`` ({size: WheelRunSpec}, ``replication.dem.overlap``)."""
    est = {s: overlap.estimates(r) for s, r in runs.items()}
    f = runs["small"].bed.contact.stiffness_factor
    return (f"Overlap / grain diameter allowed by the tier's stiffness (f = {f:g}; estimates from the "
            "inputs, `replication.dem.overlap`), small / big: bed floor "
            f"{est['small']['bed']:.2%} / {est['big']['bed']:.2%}, bar's weight on two contacts "
            f"{est['small']['bar_static']:.2%} / {est['big']['bar_static']:.2%}, tip impact "
            f"{est['small']['impact']:.2%} / {est['big']['impact']:.2%}.")


def beds_line(ds) -> str:
    """How the pair's beds were accepted as settled, from the dataset's own spec."""
    holds = pair_summary.rest_holds(ds)
    if holds == [None, None]:
        return "Beds: as built, accepted at the builder's first undamped check below the criterion."
    text = " / ".join("none" if h is None else f"{h:g}" for h in holds)
    script = HOLD_SCRIPTS.get(engine_of(ds, "yade").lower(), HOLD_SCRIPTS["yade"])
    return f"Beds: held at rest, small / big {text} sqrt(2 r_min / g) ({script})."


def floor_line(ds) -> str:
    """How close the bar comes to its bed's floor in both tests (``replication.dem.clearance``)."""
    c = clearance.floor_clearance(ds)
    s, b = c["small"], c["big"]
    text = (f"Bar over the bed's floor in the steady window (`replication.dem.clearance`), small / "
            f"big: lowest point z/L {s.lowest_L:.3f} / {b.lowest_L:.3f} over a floor at "
            f"{s.floor_L:.3f} / {b.floor_L:.3f}; smallest gap {s.gap_grains:.2f} / "
            f"{b.gap_grains:.2f} mean grain diameters, under {clearance.NEAR_FLOOR_GRAINS:g} for "
            f"{s.near_fraction:.0%} / {b.near_fraction:.0%} of the window.")
    if min(s.gap_grains, b.gap_grains) < clearance.NEAR_FLOOR_GRAINS:
        text += " **The bar reaches the floor** (docs/known_problems.md)."
    return text


def phase_table(ds, agr: dict) -> list[str]:
    """Where in the half turn the two curves part (``agreement.phase_means``): its caption
    and table."""
    rows = [(f"{r['start']:.2f}-{r['end']:.2f}", f"{r['P_tilde_small']:.4f}",
             f"{r['P_tilde_big']:.4f}", f"{r['dP_over_rms']:+.2f}", f"{r['V_tilde_small']:.4f}",
             f"{r['V_tilde_big']:.4f}", f"{r['z_over_L_small']:.3f}", f"{r['z_over_L_big']:.3f}")
            for r in phase_means(ds, PHASE_PARTS)]
    return [f"Where the curves part: means over sixths of the half turn in the steady window "
            f"({agr['half_turns']} half turn(s) folded onto one; "
            "`replication.dem.agreement.phase_means`); t~ is the part's first occurrence, z/L "
            "the hub's height over the initial surface in units of L.", ""] + table(
        ("t~", "<P~>_s", "<P~>_b", "(<P~>_b - <P~>_s) / RMS_s", "<V~>_s", "<V~>_b", "z/L s",
         "z/L b"), rows)


def _pm(r: dict, key: str) -> str:
    return f"{r[key]:.4f} +- {r[key + '_sd']:.4f}"


def seed_lines(sets: list) -> list[str]:
    """The big/small ratios with 95 % intervals over every seed's half turns of ``sets`` (one
    pair per seed), and, with two seeds or more, where the phase-averaged curves part against
    the seeds' spread (``replication.dem.statistics``)."""
    try:
        iv = statistics.pair_intervals(sets)
    except ValueError as exc:
        return [f"Intervals over seeds and half turns: none ({exc})."]
    seeds = ", ".join(str(spec_of(d)["runs"]["small"]["bed"]["seed"]) for d in sets)
    md = [f"Over {len(sets)} seed(s) (seeds {seeds}; the longest pair of each), one sample per "
          "steady half turn, big/small with its 95 % interval (Fieller, t-based; "
          f"`replication.dem.statistics`): P~ {iv['P_tilde'].text()}, V~ {iv['V_tilde'].text()}."]
    if len(sets) < 2:
        return md
    rows = [(f"{r['phase']:.2f}", _pm(r, "P_tilde_small"), _pm(r, "P_tilde_big"),
             f"{r['P_tilde_parting']:+.2f}", _pm(r, "V_tilde_small"), _pm(r, "V_tilde_big"),
             f"{r['V_tilde_parting']:+.2f}")
            for r in statistics.phase_curves(sets, SEED_PHASE_PARTS)]
    return md + ["", "Phase-averaged curves over the seeds (twelfths of the half turn; mean of the "
                 "seeds' phase means, +- their seed-to-seed s.d.); parting: (big - small) over "
                 "the pooled seed s.d.", ""] + table(
        ("phase", "P~ s", "P~ b", "P~ parting", "V~ s", "V~ b", "V~ parting"), rows)


def mode_slopes_line(by_mode: dict) -> str:
    """Slopes through the origin of <X_b> against <X_s> across the modes of ``by_mode``
    ({mode: seed pairs}), with their 95 % intervals over every seed's half turns."""
    if len(by_mode) < 2:
        return "Mode-level slopes: need at least two modes' datasets."
    try:
        found = statistics.mode_slopes(by_mode)
    except ValueError as exc:
        return f"Mode-level slopes: no interval ({exc})."
    return (f"Mode level (least squares through the origin of <X~_b> against <X~_s> across "
            f"{', '.join(by_mode)}, 95 % interval, delta method, t-based): "
            + "; ".join(f"{q}: {iv.text(4)}" for q, iv in found.items()) + ".")


def beside_line(beside, name: str, agr: dict) -> str:
    """The pale lines of the figure: another tier's pair ``beside`` (dataset ``name``) and its
    ``agreement``."""
    return (f"Pale lines: the quick tier's pair ({engine_of(beside)}, f = "
            f"{pair_summary.stiffness(beside):g}; `{name}`), big/small of the steady "
            f"means P~ {agr['P_tilde']['ratio']:.4f}, V~ {agr['V_tilde']['ratio']:.4f} over its "
            f"last {agr['half_turns']} half turn(s).")
