"""The tables of the DEM studies' report sections, computed from their datasets.

Each table function takes ``(ctx, sets, agr)``: ``sets`` is {mode: {pair: dataset}} and
``agr`` {mode: {pair: ``replication.dem.agreement.agreement``}}, each mode's own pair first and
each pair a :class:`~replication.dem.variants.Variant` with the compared knob set; it returns the
section's lines after its opening text, every table laid out by :func:`.markdown.table`.  Each
label function names a pair in the legends, the tables and the missing list.  Which study takes
which is declared in :mod:`replication.report.studies`.  Runs nothing; reads nothing beyond
``sets``, except :func:`twin`, which reads each mode's seed pairs to judge its twins against.
"""
from __future__ import annotations

import math

import numpy as np

from replication.dem import clearance, overlap, pair_summary, tiers
from replication.dem.agreement import (
    CLAIM_TOLERANCE,
    TRANSIENT_T_TILDE,
    departure,
    half_turn_means,
    half_turns_needed,
    phase_means,
)
from replication.dem.pair_summary import stored_runs
from replication.dem.parting_share import parting_share
from replication.dem.replicates import seed_pairs, seed_spread
from replication.dem.seed_overlap import BLOCKS
from replication.dem.twin_check import attribution

from .dem_pair import hub_gap
from .markdown import table

QUANTITIES = ("P_tilde", "V_tilde")
#: The columns of a pair's steady means and big/small ratios (:func:`means`).
MEANS = ("<P~>_s", "<P~>_b", "P~ big/small", "<V~>_s", "<V~>_b", "V~ big/small")
#: Short words of the bed fields a stiffness variant may change, for legends and the table.
BED_WORDS = {"bed_depth_L": lambda v: f"{v:g} L beds",
             "rest_hold": lambda v: f"beds held {v:g} units" if v else "beds as built"}


def means(a: dict) -> list[str]:
    """The cells of :data:`MEANS` from one pair's agreement."""
    P, V = a["P_tilde"], a["V_tilde"]
    return [f"{P['small']:.4g}", f"{P['big']:.4g}", f"{P['ratio']:.4f}",
            f"{V['small']:.4g}", f"{V['big']:.4g}", f"{V['ratio']:.4f}"]


def seed_label(v) -> str:
    return f"seed {v.get('seed')}"


def seeds(ctx, sets, agr) -> list[str]:
    """Per mode and seed the steady means; over the seeds the ratio's mean, sample s.d. and
    standard error (``replication.dem.replicates.seed_spread``), and how much each test's own
    mean moves between beds."""
    rows = [[mode, f"{v.get('seed')}", f"{a['window'][0]:.1f}-{a['window'][1]:.1f}", *means(a)]
            for mode, by_seed in agr.items() for v, a in by_seed.items()]
    spread = []
    for mode, by_seed in agr.items():
        for name in QUANTITIES:
            r = seed_spread([a[name]["ratio"] for a in by_seed.values()])
            rel = {}
            for size in ("small", "big"):
                m = seed_spread([a[name][size] for a in by_seed.values()])
                rel[size] = m["sd"] / abs(m["mean"]) if m["mean"] else math.nan
            spread.append([mode, name, f"{r['mean']:.3f} +- {r['sd']:.3f}", f"{r['sem']:.3f}",
                           f"{rel['small']:.3f}", f"{rel['big']:.3f}"])
    return [*table(("mode", "seed", "window [t~]", *MEANS), rows),
            "", "Over the seeds: the ratio's mean +- sample s.d. (its standard error), and each "
            "test's steady mean, its s.d. over the seeds relative to its mean:", "",
            *table(("mode", "quantity", "big/small mean +- s.d.", "s.e.", "small: s.d./mean",
                    "big: s.d./mean"), spread)]


def stiffness_label(v) -> str:
    """A pair's f, then the bed fields it changes (:data:`BED_WORDS`; a hold in units of
    sqrt(2 r_min / g))."""
    kw = v.kw
    beds = [words(kw[name]) for name, words in BED_WORDS.items() if kw.get(name) is not None]
    return ", ".join([f"f = {kw['stiffness_factor']:g}", *beds])


