"""RFT predictions of the three DEM bar-wheel pairs (Figs. 6-8) with the DEM-calibrated xi.

For each mode (walking, trudging, skipping) and size (small: g = 9.8 m/s^2, big: 39.2 m/s^2;
inputs from ``paper_tables.yaml`` ``dem.pairs``, SI), ``rft_model.simulate`` drives the bar
``rft_model.Wheel.bar(L, D = 0.8 mm)`` at constant omega, free in x and z, in RFT sand whose
constant xi is the seed mean measured in the DEM at that test's gravity (:func:`xi_source`: at
the quick tier the YADE calibration, ``replication.runs.xi_calibration``, data
``data/xi_calibration.nc``; at the paper tier the LAMMPS xi ladder's rung at the paper's
stiffness, ``replication.runs.xi_ladder``, data ``data/xi_ladder_paper.nc``).  Two xi models:

- ``calibrated``: xi measured at the test's own gravity (what the issue asks);
- ``proportional``: xi(9.8) g / 9.8, the paper's Eq. 7 applied to the g = 9.8 measurement.

With ``proportional`` xi, RFT's own scaling holds exactly (rho_tilde and g_tilde equal in
both sizes, up to the paper's rounding of M and omega), so big and small must agree to the
RFT issue's tolerance (``claims.table1_slopes.tolerance``, 3 %); ``calibrated`` shows how much
the measured departure of xi from proportionality to g moves them apart.

Dataset ``data/rft_dem_pairs.nc`` (``_<tier>`` suffix off the quick tier): dimensions ``mode``,
``size``, ``xi_model``, ``sample``; ``t_tilde``, ``P_tilde``, ``V_tilde`` series (NaN padded),
the steady means ``P_tilde_mean``, ``V_tilde_mean`` (rft_model: over the second half of the
whole periods) and the inputs.

Reproduce: ``python -m replication figure rft_dem [--tier paper]``.  Cost: about 30 s (12 RFT
runs), once xi is measured (at the paper tier that is the xi ladder, hours: ``docs/xi_ladder.md``).
"""
from __future__ import annotations

import time
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import code_fingerprint, ensure_dataset, read_dataset
from replication.dem import tiers
from replication.runs import xi_calibration, xi_ladder
from replication.vocabulary import PAPER_STIFFNESS

#: Periods of the bar (half turns) simulated, of which the first half are discarded (rft_model).
PERIODS = 6
MODES = ("walking", "trudging", "skipping")
SIZES = ("small", "big")
XI_MODELS = ("calibrated", "proportional")
_RFT_ROOT = Path(__file__).resolve().parents[2] / "rft_model"
#: The xi ladder's group whose xi the paper tier's pairs take (``xi_ladder.rungs``).
PAPER_RUNG = f"rung f={PAPER_STIFFNESS:g}"


def dataset_path(data_dir: Path, tier: str) -> Path:
    return Path(data_dir) / ("rft_dem_pairs.nc" if tier == "quick" else f"rft_dem_pairs_{tier}.nc")


def xi_source(ctx) -> Path:
    """Produce (or reuse) the xi measurement the tier's RFT pairs use; return its dataset: the
    LAMMPS xi ladder (``xi_ladder``) at a tier in its engine, else the YADE calibration.

    The pairs need only the ladder's rung at the paper's stiffness: where the tier's ladder
    dataset holds it, it is used as it is (without ``--force``), and the groups after it (the
    bed-size checks) are left to ``figure xi_ladder``."""
    if tiers.tier_of(ctx.tables, ctx.tier).engine == xi_ladder.ENGINE:
        path = xi_ladder.dataset_path(ctx.data_dir, ctx.tier)
        if not ctx.force and PAPER_RUNG in xi_ladder.groups_done(ctx.data_dir, ctx.tier,
                                                                 ctx.tables):
            return path
        return xi_ladder.produce(ctx)[0]
    return xi_calibration.produce(ctx)[0]


