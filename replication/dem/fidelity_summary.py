"""What the fidelity ladder decides: the noise, the cheapest rung within the target, and the
quick tier's own runs against the references.

Reductions of ``dem_fidelity.nc`` (:mod:`replication.runs.dem_fidelity`) in the measures of
:mod:`replication.dem.fidelity_error`, over the rungs of :mod:`replication.dem.fidelity`;
reads nothing (the quick tier's pairs are passed in).
"""
from __future__ import annotations

from ..vocabulary import SIZES
from . import fidelity, overlap, tiers
from .fidelity_error import QUANTITIES, compare_run, has_run, pair_ratio, seed_noise, table

#: [-] the issue's target: |mean rel| of <P~> and <V~> of the quick tier's runs against the
#: paper-parameter reference (``fidelity.PAPER_HELD``)
TARGET = 0.05
#: The references the quick tier's own runs are judged against, dearest last.
QUICK_REFERENCES = (fidelity.REFERENCE, fidelity.REFERENCE_HELD, fidelity.PAPER,
                    fidelity.PAPER_HELD)


def noise(ds, t_max: float | None = None) -> dict:
    """``{(mode, size, f): seed-2 against seed-1 errors}`` for every stiffness f that has a
    seed-2 rung (over t_tilde <= ``t_max`` if given)."""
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


def largest_noise(found: dict, mode: str, size: str, quantity: str) -> float | None:
    """The largest |mean/rms| of the seed noise ``found`` (:func:`noise`) of one test and
    quantity, over the stiffnesses; ``None`` without any."""
    vals = [abs(v[quantity]["mean_over_rms"]) for (m, s, _), v in found.items()
            if m == mode and s == size]
    return max(vals) if vals else None


def rung_costs(rows) -> tuple[list[tuple[str, float, float]], str | None]:
    """The stiffness rungs cheaper than the reference, cheapest first, and the cheapest within
    :data:`TARGET`.

    Parameters
    ----------
    rows : list of dict
        ``fidelity_error.table`` rows (against the reference rung).

    Returns
    -------
    rungs : list of (str, float, float)
        Per rung: its name, the largest |mean rel| of <P~> and <V~> over its modes and sizes,
        and how many times fewer particle-steps it costs than the reference.
    cheapest : str or None
        The cheapest rung whose largest error is within :data:`TARGET`.
    """
    worst, cost = {}, {}
    for r in rows:
        if r["group"] != "stiffness" or r["rung"] in (fidelity.REFERENCE, fidelity.PAPER):
            continue
        e = max(abs(r[q]["mean_rel"]) for q in QUANTITIES)
        worst[r["rung"]] = max(worst.get(r["rung"], 0.0), e)
        cost[r["rung"]] = cost.get(r["rung"], 0.0) + r["particle_steps"]
    ref_cost = sum(r["particle_steps"] for r in rows if r["rung"] == fidelity.REFERENCE)
    ordered = sorted(worst, key=lambda k: cost[k])
    ok = [k for k in ordered if worst[k] <= TARGET]
    return [(k, worst[k], ref_cost / cost[k]) for k in ordered], (ok[0] if ok else None)


def quick_rung(tables, mode: str) -> str | None:
    """The rung that is the quick tier's scene of ``mode`` (its stiffness, bed and hold, seed 1,
    the default window), or None."""
    t = tiers.tier_of(tables, "quick", mode)
    same = [r.name for r in fidelity.LADDER if mode in r.modes
            and (r.stiffness_factor, r.bed_depth_L, r.bed_length_L, r.seed, r.window,
                 r.stiffened_from, r.rest_hold)
            == (t.stiffness_factor, t.bed_depth_L, t.bed_length_L, 1, fidelity.WINDOW, None,
                t.rest_hold)]
    return same[0] if same else None


def against(ds, ref: str) -> list[dict] | None:
    """``fidelity_error.table`` rows of every other rung against rung ``ref`` over its window;
    ``None`` when ``ref`` has no run in the dataset."""
    if not any(has_run(ds, ref, m, s) for m in ds["mode"].values for s in ds["size"].values):
        return None
    return [r for r in table(ds, ref=ref) if r["rung"] != ref]


def not_run(ds, rung: str) -> list[tuple[str, str]]:
    """``[(mode, size)]`` of the study's tests that ``rung`` has not run."""
    return [(m, s) for m in fidelity.STUDY_MODES for s in SIZES
            if not has_run(ds, rung, m, s)]


def quick_run_errors(pair, mode: str, ds) -> list[dict]:
    """The quick tier's pair of ``mode`` against each reference of :data:`QUICK_REFERENCES`
    that holds its test, over that reference's window.

    Returns
    -------
    list of dict
        ``against`` (the rung), ``t_max`` [t_tilde], ``size``, the errors per quantity and
        ``within``: whether both |mean rel| are within :data:`TARGET` (``None`` but against
        ``fidelity.PAPER_HELD``, the target's reference).
    """
    rows = []
    for ref in QUICK_REFERENCES:
        d = fidelity.rung(ref).duration_t_tilde
        for size in (s for s in SIZES if has_run(ds, ref, mode, s)):
            row = {q: compare_run(pair, ds, ref, size, q, t_max=d) for q in QUANTITIES}
            ok = all(abs(row[q]["mean_rel"]) <= TARGET for q in QUANTITIES)
            rows.append({"against": ref, "t_max": d, "size": size, **row,
                         "within": ok if ref == fidelity.PAPER_HELD else None})
    return rows


def stiffness_ratios(ds) -> list[tuple[str, str, dict]]:
    """``[(rung, mode, {quantity: big / small window means})]`` of the stiffness rungs."""
    return [(str(rung), str(mode), pair_ratio(ds, rung, mode)) for rung in ds["rung"].values
            if str(ds["group"].sel(rung=rung).values) == "stiffness"
            for mode in ds["mode"].values]


def stiffness_overlaps(tables) -> list[tuple[float, str, str, dict]]:
    """``[(f, mode, size, overlap.estimates)]`` of each stiffness rung's test specs."""
    return [(r.stiffness_factor, mode, size, overlap.estimates(spec))
            for r in fidelity.LADDER if r.group == "stiffness"
            for mode in fidelity.STUDY_MODES
            for size, spec in fidelity.rung_specs(tables, mode, r).items()]