def stiffness(ctx, sets, agr) -> list[str]:
    """Per mode and f: the big/small ratios, the widest sixth of the half turn
    (``agreement.phase_means``), the hub gap and the overlaps f allows
    (``replication.dem.overlap`` of the runs each dataset stores, ``pair_summary.stored_runs``)."""
    rows = []
    for mode, by_f in agr.items():
        for v, a in by_f.items():
            P, V, ds = a["P_tilde"], a["V_tilde"], sets[mode][v]
            w = max(phase_means(ds, 6), key=lambda r: abs(r["dP_over_rms"]))
            est = {s: overlap.estimates(r) for s, r in stored_runs(ds).items()}
            rows.append([
                mode, stiffness_label(v).removeprefix("f = "), f"{P['ratio']:.3f}",
                f"{P['mean_diff_over_rms']:+.3f}",
                f"{w['start']:.1f}-{w['end']:.1f}, {w['dP_over_rms']:+.2f}", f"{V['ratio']:.3f}",
                f"{V['smoothed_rms_rel']:.3f}", hub_gap(ds),
                f"{est['small']['bar_static']:.2%} / {est['big']['bar_static']:.2%}",
                f"{est['small']['impact']:.2%} / {est['big']['impact']:.2%}"])
    return table(("mode", "f", "P~ big/small", "(<P~>_b - <P~>_s) / RMS_s",
                  "widest phase: t~, gap / RMS_s", "V~ big/small", "V~ smoothed RMS diff",
                  "hub gap", "overlap: bar's weight", "overlap: tip impact"), rows)


def duration_label(v) -> str:
    return f"{v.get('duration_t_tilde'):g} t~"


def _ratios(rows, name) -> str:
    return ", ".join(f"{r[f'{name}_ratio']:.3f}" for r in rows)


def duration(ctx, sets, agr) -> list[str]:
    """Per mode and run length: the ratios over the steady window and over each of its half
    turns (``agreement.half_turn_means``), the hub gap, and how far the longer runs depart from
    the tier's (``agreement.departure``); then what a ratio known to the claim's tolerance
    costs (:func:`cost_of_the_claim`)."""
    rows, per_half_turn = [], {}
    for mode, by_d in agr.items():
        own = next(iter(sets[mode].values()))
        for v, a in by_d.items():
            ds, d = sets[mode][v], v.get("duration_t_tilde")
            halves = per_half_turn[mode, d] = half_turn_means(ds)
            if ds is own:
                dep = "(the tier's run)"
            else:
                parts = []
                for size in tiers.SIZES:
                    gap, t0 = departure(own, ds, size)
                    parts.append(f"{gap:.2g}" + (f" from t~ {t0:.2f}" if np.isfinite(t0) else ""))
                dep = ", ".join(parts)
            w0, w1 = a["window"]
            rows.append([mode, f"{d:g}", f"{w0:.1f}-{w1:.1f}", f"{a['half_turns']}",
                         f"{a['P_tilde']['ratio']:.3f}", _ratios(halves, "P_tilde"),
                         f"{a['V_tilde']['ratio']:.3f}", _ratios(halves, "V_tilde"), hub_gap(ds),
                         dep])
    return [*table(("mode", "run t~", "window t~", "half turns", "P~ big/small", "per half turn",
                    "V~ big/small", "per half turn", "hub gap",
                    "departure from the tier's run: small, big"), rows),
            "", *cost_of_the_claim(sets, agr, per_half_turn)]


