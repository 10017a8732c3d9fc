"""The xi calibration's reductions: the fit of xi to a plate's force against depth, the
dataset of every plate, the stiffness ladder's extrapolation and the checks' changes; they
read results and datasets only."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from replication.datasets import spec_hash
from replication.dem.engines.schema import PLATE_SERIES

from .xi_cases import (
    CHECKS,
    DEM_GRAVITIES,
    FIT_RANGE_L,
    G_REF,
    LADDER_SEEDS,
    LINEARITY_TOL,
    MIN_FIT_SAMPLES,
    N_BINS,
    SMOKE_LINEARITY_TOL,
    CalibrationError,
    plate_width,
)


def fit_xi(depth, F_z, area, fit_range):
    """Fit RFT's sigma_z = xi * depth to p = F_z / area over ``fit_range`` [m].

    RFT's form has no intercept (the stress vanishes at the free surface), so ``xi`` is the
    least-squares slope through the origin, sum(p d) / sum(d^2): it weighs the mean force
    level, which is robust, while the slope of a free line through one run is dominated by
    the force-chain fluctuations of that run (measured: a run and its half-speed repeat on the
    same bed differ by 33 % in free slope and by 3 % in mean force; see the module docstring).
    The free line is fitted too, for the straightness of the curve.

    Returns
    -------
    dict
        ``xi`` [N/m^3] (through the origin) and its least-squares standard error
        ``xi_stderr`` (correlated samples: a lower bound); ``xi_slope`` [N/m^3] and ``p0`` [Pa]
        of the free line; ``linearity``: the largest |bin mean - free line| over ``N_BINS``
        equal depth bins, relative to the free line at the deepest point; ``offset``:
        p0 / (xi_slope * deepest depth + p0); ``n``: samples used.
    """
    depth = np.asarray(depth, float)
    p = np.asarray(F_z, float) / area
    lo, hi = fit_range
    sel = (depth >= lo) & (depth <= hi) & np.isfinite(p)
    n = int(sel.sum())
    if n < MIN_FIT_SAMPLES:
        raise CalibrationError(f"fit range {lo:.3g}-{hi:.3g} m holds {n} samples "
                               f"(< {MIN_FIT_SAMPLES}); push deeper or sample more often")
    x, y = depth[sel], p[sel]
    xi0 = float((x * y).sum() / (x * x).sum())
    r0 = y - xi0 * x
    xi0_se = math.sqrt((r0 ** 2).sum() / (n - 1) / (x * x).sum())
    A = np.vstack([x, np.ones_like(x)]).T
    (xi, p0), *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - (xi * x + p0)
    edges = np.linspace(lo, hi, N_BINS + 1)
    k = np.clip(np.digitize(x, edges) - 1, 0, N_BINS - 1)
    dev = [abs(resid[k == j].mean()) for j in range(N_BINS) if (k == j).any()]
    scale = abs(xi * hi + p0)
    return {"xi": xi0, "xi_stderr": xi0_se, "xi_slope": float(xi), "p0": float(p0),
            "linearity": float(max(dev) / scale) if scale > 0 else math.inf,
            "offset": float(p0 / scale) if scale > 0 else math.inf, "n": n}


def _load(path):
    import json

    with np.load(path) as d:
        return {k: d[k] for k in PLATE_SERIES}, json.loads(str(d["meta_json"]))


def build_dataset(tables, tier, specs, results, fit_range_L=FIT_RANGE_L) -> xr.Dataset:
    """One dataset from the runs' specs and ``result.npz`` files (see module docstring)."""
    D = plate_width(tables)
    Ls = {s["plate"]["L"] for s in specs}
    if len(Ls) != 1:
        raise CalibrationError(f"runs with different plate lengths {sorted(Ls)} m in one dataset")
    L = Ls.pop()
    area = L * D  # [m^2]
    rng = (fit_range_L[0] * L, fit_range_L[1] * L)
    curves, metas, fits = [], [], []
    for path in results:
        c, m = _load(path)
        curves.append(c)
        metas.append(m)
        fits.append(fit_xi(c["depth"], c["F_z"], area, rng))
    n = max(len(c["depth"]) for c in curves)

    def pad(key):
        out = np.full((len(curves), n), np.nan)
        for i, c in enumerate(curves):
            out[i, : len(c[key])] = c[key]
        return out

    run = np.arange(len(specs))
    ds = xr.Dataset(
        {
            "depth": (("run", "sample"), pad("depth"), {"units": "m", "long_name": "plate bottom below the mean surface"}),
            "F_z": (("run", "sample"), pad("F_z"), {"units": "N", "long_name": "vertical contact force of the grains on the plate (interval mean)"}),
            "F_x": (("run", "sample"), pad("F_x"), {"units": "N", "long_name": "horizontal contact force on the plate (interval mean)"}),
            "time": (("run", "sample"), pad("t"), {"units": "s", "long_name": "time since the plate started"}),
            "pressure": (("run", "sample"), pad("F_z") / area, {"units": "Pa", "long_name": "F_z / (L D)"}),
            "xi": ("run", [f["xi"] for f in fits], {"units": "N m-3", "long_name": "RFT xi: least-squares slope through the origin of F_z/(L D) against depth over the fitted range"}),
            "xi_ols_stderr": ("run", [f["xi_stderr"] for f in fits], {"units": "N m-3", "long_name": "least-squares standard error of xi (correlated samples: a lower bound)"}),
            "xi_slope": ("run", [f["xi_slope"] for f in fits], {"units": "N m-3", "long_name": "slope of a free line (with intercept) over the fitted range"}),
            "p0": ("run", [f["p0"] for f in fits], {"units": "Pa", "long_name": "intercept of the free line"}),
            "offset": ("run", [f["offset"] for f in fits], {"units": "1", "long_name": "p0 / free line at the deepest point (RFT: 0)"}),
            "linearity": ("run", [f["linearity"] for f in fits], {"units": "1", "long_name": "largest bin-mean deviation from the free line / free line at the deepest point"}),
            "g": ("run", [s["bed"]["g"] for s in specs], {"units": "m s-2"}),
            "seed": ("run", [s["bed"]["seed"] for s in specs], {"units": "1"}),
            "case": ("run", np.array([s["case"] for s in specs], dtype=object), {"units": "1", "long_name": "main | slow (speed check) | wide, deep (bed-size checks)"}),
            "speed": ("run", [s["plate"]["speed"] for s in specs], {"units": "m s-1"}),
            "speed_factor": ("run", [s["plate"]["speed_factor"] for s in specs], {"units": "1", "long_name": "speed / sqrt(g L)"}),
            "bed_length_L": ("run", [s["bed"]["length_L"] for s in specs], {"units": "1"}),
            "bed_depth_L": ("run", [s["bed"]["depth_L"] for s in specs], {"units": "1"}),
            "stiffness_factor": ("run", [s["bed"]["contact"]["stiffness_factor"] for s in specs], {"units": "1", "long_name": "k used / k paper"}),
            "dt": ("run", [m["dt"] for m in metas], {"units": "s"}),
            "n_grains": ("run", [m["n_grains"] for m in metas], {"units": "1"}),
            "run_wall_time_s": ("run", [m["wall_time_s"] for m in metas], {"units": "s"}),
            "run_spec_hash": ("run", np.array([spec_hash(s) for s in specs], dtype=object), {"units": "1"}),
        },
        coords={"run": ("run", run, {"units": "1"})},
    )
    ds["xi_over_rho_g"] = ds["xi"] / (tables.dem.material.density * ds["g"])
    ds["xi_over_rho_g"].attrs = {"units": "m-1", "long_name": "xi / (rho g), rho the grain material density (Eq. 7: xi_hat)"}
    main = ds.where(ds["case"] == "main", drop=True)
    gs = np.array(sorted({float(v) for v in main["g"].values}))
    mean, sem, nseed, rel_dev = [], [], [], []
    for g in gs:
        x = main["xi"].values[main["g"].values == g]  # the main runs: one stiffness
        mean.append(x.mean())
        sem.append(x.std(ddof=1) / math.sqrt(len(x)) if len(x) > 1 else math.nan)
        nseed.append(len(x))
        rel_dev += list(x / x.mean() - 1.0)
    mean, sem, nseed = np.array(mean), np.array(sem), np.array(nseed)
    # seed-to-seed scatter pooled over the gravities (two seeds per gravity give a poor
    # standard deviation each; the scatter in units of the mean is assumed the same at every g)
    dof = int(nseed.sum() - len(nseed))
    rel_sd = math.sqrt(float(np.sum(np.square(rel_dev))) / dof) if dof > 0 else math.nan
    sem_pooled = rel_sd * mean / np.sqrt(nseed)
    i0 = int(np.argmin(abs(gs - G_REF)))
    ratio = mean / mean[i0]
    ratio_err = ratio * np.sqrt((sem_pooled / mean) ** 2 + (sem_pooled[i0] / mean[i0]) ** 2)
    ratio_err[i0] = 0.0
    ds = ds.assign_coords(gravity=("gravity", gs, {"units": "m s-2"}))
    ds["xi_mean"] = ("gravity", mean, {"units": "N m-3", "long_name": "mean xi over the seeds (main runs)"})
    ds["xi_sem"] = ("gravity", sem, {"units": "N m-3", "long_name": "standard error of the seed mean (this gravity's seeds alone)"})
    ds["xi_sem_pooled"] = ("gravity", sem_pooled, {"units": "N m-3", "long_name": "standard error of the seed mean from the seed scatter pooled over the gravities"})
    ds["n_seeds"] = ("gravity", np.array(nseed), {"units": "1"})
    ds["ratio_to_ref"] = ("gravity", ratio, {"units": "1", "long_name": f"xi(g) / xi({G_REF})"})
    ds["ratio_to_ref_err"] = ("gravity", ratio_err, {"units": "1", "long_name": "1-sigma from the pooled seed standard errors"})
    ds["ratio_predicted"] = ("gravity", gs / gs[i0], {"units": "1", "long_name": "Eq. 7: g / g_ref"})
    ds.attrs.update({
        "tier": tier, "plate_length_m": L, "plate_width_m": D,
        "fit_range_m": f"{rng[0]:.6g} {rng[1]:.6g}", "fit_range_L": f"{fit_range_L[0]} {fit_range_L[1]}",
        "linearity_tolerance": SMOKE_LINEARITY_TOL if tier == "smoke" else LINEARITY_TOL,
        "reference_gravity_m_s2": G_REF, "seed_relative_sd_pooled": rel_sd,
    })
    rels = []
    for case, key in (("slow", "speed_check"), ("wide", "wide_check"), ("deep", "deep_check"),
                      ("stiff", "stiffness_check")):
        text, rel = _check(ds, case)
        ds.attrs[key] = text
        ds.attrs[key + "_rel"] = rel
        if case != "stiff":  # the ladder measures the stiffness bias itself (below)
            rels += [abs(r) for r in np.atleast_1d(rel) if math.isfinite(r)]
    ds.attrs["systematic_rel"] = max(rels) if rels else 0.0
    ds = _with_ladder(ds, rel_sd)
    # systematic shift of the ratio itself: a check run at both gravities gives its own ratio,
    # compared with the ratio of the seed-1 main runs
    def seed1(case):
        return {float(g): float(x) for g, x, c, sd in zip(ds["g"].values, ds["xi"].values,
                                                          ds["case"].values, ds["seed"].values,
                                                          strict=True)
                if c == case and sd == ds["seed"].values.min()}

    base = seed1("main")
    notes, shifts = [], []
    for case, _ in CHECKS:
        chk = seed1(case)
        if G_REF not in chk or G_REF not in base:
            continue
        for g, x in sorted(chk.items()):
            if g == G_REF or g not in base:
                continue
            r_c, r_m = x / chk[G_REF], base[g] / base[G_REF]
            shifts.append(r_c / r_m - 1.0)
            notes.append(f"{case}: xi({g:g})/xi({G_REF:g}) = {r_c:.4f} against {r_m:.4f} for the "
                         f"main runs of the same seed ({r_c / r_m - 1.0:+.4f})")
    ds.attrs["ratio_checks"] = "; ".join(notes) if notes else "none"
    ds.attrs["ratio_systematic_rel"] = max(abs(v) for v in shifts) if shifts else 0.0
    ds.attrs["systematic_note"] = ("largest |relative change of xi| among the half-speed and "
                                   "bed-size checks")
    return ds


