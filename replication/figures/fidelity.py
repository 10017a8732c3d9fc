"""Error against run time of the DEM: the fidelity ladder's rungs against the reference rung.

Reads ``dem_fidelity.nc`` (:mod:`replication.runs.dem_fidelity`) and the quick tier's pairs
``dem_<mode>_quick.nc``; draws ``figures/dem_fidelity.png``: per mode, the error of each rung's
window means and curves against the reference rung, against the run's wall time on one core,
with the seed-to-seed noise of the cheap rungs as the yardstick.  The reductions are
:mod:`replication.dem.fidelity_summary`'s, the tables :mod:`replication.report.fidelity_tables`'
(the RFT scheme's own table is :mod:`replication.figures.rft_numerics`).

Reproduce: ``python -m replication figure fidelity``.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import fidelity
from replication.dem.fidelity_error import table
from replication.dem.fidelity_summary import TARGET, largest_noise, noise
from replication.dem.knobs import dataset_path
from replication.figures import subplots
from replication.report import fidelity_tables as tables

COMMAND = "python -m replication figure fidelity"
DOCS = "docs/reading_the_report.md#the-fidelity-ladder"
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
                nz = largest_noise(noise, mode, size, q)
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


def _quick_pairs(data_dir) -> dict:
    """``{mode: the quick tier's pair, or the DatasetError reading it raised}``."""
    out = {}
    for mode in fidelity.STUDY_MODES:
        try:
            out[mode] = read_dataset(dataset_path(data_dir, mode, "quick"))
        except DatasetError as exc:
            out[mode] = exc
    return out


def _markdown(ds, rows, found, ctx) -> list[str]:
    paper = fidelity.rung(fidelity.PAPER)
    lines = [
        f"Dataset `data/dem_fidelity.nc`; reproduce: `replication fidelity run` (the runs, two at "
        f"a time), then `{COMMAND}`. Every rung is the `quick` tier's scene with one choice "
        f"changed, run over t~ in [0, {float(ds.attrs['study_duration_t_tilde']):g}] from the "
        f"same initial state. Reference: rung `{ds.attrs['reference_rung']}`. The paper's "
        f"contacts (rung `{fidelity.PAPER}`, f = 1, on the reference's beds stiffened from "
        f"f = {paper.stiffened_from:g}) run over t~ in [0, {paper.duration_t_tilde:g}] only. The "
        f"scene, the measures (`replication.dem.fidelity_error`) and the runs' costs: {DOCS}.",
        "", f"Runs missing (not run yet, or their bed did not settle): "
        f"{ds.attrs.get('missing_runs', 'none')}.", "",
        *tables.rungs_table(rows), "", tables.verdict_line(rows), "",
        tables.quick_choice_line(ctx.tables)]
    for rung in (fidelity.PAPER, fidelity.PAPER_HELD):
        lines += tables.against_lines(ds, rung)
    lines += tables.short_noise_lines(ds, fidelity.PAPER_DURATION_T_TILDE)
    lines += tables.quick_runs_lines(ds, _quick_pairs(ctx.data_dir))
    lines += ["", "Run-to-run noise (seed 2 against seed 1 at the same stiffness, same measures; "
              "the dashed lines of the figure show the larger of the two stiffnesses' values):", "",
              *tables.noise_table(found),
              "", "Big over small window means on each stiffness rung (the paper's scaling: 1):", "",
              *tables.ratios_table(ds),
              "", "Overlap the stiffness allows, as a fraction of the mean grain diameter "
              "(estimates from the inputs, `replication.dem.overlap`: bed floor under its own "
              "weight, the bar's weight on two contacts, the bar tip's impact on a grain):", "",
              *tables.overlaps_table(ctx.tables)]
    return lines


def plot(ctx) -> Section:
    """Draw ``dem_fidelity.png`` and report the table and the noise (the RFT scheme's own
    table is :mod:`replication.figures.rft_numerics`)."""
    lines = []
    figures = ()
    try:
        ds = read_dataset(ctx.data_dir / "dem_fidelity.nc")
        rows = table(ds)
        found = noise(ds)
        ctx.fig_dir.mkdir(parents=True, exist_ok=True)
        path = ctx.fig_dir / "dem_fidelity.png"
        _draw(rows, found, path)
        figures = (path,)
        lines += _markdown(ds, rows, found, ctx)
    except DatasetError as exc:
        lines += [f"DEM fidelity study not available: {exc}"]
    return Section("", "\n".join(lines), figures)