def cost_of_the_claim(sets, agr, per_half_turn, tolerance: float = CLAIM_TOLERANCE) -> list[str]:
    """Report lines: from the runs with two or more half turns, how many half turns (and how
    much run time) a big/small ratio known to ``tolerance`` takes (``half_turns_needed``);
    none when no run has two.

    ``per_half_turn[mode, d]`` holds ``half_turn_means`` of the run of length ``d``."""
    pct = f"{tolerance * 100:g} %"
    rows = []
    for mode, by_d in agr.items():
        for v, a in by_d.items():
            if a["half_turns"] < 2:
                continue
            ds, d = sets[mode][v], v.get("duration_t_tilde")
            rate = max(float(ds["run_wall_time"].sel(size=s)) / d for s in tiers.SIZES)
            for name in QUANTITIES:
                n = half_turns_needed([r[f"{name}_ratio"] for r in per_half_turn[mode, d]],
                                      tolerance)
                t_run = TRANSIENT_T_TILDE.get(mode, 0.0) + n["needed"] * a["T_half"]
                rows.append([mode, f"{d:g}", name, f"{n['k']}", f"{n['sd']:.3f}",
                             f"{n['standard_error']:.3f}", f"{n['needed']}", f"{t_run:.0f}",
                             _wall(rate * t_run)])
    if not rows:
        return []
    return [f"What a ratio known to {pct} costs, from the scatter of the half turns above "
            "(`agreement.half_turns_needed`: half turns taken as independent, so a lower bound; "
            "an s.d. from two half turns is itself uncertain by about 70 %): the standard error "
            f"of the window's ratio, the half turns for a standard error of {pct}, the run "
            "length that holds them after the transient, and its wall time at this run's "
            "measured rate, both tests side by side on two cores.", "",
            *table(("mode", "run t~", "quantity", "half turns", "s.d. of a half turn's ratio",
                    "standard error", f"half turns for {pct}", "run t~", "wall time"), rows)]


def _wall(seconds: float) -> str:
    hours = seconds / 3600.0
    return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:.0f} days"


def depth_label(v) -> str:
    return f"bed {v.get('bed_depth_L'):g} L"


def depth(ctx, sets, agr) -> list[str]:
    """Per bed depth: the steady means and the bar's gap over the floor
    (``replication.dem.clearance``)."""
    rows = []
    for mode, by_depth in agr.items():
        for v, a in by_depth.items():
            c = clearance.floor_clearance(sets[mode][v])
            rows.append([mode, f"{v.get('bed_depth_L'):g}", *means(a),
                         f"{c['small'].gap_grains:.2f} / {c['big'].gap_grains:.2f}",
                         f"{c['small'].near_fraction:.0%} / {c['big'].near_fraction:.0%}"])
    return table(("mode", "bed depth [L]", *MEANS, "smallest gap s / b",
                  "window under one diameter s / b"), rows)


def twin_label(v) -> str:
    seed = v.get("seed")
    return f"{v.get('twin')}" + (f" seed {seed}" if seed else "")


def twin(ctx, sets, agr) -> list[str]:
    """Per mode and big test (the paper's, the exact twin, the law-similar pair): the steady
    means; then, per mode with two seeds or more, each pair's big minus small in units of one
    seed's s.d. (``twin_check.attribution``): the paper pair's over its seeds beside each
    twin pair's."""
    md = table(("mode", "big test", *MEANS),
               [[mode, twin_label(v), *means(a)]
                for mode, by_twin in agr.items() for v, a in by_twin.items()])
    rows = []
    for mode, by_twin in sets.items():
        seeds = seed_pairs(ctx.data_dir, mode, ctx.tier)
        twins = {twin_label(v): ds for v, ds in by_twin.items() if v.get("twin")}
        if len(seeds) < 2 or not twins:
            continue
        for q in QUANTITIES:
            for r in attribution(seeds, twins, q):
                j = r.widest_block
                n = len(r.block_effect)
                rows.append([mode, r.pair, q.replace("_tilde", "~"), f"{r.mean_effect:+.2f}",
                             f"{j / n:.2f}-{(j + 1) / n:.2f}: {r.block_effect[j]:+.2f}",
                             r.verdict])
    if not rows:
        return md
    return md + ["", "Big minus small in units of one seed's s.d. of the paper pair's seeds "
                 "(`replication.dem.twin_check.attribution`; how to read it: "
                 "docs/dem_twin.md#what-parts-the-pairs).", "",
                 *table(("mode", "pair", "quantity", "steady mean [seed s.d.]",
                         "widest quarter: phase, [seed s.d.]", "verdict"), rows),
                 *twin_shares(ctx, sets)]