def xi_by_gravity(ds: xr.Dataset) -> xr.Dataset:
    """``xi_mean`` against ``gravity`` from an xi dataset: the calibration's as it is, the
    ladder's at ``PAPER_STIFFNESS`` (its attributes kept, ``xi_source`` added)."""
    if "stiffness" not in ds.dims:
        return ds.assign_attrs(xi_source=f"YADE xi calibration, tier {ds.attrs.get('tier', '?')}")
    f = ds["stiffness"].values
    if not np.isclose(f.max(), PAPER_STIFFNESS):
        raise ValueError(f"xi ladder: reaches f = {f.max():g}, not {PAPER_STIFFNESS:g}; finish "
                         "it with `python -m replication figure xi_ladder --tier paper`")
    held, want = xi_ladder.plates_done(ds, f.max())
    if held < want:
        raise ValueError(f"xi ladder: holds {held} of the {want} plates at f = {f.max():g}; "
                         "finish it with `python -m replication figure xi_ladder --tier paper`")
    out = ds[["xi_mean"]].isel(stiffness=int(np.argmax(f)), drop=True)
    return out.assign_attrs(ds.attrs, xi_source=f"LAMMPS xi ladder at f = {f.max():g}, tier "
                                                f"{ds.attrs.get('tier', '?')}")


def xi_at(xi_ds: xr.Dataset, g: float, model: str) -> float:
    """xi [N/m^3] for a test at gravity ``g`` [m/s^2] from the calibration dataset."""
    gs = xi_ds["gravity"].values
    ref = float(xi_ds["xi_mean"].values[np.argmin(abs(gs - xi_calibration.G_REF))])
    if model == "proportional":
        return ref * g / xi_calibration.G_REF
    if model != "calibrated":
        raise ValueError(f"xi model: {model!r} is not one of {list(XI_MODELS)}")
    k = np.where(np.isclose(gs, g, rtol=1e-9))[0]
    if not len(k):
        raise ValueError(f"g = {g} m/s^2: not calibrated (have {gs.tolist()}); add it to "
                         "xi_calibration.GRAVITIES")
    return float(xi_ds["xi_mean"].values[k[0]])


