"""Error against run time of the DEM, with the RFT scheme's table beside it.

Reads ``dem_fidelity.nc`` (:mod:`replication.runs.dem_fidelity`) and, for the RFT table,
``rft_convergence.nc``; draws ``figures/dem_fidelity.png``: per mode, the error of each rung's
window means and curves against the reference rung, against the run's
wall time on one core, with the seed-to-seed noise of the cheap rungs as the yardstick.
The reference is the stiffest rung over the whole window (``replication.dem.fidelity.REFERENCE``);
the paper's contacts (``fidelity.PAPER``) cover its first part, and their row is the
reference's own error there; ``fidelity.PAPER_HELD`` is the same on beds held at rest, against
which the quick tier's own runs (``dem_<mode>_quick.nc``) are judged (the issue's 5 % target).

Reproduce: ``python -m replication figure fidelity``.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import fidelity, overlap
from replication.dem.fidelity_error import (
    QUANTITIES,
    compare_run,
    has_run,
    pair_ratio,
    seed_noise,
    table,
)
from replication.figures import subplots
from replication.vocabulary import SIZES

COMMAND = "python -m replication figure fidelity"
#: The issue's target for the quick tier against the paper-parameter reference [-].
TARGET = 0.05
MARKERS = {"stiffness": "o", "seed": "x", "bed": "^", "window": "s"}


def _draw(rows, noise, path):
    modes = list(fidelity.STUDY_MODES)
    fig, axes = subplots(2, len(modes), figsize=(5.2 * len(modes), 7.2),
                             constrained_layout=True, squeeze=False)
    for j, mode in enumerate(modes):
        for i, (q, label) in enumerate((("P_tilde", r"$\tilde P$"), ("V_tilde", r"$\tilde V$"))):
            ax = axes[i, j]
            for size, colour in (("small", "tab:red"), ("big", "tab:blue")):
                sel = [r for r in rows if r["mode"] == mode and r["size"] == size
                       and r["rung"] != fidelity.REFERENCE]
                for r in sel:
                    x = r["wall_s"] / 60.0
                    ax.plot(x, abs(r[q]["mean_over_rms"]), MARKERS[r["group"]], color=colour,
                            mfc="none" if r["group"] != "stiffness" else colour, ms=6)
                    ax.plot(x, r[q]["curve_rms"], MARKERS[r["group"]], color=colour, alpha=0.35,
                            ms=4)
                    if r["group"] == "stiffness":
                        ax.annotate(f"f={r['stiffness_factor']:g}", (x, abs(r[q]["mean_over_rms"])),
                                    fontsize=7, xytext=(3, 3), textcoords="offset points")
                ref = [r for r in rows if r["mode"] == mode and r["size"] == size
                       and r["rung"] == fidelity.REFERENCE]
                if ref:
                    ax.axvline(ref[0]["wall_s"] / 60.0, color=colour, ls=":", lw=1)
                nz = _largest_noise(noise, mode, size, q)
                if nz is not None:
                    ax.axhline(nz, color=colour, ls="--", lw=1)
            ax.axhline(TARGET, color="k", lw=0.8)
            ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_xlabel("wall time of the run, one core [min]")
            ax.set_ylabel(f"error of {label}")
            ax.set_title(f"{mode}: {label}", fontsize=10)
            ax.grid(alpha=0.3, which="both")
    axes[0, 0].plot([], [], "o", color="k", label="|mean error| / RMS of reference")
    axes[0, 0].plot([], [], "o", color="k", alpha=0.35, ms=4, label="RMS curve error / RMS ref")
    axes[0, 0].plot([], [], "--", color="k", label="seed-to-seed |mean diff| / RMS (noise)")
    axes[0, 0].plot([], [], ":", color="k", label="wall time of the reference")
    axes[0, 0].plot([], [], "-", color="k", lw=0.8, label=f"target {TARGET:g}")
    for g, m in MARKERS.items():
        axes[0, 0].plot([], [], m, color="0.4", mfc="none", label=f"rung varies: {g}")
    axes[0, 0].legend(fontsize=6.5, loc="lower left")
    fig.suptitle(f"DEM rungs against the reference rung {fidelity.REFERENCE!r} "
                 "(red: small test, blue: big test)", fontsize=10)
    fig.savefig(path, dpi=130)


def _noise(ds, t_max: float | None = None) -> dict:
    """{(mode, size, f): seed-2 against seed-1 errors} for every f that has a seed-2 rung
    (over t_tilde <= ``t_max`` if given)."""
    out = {}
    fs = sorted({float(f) for f, seed in zip(ds["stiffness_factor"].values, ds["seed"].values,
                                            strict=True) if seed == 2})
    for f in fs:
        for mode in ds["mode"].values:
            for size in ds["size"].values:
                nz = seed_noise(ds, str(mode), str(size), f, t_max)
                if nz is not None:
                    out[(str(mode), str(size), f)] = nz
    return out


def _largest_noise(noise, mode, size, q) -> float | None:
    vals = [abs(v[q]["mean_over_rms"]) for (m, s, _), v in noise.items() if m == mode and s == size]
    return max(vals) if vals else None


def _verdict(rows) -> str:
    """The cheapest stiffness rung whose window means are within ``TARGET`` of the reference."""
    worst = {}
    cost = {}
    for r in rows:
        if r["group"] != "stiffness" or r["rung"] in (fidelity.REFERENCE, fidelity.PAPER):
            continue
        e = max(abs(r[q]["mean_rel"]) for q in ("P_tilde", "V_tilde"))
        worst[r["rung"]] = max(worst.get(r["rung"], 0.0), e)
        cost[r["rung"]] = cost.get(r["rung"], 0.0) + r["particle_steps"]
    ref_cost = sum(r["particle_steps"] for r in rows if r["rung"] == fidelity.REFERENCE)
    parts = [f"`{k}` {100 * v:.1f} % at {ref_cost / cost[k]:.1f}x fewer particle-steps"
             for k, v in sorted(worst.items(), key=lambda kv: cost[kv[0]])]
    ok = [k for k in sorted(worst, key=lambda k: cost[k]) if worst[k] <= TARGET]
    head = ("Largest |relative error| of <P~> and <V~> over walking and trudging, both sizes, "
            f"against `{fidelity.REFERENCE}`: " + "; ".join(parts) + ". ")
    if ok:
        return head + f"Cheapest rung within the {100 * TARGET:g} % target: `{ok[0]}`."
    return head + f"No cheaper rung is within the {100 * TARGET:g} % target."


def _quick_rung(tables, mode: str) -> str | None:
    """The rung that is the quick tier's scene of ``mode`` (its stiffness, bed and hold, seed 1,
    the default window), or None."""
    from replication.dem import tiers

    t = tiers.tier_of(tables, "quick", mode)
    same = [r.name for r in fidelity.LADDER if mode in r.modes
            and (r.stiffness_factor, r.bed_depth_L, r.bed_length_L, r.seed, r.window,
                 r.stiffened_from, r.rest_hold)
            == (t.stiffness_factor, t.bed_depth_L, t.bed_length_L, 1, fidelity.WINDOW, None,
                t.rest_hold)]
    return same[0] if same else None


def _quick_choice(tables) -> str:
    """Which rung the quick tier runs, per mode."""
    from replication.dem import tiers

    parts = []
    for mode in fidelity.STUDY_MODES:
        t = tiers.tier_of(tables, "quick", mode)
        name = _quick_rung(tables, mode)
        held = "held" if t.rest_hold else "as built"
        parts.append(f"{mode} runs as rung `{name}`" if name else
                     f"{mode} (f = {t.stiffness_factor:g}, bed depth {t.bed_depth_L:g} L, {held}) "
                     "as no rung (its own runs are compared below)")
    return ("The `quick` tier (paper_tables.yaml, modelling.dem_tiers.quick, with its reasons) "
            "takes its choices from this table: " + "; ".join(parts) + ".")


def _against_paper(ds, paper: str) -> list[str]:
    """Every rung against the paper's contacts (rung ``paper``) over that rung's window."""
    if not any(has_run(ds, paper, m, s) for m in ds["mode"].values for s in ds["size"].values):
        return ["", f"Against the paper's contacts: rung `{paper}` not run yet "
                f"(`replication fidelity run --rungs \"{paper}\"`)."]
    paper_rung = fidelity.rung(paper)
    d = paper_rung.duration_t_tilde
    if paper_rung.rest_hold is not None:
        beds = ("Its beds are the reference's, stiffened and then held at rest undamped "
                "(`yade_scripts/rest_bed.py`) before the run, as the quick tier's walking beds "
                "are; this is the paper-parameter reference of the tier's target")
    else:
        beds = ("Caveat: some beds, this rung's small one among them, do not stay at rest when "
                "run undamped (`replication rest-check`; docs/known_problems.md), "
                f"so this reference is provisional (rung `{fidelity.PAPER_HELD}` holds them "
                "at rest first)")
    rows = [r for r in table(ds, ref=paper) if r["rung"] != paper]
    lines = ["", f"Against the paper's contacts (rung `{paper}`, the highest fidelity "
             f"run here), every rung over t~ in [0, {d:g}] (the drop onto the bed and the first "
             "contact), for the tests whose paper-contact run exists, same measures (a V~ "
             f"mean rel is ill-conditioned where the bar is nearly at rest; read its mean/rms). "
             f"{beds}:",
             "",
             "| rung | mode | size | P~ mean/rms | P~ mean rel | P~ curve | V~ mean/rms | "
             "V~ mean rel | V~ curve |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['rung']} | {r['mode']} | {r['size']} | {_error_cells(r)} |")
    return lines


def _short_window_noise(ds, d: float) -> list[str]:
    """The seed-to-seed noise over t~ in [0, ``d``], the paper rungs' window."""
    lines = ["", f"The noise of the paper rungs' short window: seed 2 against seed 1 at the same "
             f"stiffness, over t~ in [0, {d:g}], same measures (an error of the order of these "
             "is not resolved by one run per rung):", "",
             "| f | mode | size | P~ mean/rms | P~ mean rel | P~ curve | V~ mean/rms | "
             "V~ mean rel | V~ curve |", "|---|---|---|---|---|---|---|---|---|"]
    for (mode, size, f), nz in _noise(ds, t_max=d).items():
        lines.append(f"| {f:g} | {mode} | {size} | {_error_cells(nz)} |")
    return lines