def twin_shares(ctx, sets) -> list[str]:
    """Per mode with two seeds or more and per variant (its pairs over the seeds it ran on):
    the share of the paper pair's parting it keeps (``parting_share``), of the steady mean
    and in the paper pair's widest quarter."""
    rows = []
    for mode, by_twin in sets.items():
        seeds = seed_pairs(ctx.data_dir, mode, ctx.tier)
        variants: dict[str, list] = {}
        for v, ds in by_twin.items():
            if v.get("twin") not in (None, "", "paper"):
                variants.setdefault(v.get("twin"), []).append(ds)
        if len(seeds) < 2:
            continue
        for name, pairs in variants.items():
            for q in QUANTITIES:
                r = parting_share(seeds, pairs, q, name)
                rows.append([mode, name, str(r.seeds), q.replace("_tilde", "~"),
                             r.mean.text(2), f"{r.block / BLOCKS:.2f}-{(r.block + 1) / BLOCKS:.2f}: "
                             f"{r.at_block.text(2)}"])
    if not rows:
        return []
    return ["", "The share of the paper pair's parting each variant keeps, with its 95 % "
            "interval over the seeds (Fieller; `replication.dem.parting_share`): 0 for the "
            "exact twin under an error-free harness; for the law-similar pair, the share the "
            "grains' and the bar's size over L carry (the rest the law's groups carry). "
            "Unbounded where the paper pair's parting is not resolved from zero; the widest "
            "quarter's interval is simultaneous over the quarters.", "",
            *table(("mode", "variant", "variant seeds", "quantity", "steady mean: share",
                    "widest quarter: phase, share"), rows)]


def drawbar_label(v) -> str:
    return f"F~ = {v.get('drawbar_ratio'):g}"


def pulls(sets, agr) -> tuple[list, dict, dict]:
    """([F~ ascending], {F~: dataset}, {F~: agreement}) of the drawbar study's one mode."""
    ((mode, got),) = sets.items()
    by_pull = {v.get("drawbar_ratio"): v for v in got}
    order = sorted(by_pull)
    return order, {r: got[by_pull[r]] for r in order}, {r: agr[mode][by_pull[r]] for r in order}


def drawbar(ctx, sets, agr) -> list[str]:
    """The f the pairs were run with, then per pull F~ (ascending) the steady means and ratios,
    the smoothed discrepancies and the runs' wall times; then the slopes across the pulls
    (``pair_summary.slopes``).

    f is the one the first pair drawn was run with (its dataset's stored spec,
    ``pair_summary.stored_runs``): the tier's own trudging pair, or where its dataset is
    missing a pulled one (a pull leaves f as it is)."""
    order, by_pull, agr = pulls(sets, agr)
    f = stored_runs(by_pull[order[0]])["small"].bed.contact.stiffness_factor
    rows = []
    for r in order:
        P, V = agr[r]["P_tilde"], agr[r]["V_tilde"]
        wall = by_pull[r]["run_wall_time"].values / 60
        rows.append((f"{r:g}", f"{P['small']:.4g}", f"{P['big']:.4g}", f"{P['ratio']:.4f}",
                     f"{P['smoothed_rms_rel']:.3f}", f"{V['small']:.4g}", f"{V['big']:.4g}",
                     f"{V['ratio']:.4f}", f"{V['smoothed_rms_rel']:.3f}",
                     f"{wall[0]:.1f} / {wall[1]:.1f}"))
    slopes = pair_summary.slopes([agr[r] for r in order])
    return [f"The pairs' contact stiffness: f = {f:g} (the spec the first one's dataset stores; a "
            "pull leaves f as it is).", "",
            *table(("F~", "<P~>_s", "<P~>_b", "P~ big/small", "P~ smoothed RMS diff", "<V~>_s",
                    "<V~>_b", "V~ big/small", "V~ smoothed RMS diff", "run wall [min] (s / b)"),
                   rows),
            "", "Across the pulls (least squares through the origin of <X~_b> against <X~_s>): "
            + "; ".join(f"{q} {s:.4f}" for q, s in slopes.items()) + "."]
