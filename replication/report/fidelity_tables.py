"""The report tables of the fidelity ladder (``dem_fidelity.nc``): every rung's errors, the
noise, the cheapest rung, the quick tier's runs against the references, the ratios and the
overlaps.

The reductions are :mod:`replication.dem.fidelity_error`'s and
:mod:`replication.dem.fidelity_summary`'s; this module formats their cells.  What the measures
mean and how the rungs were run: ``docs/reading_the_report.md#the-fidelity-ladder``.
"""
from __future__ import annotations

from replication.datasets import DatasetError
from replication.dem import fidelity
from replication.dem import fidelity_summary as summary
from replication.dem.fidelity_error import QUANTITIES
from replication.dem.tiers import tier_of

from .markdown import table

#: The six error columns: mean/rms, mean rel and curve of P~, then of V~.
ERRORS = ("P~ mean/rms", "P~ mean rel", "P~ curve", "V~ mean/rms", "V~ mean rel", "V~ curve")


def error_cells(row: dict) -> tuple[str, ...]:
    """The six error cells of a row (:data:`ERRORS`)."""
    return tuple(c for q in QUANTITIES for c in (f"{row[q]['mean_over_rms']:+.3f}",
                                                  f"{row[q]['mean_rel']:+.3f}",
                                                  f"{row[q]['curve_rms']:.3f}"))


def rungs_table(rows: list[dict]) -> list[str]:
    """Every rung's cost and errors against the reference (``fidelity_error.table``)."""
    return table(("rung", "mode", "size", "grains", "particle-steps", "wall [min]", *ERRORS),
                 [(r["rung"], r["mode"], r["size"], f"{r['grains']:.0f}",
                   f"{r['particle_steps']:.3g}", f"{r['wall_s'] / 60:.1f}", *error_cells(r))
                  for r in rows])


def verdict_line(rows: list[dict]) -> str:
    """The stiffness rungs' largest errors and costs, and the cheapest within the target."""
    rungs, cheapest = summary.rung_costs(rows)
    parts = [f"`{k}` {100 * worst:.1f} % at {fewer:.1f}x fewer particle-steps"
             for k, worst, fewer in rungs]
    head = ("Largest |relative error| of <P~> and <V~> over walking and trudging, both sizes, "
            f"against `{fidelity.REFERENCE}`: " + "; ".join(parts) + ". ")
    target = f"{100 * summary.TARGET:g} % target"
    if cheapest:
        return head + f"Cheapest rung within the {target}: `{cheapest}`."
    return head + f"No cheaper rung is within the {target}."


def quick_choice_line(tables) -> str:
    """Which rung the quick tier runs, per mode."""
    parts = []
    for mode in fidelity.STUDY_MODES:
        t = tier_of(tables, "quick", mode)
        name = summary.quick_rung(tables, mode)
        held = "held" if t.rest_hold else "as built"
        parts.append(f"{mode} runs as rung `{name}`" if name else
                     f"{mode} (f = {t.stiffness_factor:g}, bed depth {t.bed_depth_L:g} L, {held}) "
                     "as no rung (its own runs are compared below)")
    return ("The `quick` tier (paper_tables.yaml, modelling.dem_tiers.quick, with its reasons) "
            "takes its choices from this table: " + "; ".join(parts) + ".")


def _rerun(rung: str) -> str:
    return f"`replication fidelity run --rungs \"{rung}\"`"


def against_lines(ds, paper: str) -> list[str]:
    """Every rung against the paper's contacts (rung ``paper``) over that rung's window."""
    rows = summary.against(ds, paper)
    if rows is None:
        return ["", f"Against the paper's contacts: rung `{paper}` not run yet ({_rerun(paper)})."]
    rung = fidelity.rung(paper)
    beds = "held at rest" if rung.rest_hold is not None else "as built"
    return ["", f"Against the paper's contacts on beds {beds} (rung `{paper}`), every rung over "
            f"t~ in [0, {rung.duration_t_tilde:g}], for the tests whose paper-contact run "
            "exists, same measures:", ""] + table(
        ("rung", "mode", "size", *ERRORS),
        [(r["rung"], r["mode"], r["size"], *error_cells(r)) for r in rows])


def short_noise_lines(ds, d: float) -> list[str]:
    """The seed-to-seed noise over t~ in [0, ``d``], the paper rungs' window."""
    return ["", "The noise of the paper rungs' short window: seed 2 against seed 1 at the same "
            f"stiffness, over t~ in [0, {d:g}], same measures:", ""] + table(
        ("f", "mode", "size", *ERRORS),
        [(f"{f:g}", mode, size, *error_cells(nz))
         for (mode, size, f), nz in summary.noise(ds, t_max=d).items()])


def quick_runs_lines(ds, pairs: dict) -> list[str]:
    """The quick tier's own runs against the references, with the issue's target.

    Parameters
    ----------
    ds : xarray.Dataset
        The ladder, ``dem_fidelity.nc``.
    pairs : dict
        ``{mode: the quick tier's pair dataset, or the DatasetError that reading it raised}``.
    """
    held = fidelity.PAPER_HELD
    lines = ["", "The quick tier's own runs (`data/dem_<mode>_quick.nc`, their first t~) against "
             "each reference rung that holds the test, same measures; within target: |mean rel| "
             f"of <P~> and <V~> within {100 * summary.TARGET:g} % of rung `{held}`."]
    missing = [f"`{held}` {m} {s}" for m, s in summary.not_run(ds, held)]
    if missing:
        lines.append("Not run yet, so not judged: " + ", ".join(missing) + f" ({_rerun(held)}).")
    rows = []
    for mode, pair in pairs.items():
        if isinstance(pair, DatasetError):
            rows.append((mode, "", "", "", f"not available: {pair}", *[""] * 6))
            continue
        for r in summary.quick_run_errors(pair, mode, ds):
            within = "" if r["within"] is None else ("yes" if r["within"] else "no")
            rows.append((mode, r["size"], f"`{r['against']}`", f"[0, {r['t_max']:g}]",
                         *error_cells(r), within))
    return lines + [""] + table(("mode", "size", "against", "t~ window", *ERRORS,
                                 "within target"), rows)


def noise_table(noise: dict) -> list[str]:
    """The run-to-run noise over the whole window (``fidelity_summary.noise``)."""
    return table(("f", "mode", "size", "P~ mean/rms", "P~ curve", "V~ mean/rms", "V~ curve"),
                 [(f"{f:g}", mode, size, f"{nz['P_tilde']['mean_over_rms']:+.3f}",
                   f"{nz['P_tilde']['curve_rms']:.3f}", f"{nz['V_tilde']['mean_over_rms']:+.3f}",
                   f"{nz['V_tilde']['curve_rms']:.3f}") for (mode, size, f), nz in noise.items()])


def ratios_table(ds) -> list[str]:
    """Big over small window means on each stiffness rung."""
    return table(("rung", "mode", "<P~_b>/<P~_s>", "<V~_b>/<V~_s>"),
                 [(rung, mode, f"{pr['P_tilde']:.3f}", f"{pr['V_tilde']:.3f}")
                  for rung, mode, pr in summary.stiffness_ratios(ds)])


def overlaps_table(tables) -> list[str]:
    """The overlaps each stiffness rung allows, per test (``overlap.estimates``)."""
    return table(("f", "mode", "size", "bed", "bar static", "impact"),
                 [(f"{f:g}", mode, size, f"{e['bed']:.2e}", f"{e['bar_static']:.2e}",
                   f"{e['impact']:.2e}") for f, mode, size, e in summary.stiffness_overlaps(tables)])