def compute(tables, xi_ds: xr.Dataset) -> xr.Dataset:
    """Run the 3 modes x 2 sizes x 2 xi models and collect them in one dataset."""
    from rft_model import Wheel, simulate

    D = tables.dem.material.D
    runs, notes = {}, {}
    for mode in MODES:
        for size in SIZES:
            p = getattr(tables.dem.pairs[mode], size)
            for model in XI_MODELS:
                xi = xi_at(xi_ds, p.g, model)
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    ds = simulate(Wheel.bar(L=p.L, D=D), mass=p.M, gravity=p.g, omega=p.omega,
                                  xi=xi, periods=PERIODS)
                runs[mode, size, model] = (ds, xi, p)
                notes[mode, size, model] = "; ".join(str(w.message) for w in caught)
    n = max(len(r[0]["time"]) for r in runs.values())
    shape = (len(MODES), len(SIZES), len(XI_MODELS))

    def grid(fn, dtype=float):
        out = np.empty(shape, dtype=dtype)
        for (i, m), (j, s), (k, x) in ((a, b, c) for a in enumerate(MODES)
                                       for b in enumerate(SIZES) for c in enumerate(XI_MODELS)):
            out[i, j, k] = fn(runs[m, s, x])
        return out

    series = {}
    for name in ("t_tilde", "P_tilde", "V_tilde"):
        arr = np.full(shape + (n,), np.nan)
        for (i, m), (j, s), (k, x) in ((a, b, c) for a in enumerate(MODES)
                                       for b in enumerate(SIZES) for c in enumerate(XI_MODELS)):
            v = runs[m, s, x][0][name].values
            arr[i, j, k, : len(v)] = v
        series[name] = arr
    dims = ("mode", "size", "xi_model")
    note = np.empty(shape, dtype=object)
    for (i, m), (j, s), (k, x) in ((a, b, c) for a in enumerate(MODES)
                                   for b in enumerate(SIZES) for c in enumerate(XI_MODELS)):
        note[i, j, k] = notes[m, s, x] or "none"
    out = xr.Dataset(
        {
            "t_tilde": (dims + ("sample",), series["t_tilde"], {"units": "1", "long_name": "t sqrt(g/L)"}),
            "P_tilde": (dims + ("sample",), series["P_tilde"], {"units": "1", "long_name": "P / (M g sqrt(L g))"}),
            "V_tilde": (dims + ("sample",), series["V_tilde"], {"units": "1", "long_name": "V / sqrt(L g)"}),
            "P_tilde_mean": (dims, grid(lambda r: r[0].attrs["P_tilde_mean"]), {"units": "1"}),
            "V_tilde_mean": (dims, grid(lambda r: r[0].attrs["V_tilde_mean"]), {"units": "1"}),
            "xi": (dims, grid(lambda r: r[1]), {"units": "N m-3"}),
            "g": (dims, grid(lambda r: r[2].g), {"units": "m s-2"}),
            "L": (dims, grid(lambda r: r[2].L), {"units": "m"}),
            "M": (dims, grid(lambda r: r[2].M), {"units": "kg"}),
            "omega": (dims, grid(lambda r: r[2].omega), {"units": "rad s-1"}),
            "rft_warnings": (dims, note, {"units": "1"}),
        },
        coords={"mode": ("mode", list(MODES), {"units": "1"}),
                "size": ("size", list(SIZES), {"units": "1"}),
                "xi_model": ("xi_model", list(XI_MODELS), {"units": "1"})},
    )
    rel = lambda v: (v.sel(size="big") - v.sel(size="small")) / abs(v.sel(size="small"))  # noqa: E731
    out["P_tilde_big_vs_small"] = rel(out["P_tilde_mean"])
    out["P_tilde_big_vs_small"].attrs = {"units": "1", "long_name": "(big - small) / small of <P_tilde>"}
    out["V_tilde_big_vs_small"] = rel(out["V_tilde_mean"])
    out["V_tilde_big_vs_small"].attrs = {"units": "1", "long_name": "(big - small) / small of <V_tilde>"}
    out.attrs.update({"periods": PERIODS, "D_m": D,
                      "rft_tolerance": tables.claims.slope_tolerance,
                      "xi_dataset_spec_hash": xi_ds.attrs["spec_hash"],
                      "xi_tier": xi_ds.attrs.get("tier", "?"),
                      "xi_source": xi_ds.attrs.get("xi_source", "?")})
    return out


def produce(ctx) -> list[Path]:
    """Measure xi (or reuse it, :func:`xi_source`), run the RFT pairs; return
    ``[xi dataset, pairs dataset]``."""
    xi_path = xi_source(ctx)
    xi_ds = xi_by_gravity(read_dataset(xi_path))
    spec = {"kind": "rft_dem_pairs", "tier": ctx.tier,
            "xi_N_m3": [[float(g), float(x)] for g, x in zip(xi_ds["gravity"].values,
                                                              xi_ds["xi_mean"].values,
                                                              strict=True)],
            "periods": PERIODS,
            "pairs": {m: {s: vars(getattr(ctx.tables.dem.pairs[m], s)) for s in SIZES}
                      for m in MODES},
            "D": ctx.tables.dem.material.D,
            "code": code_fingerprint(Path(__file__).resolve(), _RFT_ROOT)}

    def run():
        t0 = time.time()
        ds = compute(ctx.tables, xi_ds)
        ds.attrs["compute_s"] = time.time() - t0
        from rft_model.simulate import SOURCE

        return (ds, f"RFT predictions of the DEM bar-wheel pairs, xi from the "
                    f"{xi_ds.attrs['xi_source']}", SOURCE)

    return [xi_path, ensure_dataset(dataset_path(ctx.data_dir, ctx.tier), spec, run,
                                    force=ctx.force, log=ctx.log)]
