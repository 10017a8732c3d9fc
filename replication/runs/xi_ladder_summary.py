"""The xi ladder's reductions: its per-plate rows and their summary (the seed means, Eq. 7's
ratios with their intervals, the size and cross-engine checks); they read datasets only."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from replication.datasets import (
    spec_hash,
)
from replication.dem import statistics
from replication.runs import xi_calibration as xc

from .xi_ladder_cases import (
    CROSS_ENGINE_CASE,
    CROSS_ENGINE_GRAVITIES,
    CROSS_ENGINE_STIFFNESS,
    GRAVITIES,
    SEEDS,
    SIZE_CHECK_GRAVITIES,
    SIZE_CHECK_STIFFNESS,
    SIZE_CHECKS,
)

#: Attributes of the calibration's dataset that hold for the ladder too (the others
#: summarise one stiffness).
KEPT_ATTRS = ("tier", "plate_length_m", "plate_width_m", "fit_range_m", "fit_range_L",
              "linearity_tolerance", "reference_gravity_m_s2")


def run_rows(tables, tier: str, specs, results) -> xr.Dataset:
    """The per-run variables (dimension ``run``) of ``xi_calibration.build_dataset`` for the
    runs ``specs`` and their ``result.npz`` files, of any case.

    The calibration's summaries need main runs, so it builds every run as one and the true
    ``case`` and ``run_spec_hash`` are put back.
    """
    as_main = [{**s, "case": "main"} for s in specs]
    full = xc.build_dataset(tables, tier, as_main, results)
    rows = full[[v for v in full.data_vars if full[v].dims[:1] == ("run",)]]
    rows["case"].values[:] = [s["case"] for s in specs]
    rows["run_spec_hash"].values[:] = [spec_hash(s) for s in specs]
    rows.attrs = {k: full.attrs[k] for k in KEPT_ATTRS}
    return rows


def join_rows(before: xr.Dataset | None, after: xr.Dataset) -> xr.Dataset:
    """The runs of ``before`` then those of ``after``, their curves NaN-padded to one length."""
    if before is None:
        return after
    n = max(before.sizes["sample"], after.sizes["sample"])
    parts = [d.pad(sample=(0, n - d.sizes["sample"])) for d in (before, after)]
    out = xr.concat(parts, "run", data_vars="all", coords="minimal", compat="override",
                    combine_attrs="override")
    return out.assign_coords(run=("run", np.arange(out.sizes["run"]), {"units": "1"}))


def build_dataset(tables, tier: str, specs, results, before=None) -> xr.Dataset:
    """The ladder's dataset from its runs' specs and ``result.npz`` files (module docstring),
    after the per-run rows ``before`` of the groups already done, if any."""
    return summarise(join_rows(before, run_rows(tables, tier, specs, results)))


def rows_of(ds: xr.Dataset) -> xr.Dataset:
    """The per-run variables of a ladder dataset, as :func:`run_rows` gives them."""
    rows = ds[[v for v in ds.data_vars if ds[v].dims[:1] == ("run",)]]
    rows.attrs = {k: ds.attrs[k] for k in KEPT_ATTRS}
    return rows


def _xi(ds, *, case="main", f=None, g=None, seed=None) -> np.ndarray:
    """xi of the runs of ``case`` at stiffness ``f``, gravity ``g`` and ``seed`` (None: any)."""
    sel = ds["case"].values == case
    for key, v in (("stiffness_factor", f), ("g", g), ("seed", seed)):
        if v is not None:
            sel &= np.isclose(ds[key].values, v, rtol=1e-9)
    return ds["xi"].values[sel]


def _interval(small, big) -> tuple[float, float, float, float]:
    """(ratio, low, high, dof) of mean(big) / mean(small) over the seeds; NaN bounds with
    fewer than two seeds on either side."""
    try:
        iv = statistics.ratio_interval(small, big)
    except ValueError:
        r = float(np.mean(big) / np.mean(small)) if len(small) and len(big) else math.nan
        return r, math.nan, math.nan, math.nan
    return iv.value, iv.low, iv.high, iv.dof


def summarise(ds: xr.Dataset) -> xr.Dataset:
    """Add the per-stiffness, per-gravity summary and the size checks to the runs ``ds``.

    ``ratio_to_ref`` is xi(g)/xi(``G_REF``) of the seed means at one stiffness, ``ratio_low``
    and ``ratio_high`` its ``statistics.LEVEL`` interval by Fieller's theorem over the seeds'
    xi at the two gravities (1 exactly at ``G_REF``); Eq. 7 predicts g / ``G_REF``.
    """
    main = ds["case"].values == "main"
    fs = np.array(sorted({float(v) for v in ds["stiffness_factor"].values[main]}))
    gs = np.array(sorted({float(v) for v in ds["g"].values[main]}))
    shape = (len(fs), len(gs))
    mean, sd, n = np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape, int)
    ratio, low, high, dof = (np.full(shape, np.nan) for _ in range(4))
    for i, f in enumerate(fs):
        ref = _xi(ds, f=f, g=xc.G_REF)
        for j, g in enumerate(gs):
            x = _xi(ds, f=f, g=g)
            n[i, j] = len(x)
            if len(x):
                mean[i, j] = x.mean()
            if len(x) > 1:
                sd[i, j] = x.std(ddof=1) / x.mean()
            ratio[i, j], low[i, j], high[i, j], dof[i, j] = (
                (1.0, 1.0, 1.0, math.nan) if g == xc.G_REF else _interval(ref, x))
    dims = ("stiffness", "gravity")
    ds = ds.assign_coords(stiffness=("stiffness", fs, {"units": "1",
                                                       "long_name": "k used / k paper"}),
                          gravity=("gravity", gs, {"units": "m s-2"}))
    level = f"{100 * statistics.LEVEL:g} %"
    ds["xi_mean"] = (dims, mean, {"units": "N m-3", "long_name": "mean xi over the seeds"})
    ds["xi_seed_relative_sd"] = (dims, sd, {"units": "1", "long_name": "seed-to-seed sd of xi "
                                            "over its mean (nan with one seed)"})
    ds["n_seeds"] = (dims, n, {"units": "1"})
    ds["ratio_to_ref"] = (dims, ratio, {"units": "1",
                                        "long_name": f"xi(g) / xi({xc.G_REF:g}), seed means"})
    ds["ratio_low"] = (dims, low, {"units": "1", "long_name": f"{level} interval of the ratio, "
                                   "low end (Fieller, over the seeds; t-based)"})
    ds["ratio_high"] = (dims, high, {"units": "1", "long_name": f"{level} interval, high end"})
    ds["ratio_dof"] = (dims, dof, {"units": "1", "long_name": "Welch-Satterthwaite degrees of "
                                   "freedom of the interval"})
    ds["ratio_predicted"] = ("gravity", gs / xc.G_REF, {"units": "1",
                                                       "long_name": "Eq. 7: g / g_ref"})
    ds.attrs["level"] = statistics.LEVEL
    return _with_cross_engine(_with_size_checks(ds))


def _with_size_checks(ds: xr.Dataset) -> xr.Dataset:
    """Add each size check's relative change of xi against the main run of its g and seed,
    beside the seed scatter of the main runs at that stiffness and g; and, over the seeds
    each check has run, the ratio of its seed mean to the main runs' and its xi(g)/xi(9.8),
    each with its ``statistics.LEVEL`` interval (NaN bounds with fewer than two seeds)."""
    names = [name for name, _ in SIZE_CHECKS]
    gs = np.array(sorted(SIZE_CHECK_GRAVITIES))
    f, seed = SIZE_CHECK_STIFFNESS, SEEDS[0]
    shape = (len(names), len(gs))
    rel, n = np.full(shape, np.nan), np.zeros(shape, int)
    to_main, to_ref = np.full(shape + (3,), np.nan), np.full(shape + (3,), np.nan)
    scatter = np.full(len(gs), np.nan)
    for j, g in enumerate(gs):
        ref = _xi(ds, f=f, g=g, seed=seed)
        x = _xi(ds, f=f, g=g)
        if len(x) > 1:
            scatter[j] = x.std(ddof=1) / x.mean()
        for i, name in enumerate(names):
            y = _xi(ds, case=name, f=f, g=g)
            n[i, j] = len(y)
            y1 = _xi(ds, case=name, f=f, g=g, seed=seed)
            if len(y1) and len(ref):
                rel[i, j] = y1[0] / ref[0] - 1.0
            to_main[i, j] = _interval(x, y)[:3]
            to_ref[i, j] = ((1.0, 1.0, 1.0) if g == xc.G_REF else
                            _interval(_xi(ds, case=name, f=f, g=xc.G_REF), y)[:3])
    beds = "; ".join(f"{name}: {lx:g} x {lz:g} L bed" for name, (lx, lz) in SIZE_CHECKS)
    ds = ds.assign_coords(size_check=("size_check", np.array(names, dtype=object),
                                      {"units": "1", "long_name": beds}),
                          check_gravity=("check_gravity", gs, {"units": "m s-2"}))
    dims = ("size_check", "check_gravity")
    level = f"{100 * statistics.LEVEL:g} %"
    ds["size_check_rel"] = (dims, rel, {
        "units": "1", "long_name": f"xi of the check / xi of the main run of seed {seed} at "
                                   f"f = {f:g}, minus 1"})
    ds["size_check_seed_sd"] = ("check_gravity", scatter, {
        "units": "1", "long_name": f"seed-to-seed sd of xi over its mean at f = {f:g}"})
    ds["size_check_n_seeds"] = (dims, n, {"units": "1"})
    for key, values, what in (
            ("size_check_to_main", to_main, "seed mean of xi of the check / seed mean of the "
                                            f"main runs at f = {f:g}"),
            ("size_check_ratio_to_ref", to_ref, f"xi(g) / xi({xc.G_REF:g}) of the check's seed "
                                                "means")):
        ds[key] = (dims, values[..., 0], {"units": "1", "long_name": what})
        ds[f"{key}_low"] = (dims, values[..., 1], {
            "units": "1", "long_name": f"{level} interval, low end (Fieller, over the seeds)"})
        ds[f"{key}_high"] = (dims, values[..., 2], {"units": "1",
                                                    "long_name": f"{level} interval, high end"})
    done = np.isfinite(rel).all() and np.isfinite(scatter).all()
    ds.attrs["size_checks_within_seed_scatter"] = (
        int(bool(np.all(np.abs(rel) < scatter))) if done else -1)
    return ds


def _with_cross_engine(ds: xr.Dataset) -> xr.Dataset:
    """Add YADE's xi over LAMMPS's on the same bed, per gravity and seed of the cross-engine
    check, their mean with its ``statistics.LEVEL`` interval over every bed, beside the
    seed scatter of the LAMMPS main runs at that stiffness."""
    f, gs, seeds = CROSS_ENGINE_STIFFNESS, np.array(sorted(CROSS_ENGINE_GRAVITIES)), SEEDS
    rel = np.full((len(gs), len(seeds)), np.nan)
    scatter = np.full(len(gs), np.nan)
    for j, g in enumerate(gs):
        x = _xi(ds, f=f, g=g)
        if len(x) > 1:
            scatter[j] = x.std(ddof=1) / x.mean()
        for k, seed in enumerate(seeds):
            y, m = _xi(ds, case=CROSS_ENGINE_CASE, f=f, g=g, seed=seed), _xi(ds, f=f, g=g, seed=seed)
            if len(y) and len(m):
                rel[j, k] = y[0] / m[0] - 1.0
    ds = ds.assign_coords(cross_gravity=("cross_gravity", gs, {"units": "m s-2"}),
                          cross_seed=("cross_seed", np.array(seeds), {"units": "1"}))
    ds["cross_engine_rel"] = (("cross_gravity", "cross_seed"), rel, {
        "units": "1", "long_name": f"xi of YADE's plate / xi of LAMMPS's on the same LAMMPS bed "
                                   f"at f = {f:g}, minus 1"})
    ds["cross_engine_seed_sd"] = ("cross_gravity", scatter, {
        "units": "1", "long_name": f"seed-to-seed sd of LAMMPS's xi over its mean at f = {f:g}"})
    done = rel[np.isfinite(rel)]
    try:
        iv = statistics.mean_interval(done)
        mean, low, high = iv.value, iv.low, iv.high
    except ValueError:
        mean = low = high = math.nan
    ds.attrs.update({"cross_engine_mean_rel": mean, "cross_engine_low": low,
                     "cross_engine_high": high, "cross_engine_beds": int(done.size)})
    complete = np.isfinite(rel).all() and np.isfinite(scatter).all()
    ds.attrs["cross_engine_within_seed_scatter"] = (
        int(bool(abs(mean) < np.min(scatter))) if complete else -1)
    return ds


def plates_done(ds: xr.Dataset, f: float, g: float | None = None) -> tuple[int, int]:
    """(plates held, plates wanted) of the main runs at stiffness ``f`` in the ladder's
    dataset ``ds``, at gravity ``g`` or over the whole rung (``None``): done when the two
    agree."""
    gs = GRAVITIES if g is None else [x for x in GRAVITIES if np.isclose(x, g)]
    want = {(x, seed) for x in gs for seed in SEEDS}
    main = (ds["case"].values == "main") & np.isclose(ds["stiffness_factor"].values, f)
    have = set()
    for x, seed in zip(ds["g"].values[main], ds["seed"].values[main], strict=True):
        have |= {(y, int(seed)) for y in gs if np.isclose(y, x)}
    return len(have & want), len(want)