def ladder_fit(inv_f, ratio, err):
    """Weighted least-squares line ratio = a + b / f; return (a, standard error of a, b).

    ``inv_f`` [-]: 1 / f of each rung; ``ratio``, ``err``: xi(39.2)/xi(9.8) and its 1-sigma.
    The intercept ``a`` is the ratio extrapolated to infinitely stiff contacts (module
    docstring: to first order in the overlap, the ratio is linear in 1 / f).  Its error is
    that of the weighted fit with the given ``err`` (``cov="unscaled"``), not rescaled by the
    residuals (three rungs leave one degree of freedom).
    """
    inv_f, ratio, err = (np.asarray(v, float) for v in (inv_f, ratio, err))
    if len(inv_f) < 2 or not np.all(np.isfinite(err)) or np.any(err <= 0):
        return math.nan, math.nan, math.nan
    coef, cov = np.polyfit(inv_f, ratio, 1, w=1.0 / err, cov="unscaled")
    return float(coef[1]), float(math.sqrt(cov[1, 1])), float(coef[0])


def _with_ladder(ds, rel_sd):
    """Add the stiffness ladder: per stiffness factor, the seed-mean xi at each DEM gravity over
    that factor's ``LADDER_SEEDS`` (the main runs at the base factor over the seeds of the
    first rung, the ``stiff`` runs above it), their ratio with its error from the seed
    scatter (the larger of the rung's own, pooled over its gravities, and the main runs'
    ``rel_sd``), and the ratio extrapolated to 1 / f = 0 (:func:`ladder_fit`)."""
    case, g, seed, f = (ds[k].values for k in ("case", "g", "seed", "stiffness_factor"))
    seeds_of = {float(k): v for k, v in LADDER_SEEDS.items()}
    stiff = case == "stiff"
    fs = sorted({float(v) for v in f[stiff]})
    if not fs:
        ds.attrs["ladder"] = "not run"
        return ds
    base = sorted({float(v) for v in f[case == "main"]})
    seeds_of[base[0]] = seeds_of[fs[0]]
    on = np.array([(c == "main" and float(ff) == base[0] or c == "stiff")
                   and int(sd) in seeds_of.get(float(ff), ()) for c, ff, sd in zip(
                       case, f, seed, strict=True)])
    fs = base[:1] + fs
    g_hi = max(DEM_GRAVITIES)
    xi = np.full((len(fs), 2), np.nan)
    n = np.zeros((len(fs), 2), int)
    # each rung's own seed scatter, pooled over its gravities: at the stiff rungs it exceeds
    # the main runs' (measured at f = 0.004: 0.094 against their 0.044), so the larger is used
    own_sd = np.full(len(fs), np.nan)
    for i, fi in enumerate(fs):
        dev = []
        for j, gj in enumerate((G_REF, g_hi)):
            x = ds["xi"].values[on & (f == fi) & (g == gj)]
            if len(x):
                xi[i, j], n[i, j] = x.mean(), len(x)
            if len(x) > 1:
                dev.append(x / x.mean() - 1.0)
        dof = sum(len(d) - 1 for d in dev)
        if dof > 0:
            own_sd[i] = math.sqrt(float(sum(np.square(d).sum() for d in dev)) / dof)
    ratio = xi[:, 1] / xi[:, 0]
    sd = np.fmax(own_sd, rel_sd)
    with np.errstate(divide="ignore"):
        err = ratio * sd * np.sqrt(1.0 / n[:, 0] + 1.0 / n[:, 1])
    a, a_err, b = ladder_fit(1.0 / np.array(fs), ratio, err)
    ds = ds.assign_coords(ladder_stiffness=("ladder_stiffness", np.array(fs),
                                            {"units": "1", "long_name": "k used / k paper"}),
                          ladder_gravity=("ladder_gravity", np.array([G_REF, g_hi]),
                                          {"units": "m s-2"}))
    ds["ladder_xi"] = (("ladder_stiffness", "ladder_gravity"), xi, {
        "units": "N m-3", "long_name": "mean xi over the ladder's seeds at each stiffness "
                                       "(main runs at the base, stiff runs above)"})
    ds["ladder_n_seeds"] = (("ladder_stiffness", "ladder_gravity"), n, {"units": "1"})
    ds["ladder_ratio"] = ("ladder_stiffness", ratio, {
        "units": "1", "long_name": f"xi({g_hi:g}) / xi({G_REF:g}) at this stiffness"})
    ds["ladder_seed_relative_sd"] = ("ladder_stiffness", own_sd, {
        "units": "1", "long_name": "seed-to-seed sd of xi over its mean at this stiffness, "
                                   "pooled over the two gravities (nan with one seed)"})
    ds["ladder_ratio_err"] = ("ladder_stiffness", err, {
        "units": "1", "long_name": "1-sigma from the seed scatter: the larger of this "
                                   "stiffness's own and the main runs' pooled one"})
    ds.attrs.update({
        "ladder_ratio_stiff_limit": a, "ladder_ratio_stiff_limit_err": a_err,
        "ladder_ratio_slope_per_inverse_f": b,
        "ladder_ratio_predicted": g_hi / G_REF,
        "ladder": (f"xi({g_hi:g})/xi({G_REF:g}): "
                   + ", ".join(f"{r:.3f} +- {e:.3f} at f = {fi:g} (seeds "
                               f"{', '.join(map(str, seeds_of[fi]))})"
                               for fi, r, e in zip(fs, ratio, err, strict=True))
                   + f"; weighted line in 1/f extrapolated to 1/f = 0: {a:.3f} +- {a_err:.3f} "
                   f"(Eq. 7: {g_hi / G_REF:g})")})
    return ds