def _quick_tier_runs(ds, data_dir) -> list[str]:
    """The quick tier's own committed runs against the held references, over their windows:
    the issue's target (within ``TARGET`` of the paper-parameter reference)."""
    from replication.dem.knobs import dataset_path

    refs = [(ref, fidelity.rung(ref).duration_t_tilde)
            for ref in (fidelity.REFERENCE, fidelity.REFERENCE_HELD, fidelity.PAPER,
                        fidelity.PAPER_HELD)]
    lines = ["", f"The quick tier's own runs (`data/dem_<mode>_quick.nc`, the first t~ of "
             "each test: the tier's scene from the same initial state) against each reference "
             "rung that holds the test, same measures, with the issue's target: |mean rel| of "
             f"<P~> and <V~> within {100 * TARGET:g} % of the paper-parameter reference "
             f"(rung `{fidelity.PAPER_HELD}`, beds held at rest as the tier's walking beds are; "
             f"`{fidelity.PAPER}`: the same contacts on beds as built)."]
    missing = [f"`{fidelity.PAPER_HELD}` {m} {s}" for m in fidelity.STUDY_MODES for s in SIZES
               if not has_run(ds, fidelity.PAPER_HELD, m, s)]
    if missing:
        lines.append("Not run yet, so not judged: " + ", ".join(missing) +
                     f" (`replication fidelity run --rungs \"{fidelity.PAPER_HELD}\"`).")
    lines += ["", "| mode | size | against | t~ window | P~ mean/rms | P~ mean rel | P~ curve | "
              "V~ mean/rms | V~ mean rel | V~ curve | within target |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for mode in fidelity.STUDY_MODES:
        try:
            pair = read_dataset(dataset_path(data_dir, mode, "quick"))
        except DatasetError as exc:
            lines.append(f"| {mode} | | | | not available: {exc} | | | | | | |")
            continue
        for ref, d in refs:
            for size in (s for s in SIZES if has_run(ds, ref, mode, s)):
                row = {q: compare_run(pair, ds, ref, size, q, t_max=d) for q in QUANTITIES}
                ok = all(abs(row[q]["mean_rel"]) <= TARGET for q in QUANTITIES)
                verdict = ("yes" if ok else "no") if ref == fidelity.PAPER_HELD else ""
                lines.append(f"| {mode} | {size} | `{ref}` | [0, {d:g}] | {_error_cells(row)} | "
                             f"{verdict} |")
    return lines


def _error_cells(row) -> str:
    """The six error cells of a table row: mean/rms, mean rel and curve of P~, then of V~."""
    return " | ".join(f"{row[q]['mean_over_rms']:+.3f} | {row[q]['mean_rel']:+.3f} | "
                      f"{row[q]['curve_rms']:.3f}" for q in ("P_tilde", "V_tilde"))


def _markdown(ds, rows, noise, tables, data_dir) -> list[str]:
    d = ds.attrs["study_duration_t_tilde"]
    paper = fidelity.rung(fidelity.PAPER)
    lines = [
        f"Dataset `data/dem_fidelity.nc`; reproduce: `replication fidelity run` "
        f"(the runs, two at a time), then `{COMMAND}`. Every rung is the `quick` tier's scene "
        f"(bed 3.0 x 0.7 L, moving window 1 L behind / 1.5 L ahead, dt_factor 0.025, seed 1) "
        f"with one choice changed, run over t~ in [0, {float(d):g}] from the same initial state "
        "(the drop and first dig-in; stiff rungs cost too much for longer here). "
        f"Reference: rung `{ds.attrs['reference_rung']}`, the stiffest rung over the whole window. "
        f"The paper's contacts (rung `{fidelity.PAPER}`, f = 1, on the reference's beds stiffened "
        f"from f = {paper.stiffened_from:g} by `yade_scripts/stiffen_bed.py`) run over t~ in "
        f"[0, {paper.duration_t_tilde:g}] only (their steps are sqrt(10) times the reference's); "
        "their row is the reference's own error over that part. Errors over the whole "
        "window (a shorter rung: over its own length): `mean/rms` = (<X> - <X>_ref) / RMS(X_ref), "
        "`mean rel` = (<X> - <X>_ref) / "
        "|<X>_ref|, `curve` = RMS(X - X_ref) / RMS(X_ref) (see `replication.dem.fidelity_error`). "
        "Wall time: one run on one core, two runs side by side on this 2-core machine.",
        "",
        f"Runs missing (not run yet, or their bed did not settle by its builder's criterion: "
        f"the quick tier's seed-1 0.7 L small bed at f = 0.002 in `build_bed.py`; the 39.2 "
        f"m/s^2 bed stiffened to f = 1 at the default settling step in `stiffen_bed.py`, "
        f"which rung `{fidelity.PAPER_HELD}` settles at "
        f"{fidelity.rung(fidelity.PAPER_HELD).settle_step_factor:g} sqrt(m_min / k)): "
        f"{ds.attrs.get('missing_runs', 'none')}.",
        "",
        "| rung | mode | size | grains | particle-steps | wall [min] | P~ mean/rms | P~ mean rel "
        "| P~ curve | V~ mean/rms | V~ mean rel | V~ curve |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['rung']} | {r['mode']} | {r['size']} | {r['grains']:.0f} | "
            f"{r['particle_steps']:.3g} | {r['wall_s'] / 60:.1f} | {_error_cells(r)} |")
    lines += ["", _verdict(rows), "", _quick_choice(tables)]
    for paper in (fidelity.PAPER, fidelity.PAPER_HELD):
        lines += _against_paper(ds, paper)
    lines += _short_window_noise(ds, fidelity.PAPER_DURATION_T_TILDE)
    lines += _quick_tier_runs(ds, data_dir)
    lines += ["", "Run-to-run noise (seed 2 against seed 1 at the same stiffness, same measures; "
              "the dashed lines of the figure show the larger of the two stiffnesses' values):", "",
              "| f | mode | size | P~ mean/rms | P~ curve | V~ mean/rms | V~ curve |",
              "|---|---|---|---|---|---|---|"]
    for (mode, size, f), nz in noise.items():
        lines.append(f"| {f:g} | {mode} | {size} | {nz['P_tilde']['mean_over_rms']:+.3f} | "
                     f"{nz['P_tilde']['curve_rms']:.3f} | {nz['V_tilde']['mean_over_rms']:+.3f} | "
                     f"{nz['V_tilde']['curve_rms']:.3f} |")
    lines += ["", "Big over small window means on each stiffness rung (the paper's scaling: 1):", "",
              "| rung | mode | <P~_b>/<P~_s> | <V~_b>/<V~_s> |", "|---|---|---|---|"]
    for rung in ds["rung"].values:
        if str(ds["group"].sel(rung=rung).values) != "stiffness":
            continue
        for mode in ds["mode"].values:
            pr = pair_ratio(ds, rung, mode)
            lines.append(f"| {rung} | {mode} | {pr['P_tilde']:.3f} | {pr['V_tilde']:.3f} |")
    lines += ["", "Overlap the stiffness allows, as a fraction of the mean grain diameter "
              "(estimates from the inputs, `replication.dem.overlap`: bed floor under its own "
              "weight, the bar's weight on two contacts, the bar tip's impact on a grain):", "",
              "| f | mode | size | bed | bar static | impact |", "|---|---|---|---|---|---|"]
    for rung in fidelity.LADDER:
        if rung.group != "stiffness":
            continue
        for mode in fidelity.STUDY_MODES:
            for size, spec in fidelity.rung_specs(tables, mode, rung).items():
                e = overlap.estimates(spec)
                lines.append(f"| {rung.stiffness_factor:g} | {mode} | {size} | {e['bed']:.2e} | "
                             f"{e['bar_static']:.2e} | {e['impact']:.2e} |")
    return lines


def plot(ctx) -> Section:
    """Draw ``dem_fidelity.png`` and report the table and the noise (the RFT scheme's own
    table is :mod:`replication.figures.rft_numerics`)."""
    lines = []
    figures = ()
    try:
        ds = read_dataset(ctx.data_dir / "dem_fidelity.nc")
        rows = table(ds)
        noise = _noise(ds)
        ctx.fig_dir.mkdir(parents=True, exist_ok=True)
        path = ctx.fig_dir / "dem_fidelity.png"
        _draw(rows, noise, path)
        figures = (path,)
        lines += _markdown(ds, rows, noise, ctx.tables, ctx.data_dir)
    except DatasetError as exc:
        lines += [f"DEM fidelity study not available: {exc}"]
    return Section("", "\n".join(lines), figures)