def _check(ds, case):
    """(text, relative changes of xi) of the check runs ``case`` against the main run of
    their g and seed (one entry per check run; ``nan`` when none)."""
    sel = np.where(ds["case"].values == case)[0]
    if not len(sel):
        return "not run", math.nan
    lo, hi = (float(v) for v in ds.attrs["fit_range_m"].split())

    def pmean(k):  # mean pressure over the fitted range [Pa]
        d, p = ds["depth"].values[k], ds["pressure"].values[k]
        return float(np.nanmean(p[(d >= lo) & (d <= hi)]))

    texts, rels = [], []
    for i in sel:
        ref = np.where((ds["case"].values == "main") & (ds["g"].values == ds["g"].values[i])
                       & (ds["seed"].values == ds["seed"].values[i]))[0]
        if not len(ref):
            texts.append(f"g = {float(ds['g'].values[i]):g}: no reference run")
            continue
        x, x0 = float(ds["xi"].values[i]), float(ds["xi"].values[ref[0]])
        pf, pf0 = pmean(i), pmean(ref[0])
        rel = (x - x0) / x0
        rels.append(rel)
        texts.append(f"g = {float(ds['g'].values[i]):g}, seed {int(ds['seed'].values[i])}, "
                     f"f = {float(ds['stiffness_factor'].values[i]):g}: xi "
                     f"{x:.5g} vs {x0:.5g} N m-3 (relative change {rel:+.4f}); mean F_z over "
                     f"the fitted range changes by {(pf - pf0) / pf0:+.4f}")
    return "; ".join(texts), (np.array(rels) if rels else math.nan)
