"""Calibrate the RFT medium constant xi of the DEM grains in YADE, at several gravities.

A horizontal bar-plate (the bar wheel's line of 0.8 mm spheres, rotation blocked) is pushed
straight down at a constant speed into a settled 2D bed (``yade_scripts/xi_calibration.py``).
With alpha_z(0, pi/2) = 1 for this motion (Li et al., Science 339:1408, 2013;
``../shared/reference/rft.md``), the RFT stress is sigma_z = xi * depth, so xi [N/m^3] is the
least-squares slope through the origin of p = F_z / (L D) against depth over ``FIT_RANGE_L``
(:func:`fit_xi`; the free-line slope is kept too).  Slonaker et al. (Phys. Rev. E 95, 052901,
2017, Eq. 7) argue xi = rho g xi_hat(mu, mu_w): xi(39.2)/xi(9.8) = 4 and
xi(1.62)/xi(9.8) = 0.165 for the same grains.

Engines: a plate runs in the engine of its bed (the tier's, or a case's ``engine``; see
``BED_FIELDS``): YADE's ``yade_scripts/xi_calibration.py`` or LAMMPS's
``lammps_scripts/xi_plate.py``, the same scene, sampling and result (``docs/engines.md``).

Runs (each on its own settled bed, built by ``yade_scripts/build_bed.py`` through
``replication.dem.runner``; contact law and time-step rule those of the DEM bar-wheel runs,
``replication.dem.tiers``, at the stiffness pinned in ``STIFFNESS_FACTOR``):

- ``main``: every gravity of ``GRAVITIES`` x every seed of ``SEEDS``, bed ``BED_L`` (length,
  depth in units of the plate length L), speed ``SPEED_FACTOR`` sqrt(g L), stiffness
  ``STIFFNESS_FACTOR``;
- checks (``CHECKS``), seed 1, against the main run of the same g: ``slow`` (half the speed,
  same bed), ``wide`` and ``deep`` (a longer / a deeper bed);
- the stiffness ladder, case ``stiff``: the main run at each factor of ``STIFFNESS_LADDER``, at
  both DEM gravities and the seeds ``LADDER_SEEDS``, each on the main run's bed stiffened to
  that factor (``yade_scripts/stiffen_bed.py``: the same packing, so the change of xi is the
  contacts' alone; a 3.5 x 1.2 L bed settled afresh at f = 0.004 and 39.2 m/s^2 did not come to
  rest within its budget).  A contact's overlap grows as m g / k, so to first order in it
  xi(g, f) = xi_inf(g) (1 + c g / f) and the ratio xi(39.2)/xi(9.8) is linear in 1 / f; its
  intercept (:func:`ladder_fit`) is the ratio of infinitely stiff grains, Eq. 7's subject.
  Measured (f = 0.001, 0.002, 0.004; seeds 1 and 2): the ratio rises 3.27, 3.67, 4.47 +- 0.42,
  by more per halving of 1 / f, so it is not yet in the first-order regime and the intercept is
  a guide, not a limit; at 0.004 the two seeds give 3.92 and 5.11 (the rung's own seed scatter,
  9 %, sets its error).

Dataset ``data/xi_calibration.nc`` for the quick tier (``xi_calibration_<tier>.nc`` otherwise):
dimensions ``run`` and ``sample``; per run its inputs, the force-depth curve, the fitted xi and
the curve's linearity; per gravity the seed mean, its standard error (seed scatter pooled over
the gravities) and the ratio to g = 9.8 with Eq. 7's prediction; the checks as attributes.

Reproduce: ``python -m replication figure xi --tier quick`` (or ``produce(ctx)``).  Cost on one
free core (about 1.2e6 particle-steps/s), at f = 0.001: about 2,000 grains x 5.8e4 steps =
1.5 min for a run at g = 9.8, 0.8 min at 39.2, 2.4 min at 1.62, beds about 1.5 min each; a run
or bed at stiffness f costs sqrt(f / 0.001) times that (the time step goes as 1 / sqrt(f)).
The quick set (15 plates, 12 beds at f = 0.001; 8 plates, 7 beds on the ladder) is about
1.5 h of one core, 2-3 times longer on a shared machine.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import code_fingerprint, ensure_dataset, spec_hash
from replication.dem import engines, runner, tiers
from replication.dem.engines.schema import PLATE_SERIES
from replication.dem.specs import ContactSpec, EngineOptions

# Parameters
#: Gravities [m/s^2]: the DEM pairs' two (Figs. 6-8) and the Moon's, where Eq. 7 predicts
#: xi(1.62)/xi(9.8) = 0.165; a run there costs 2.5x one at 9.8 (travel time ~ 1/sqrt(g)).
DEM_GRAVITIES = (9.8, 39.2)
MOON_G = 1.62
GRAVITIES = DEM_GRAVITIES + (MOON_G,)
#: Reference gravity of the ratios [m/s^2].
G_REF = 9.8
#: Bed seeds of the main runs; the Moon's, 2.5 times dearer each, has the first two.
SEEDS = (1, 2, 3)
MOON_SEEDS = (1, 2)
#: Plate speed / sqrt(g L) [-].  The dynamic pressure rho v^2 against the penetration
#: resistance xi d ~ 10 rho g d (measured) is v^2 / (10 g d) = 0.01 at d = 0.1 L, the start of
#: the fitted range, and less below; the ``slow`` run (half the speed) measures the effect.
SPEED_FACTOR = 0.1
#: Deepest plate bottom below the mean surface [L].
MAX_DEPTH_L = 0.35
#: Fitted depth range [L]: from about 2.6 mean grain diameters (0.1 L = 1.68 mm; above it the
#: plate meets individual surface grains) to the deepest point.
FIT_RANGE_L = (0.10, 0.35)
#: Initial clearance of the plate's bottom above the highest grain top [sphere radii].
START_GAP_R = 0.1
#: Depth between samples [L] (forces averaged over every step in between).
SAMPLE_DEPTH_L = 0.002
#: Main bed (length, depth) [L]: the plate (1 L) sits in the middle with 1.25 L of bed either
#: side and 0.85 L below its deepest point.  A 0.8 L bed (0.45 L below) gave an xi 11-17 %
#: higher than a 1.2 L one (the floor props up the soft contacts' force chains), so the main bed
#: is the deeper one and the ``deep`` check goes deeper still.
BED_L = (3.5, 1.2)
#: Size checks (length, depth) [L].
WIDE_BED_L = (5.0, 1.2)
DEEP_BED_L = (3.5, 1.6)
#: Speed check factor [-].
SLOW_FACTOR = 0.5
#: Checks (case, gravities [m/s^2]), each against the main run of the same g and seed 1.
#: At 39.2 a run to the same depth costs half the steps of one at 9.8 (travel time ~ 1/sqrt(g)),
#: so every check runs there; the speed and depth checks also at 9.8, because the ratio
#: xi(39.2)/xi(9.8) is the point.
CHECKS = (("slow", (39.2, 9.8)), ("wide", (39.2,)), ("deep", (39.2, 9.8)))
#: Stiffness factor of the main runs, pinned per tier [-] (k used / k paper; damping rescaled
#: by sqrt, time step from ``replication.dem.specs``).  Tiers not listed follow
#: ``modelling.dem_tiers``.  0.001 keeps the Moon runs affordable (2.4 min each).
STIFFNESS_FACTOR = {"quick": 0.001}
#: Stiffness ladder [-]: the main run repeated at these factors (case ``stiff``), at
#: ``DEM_GRAVITIES`` and, per factor, the seeds of ``LADDER_SEEDS``.  Up to 0.004 a kinematic
#: plate's curve stays linear (a 10-sphere plate at 0.01 stick-slips, see ``SMOKE_STIFFNESS``).
#: Both seeds at both factors (the seed-2 bed at 9.8 m/s^2 that once fell through its floor in
#: the 0.002 -> 0.004 stage was a stiffener fault, mended: ``yade_scripts/stiffen_bed.py``).
STIFFNESS_LADDER = (0.002, 0.004)
LADDER_SEEDS = {0.002: (1, 2), 0.004: (1, 2)}
#: Linearity tolerance: largest deviation of the mean pressure in ``N_BINS`` equal depth bins
#: of the fitted range from the fitted line, relative to the fitted pressure at the deepest
#: point [-].
LINEARITY_TOL = 0.15
N_BINS = 5
#: Smallest number of samples a fit accepts.
MIN_FIT_SAMPLES = 10

#: Case keys that set fields of its bed beyond the tier's (``BedSpec``): ``engine``
#: (``EngineOptions``: the engine that builds the bed and runs the plate), ``imported_from``
#: (a YADE bed read from that engine's bed of the same fields) and ``rest_hold``.
BED_FIELDS = ("engine", "imported_from", "rest_hold")


class CalibrationError(ValueError):
    """A calibration input or result that cannot give xi; the message names it and the fix."""


def plate_length(tables) -> float:
    """Plate length L [m]: the bar length of the small DEM tests (16.8 mm, Figs. 6-8)."""
    return tables.dem.pairs["walking"].small.L


def plate_width(tables) -> float:
    """Plate width D [m]: the paper's 2D depth D = 0.8 mm (Sec. Extraplanetary Applications)."""
    return tables.dem.material.D


def cases(tier: str, gravities=GRAVITIES, seeds=SEEDS, checks: bool = True) -> list[dict]:
    """The runs of a calibration, in launch order: the main runs at g >= 9.8, the checks, then
    the expensive low gravity (``MOON_SEEDS`` among ``seeds``).

    Checks (``CHECKS``, against the main run of the same g and seed): ``slow`` (half speed,
    same bed), ``wide``, ``deep`` (larger beds); with them the stiffness ladder (``stiff``:
    ``STIFFNESS_LADDER`` x ``DEM_GRAVITIES`` x ``LADDER_SEEDS``).
    """
    order = sorted(gravities, key=lambda g: (g < G_REF, -g))  # 39.2, 9.8, then 1.62
    out = []
    for g in order:
        for s in seeds:
            if g >= G_REF:
                out.append({"case": "main", "g": g, "seed": s, "bed_L": BED_L,
                            "speed_factor": SPEED_FACTOR})
    if checks:
        s = seeds[0]
        for case, gs in CHECKS:
            for g in gs:
                c = {"case": case, "g": g, "seed": s, "bed_L": BED_L, "speed_factor": SPEED_FACTOR}
                if case == "slow":
                    c["speed_factor"] = SPEED_FACTOR * SLOW_FACTOR
                elif case == "wide":
                    c["bed_L"] = WIDE_BED_L
                elif case == "deep":
                    c["bed_L"] = DEEP_BED_L
                out.append(c)
        for f in STIFFNESS_LADDER:
            for g in (g for g in order if g in DEM_GRAVITIES):
                for s in (s for s in seeds if s in LADDER_SEEDS[f]):
                    out.append({"case": "stiff", "g": g, "seed": s, "bed_L": BED_L,
                                "speed_factor": SPEED_FACTOR, "stiffness_factor": f,
                                "stiffened": True})
    for s in (s for s in seeds if s in MOON_SEEDS):
        for g in order:
            if g < G_REF:
                out.append({"case": "main", "g": g, "seed": s, "bed_L": BED_L,
                            "speed_factor": SPEED_FACTOR})
    return out


def stiffness_factor(tables, tier: str, case: dict | None = None) -> float:
    """Contact stiffness factor of a case [-]: ``case["stiffness_factor"]``, else the pinned
    ``STIFFNESS_FACTOR[tier]``, else the DEM tier's (``modelling.dem_tiers``)."""
    if case is not None and "stiffness_factor" in case:
        return float(case["stiffness_factor"])
    if tier in STIFFNESS_FACTOR:
        return STIFFNESS_FACTOR[tier]
    return tiers.tier_of(tables, tier).stiffness_factor


def bed_of(tables, tier: str, case: dict):
    """The ``BedSpec`` of a case (the tier's contact law and time step rule, the case's size
    and stiffness, and the fields of ``BED_FIELDS`` it names)."""
    L = case.get("L", plate_length(tables))
    base = tiers.bed_spec(tables, tier, case["g"], L, case["seed"])
    contact = replace(base.contact, stiffness_factor=stiffness_factor(tables, tier, case))
    soft = stiffness_factor(tables, tier) if case.get("stiffened") else None
    for k in ("engine", "imported_from"):
        if k in case and not isinstance(case[k], EngineOptions):
            raise CalibrationError(f"case {k}: {case[k]!r}; give a replication.dem.specs."
                                   "EngineOptions, e.g. EngineOptions('lammps', '20210929')")
    return replace(base, contact=contact, length_L=float(case["bed_L"][0]),
                   depth_L=float(case["bed_L"][1]), stiffened_from=soft,
                   **{k: case[k] for k in BED_FIELDS if k in case})


def plate_kind(bed) -> str:
    """Cache kind of a plate run on ``bed`` (``runner.SCENE_CODE``): ``xi`` on a bed settled
    from its fill, ``stiff_xi`` on a stiffened bed, ``rest_`` before either on a bed held at
    rest (its key then fingerprints the scripts that made the bed); ``lammps_xi`` on a LAMMPS
    bed, ``imported_xi`` on a YADE bed read from one (``Engine.plate_kind``)."""
    return bed.engine.engine.plate_kind(bed)


def run_spec(tables, tier: str, case: dict, max_depth_L=MAX_DEPTH_L) -> dict:
    """The hashed, engine-neutral spec of one plate run (``case["L"]`` overrides the plate
    length, for the smoke check only)."""
    L = case.get("L", plate_length(tables))
    d = tables.dem.material.wheel_sphere_diameter
    n = int(round(L / d))
    if abs(n * d - L) > 1e-6 * L:
        raise CalibrationError(f"plate L = {L} m is not a whole number of {d} m spheres")
    bed = bed_of(tables, tier, case)
    speed = case["speed_factor"] * math.sqrt(case["g"] * L)  # [m/s]
    return {"kind": "xi_plate", "tier": tier, "case": case["case"], "bed": bed.to_json(),
            "plate": {"L": L, "n_spheres": n, "sphere_radius": 0.5 * d, "speed": speed,
                      "speed_factor": case["speed_factor"], "max_depth_L": max_depth_L,
                      "x_centre_L": 0.5 * bed.length_L, "start_gap_r": START_GAP_R},
            "sample_depth_L": SAMPLE_DEPTH_L,
            "code": code_fingerprint(*runner.scene_code(plate_kind(bed)))}


def plate_input(spec: dict, bed_file: Path, dt: float) -> dict:
    """What the plate script of the bed's engine reads (``yade_scripts/xi_calibration.py``,
    ``lammps_scripts/xi_plate.py``; ``dt`` [s]: the bed's ``contact.dt``); YADE's options only
    for YADE."""
    b, p = spec["bed"], spec["plate"]
    contact, engine = ContactSpec(**b["contact"]), b["engine"]
    every = max(1, int(round(spec["sample_depth_L"] * p["L"] / (p["speed"] * dt))))
    own = {k: v for k, v in engine.items() if k not in ("name", "version")}
    return {"bed_file": str(bed_file),
            "material": contact.material_json(), "law": contact.law,
            "series": list(PLATE_SERIES), "dt": dt, **own, "g": b["g"], "L": p["L"],
            "n_spheres": p["n_spheres"], "sphere_radius": p["sphere_radius"],
            "speed": p["speed"], "max_depth_L": p["max_depth_L"], "x_centre_L": p["x_centre_L"],
            "start_gap_r": p["start_gap_r"], "sample_every": every}


def case_scenes(tables, tier: str, case: dict, data_dir: Path, *, force=False,
                max_depth_L=MAX_DEPTH_L) -> tuple[dict, list[runner.Scene], runner.Scene]:
    """The spec of one case, the scenes that make its bed (a stiffened bed's soft parent
    first) and the plate scene that needs them.

    The scenes go through ``replication.dem.runner`` (``execute`` here, ``run_scenes`` on an
    executor), cached by spec and by the fingerprint of ``runner.SCENE_CODE[plate_kind(bed)]``,
    each in the engine of the case's bed (its ``plate_script``); ``force`` recomputes the plate, never
    the shared bed.
    """
    data_dir = Path(data_dir).resolve()  # YADE runs inside the cache folder
    spec = run_spec(tables, tier, case, max_depth_L)
    bed = bed_of(tables, tier, case)
    beds = runner.bed_scenes(bed, data_dir)
    kind = plate_kind(bed)
    f = f" f={bed.contact.stiffness_factor:g}" if case["case"] == "stiff" else ""
    engine = bed.engine.engine
    on = (f" ({engine.name})" if engine is not engines.DEFAULT
          else f" (on a {bed.imported_from.name} bed)" if bed.imported_from else "")
    plate = runner.Scene(engine.plate_script, runner.keyed_spec(kind, spec),
                         plate_input(spec, beds[-1].result_path, bed.contact.dt),
                         runner.cache_dir(data_dir, kind, spec), "result.npz",
                         name=f"xi {case['case']} g={case['g']:g} seed={case['seed']}{f}{on}",
                         needs=(beds[-1].folder,), force=force, engine=engine.name)
    return spec, beds, plate


def run_case(tables, tier: str, case: dict, data_dir: Path, *, force=False, log=print,
             progress=False, max_depth_L=MAX_DEPTH_L) -> tuple[dict, Path]:
    """Build (or reuse) the case's bed, run (or reuse) the plate, in this process; return
    (spec, result.npz)."""
    spec, beds, plate = case_scenes(tables, tier, case, data_dir, force=force,
                                    max_depth_L=max_depth_L)
    for bed in beds:
        runner.execute(bed, log=log, progress=progress)
    return spec, runner.execute(plate, log=log, progress=progress)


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


#: Smoke check (CI; about 40 s on one free core): the full plate in a bed of ``SMOKE_BED_L``
#: plate lengths at the smoke tier's time-step factor (0.1) but the soft contacts of the quick
#: calibration (``SMOKE_STIFFNESS``): with the smoke tier's stiffer contacts (0.01) a kinematic
#: plate stick-slips (the force drops to zero between force-chain collapses; measured
#: linearity 0.4-0.55 with a 10-sphere plate), and softer contacts also allow the larger step.
SMOKE_BED_L = (2.0, 0.6)
SMOKE_SPEED_FACTOR = 0.1
SMOKE_STIFFNESS = 0.001
#: Linearity tolerance of the smoke check [-]: the bin means of a single small-bed run scatter
#: by up to a few tens of percent; the smoke checks the pipeline and the sign and order of
#: magnitude of xi, the committed dataset the physics (``LINEARITY_TOL``).
SMOKE_LINEARITY_TOL = 0.3


def smoke_cases(gravities=(G_REF,), seed: int = 1) -> list[dict]:
    """The smoke runs (one per gravity)."""
    return [{"case": "main", "g": g, "seed": seed, "bed_L": SMOKE_BED_L,
             "speed_factor": SMOKE_SPEED_FACTOR, "stiffness_factor": SMOKE_STIFFNESS}
            for g in gravities]


def smoke_calibration(tables, data_dir, g: float = G_REF, seed: int = 1, log=print) -> dict:
    """Build a small bed, push the plate into it, return the fit (see :func:`fit_xi`).

    Returns the fit dict plus ``depth`` [m], ``F_z`` [N], ``L`` [m], ``area`` [m^2] and
    ``fit_range`` [m].
    """
    L = plate_length(tables)
    case = smoke_cases((g,), seed)[0]
    _, res = run_case(tables, "smoke", case, data_dir, log=log)
    c, meta = _load(res)
    area = L * plate_width(tables)
    rng = (FIT_RANGE_L[0] * L, FIT_RANGE_L[1] * L)
    fit = fit_xi(c["depth"], c["F_z"], area, rng)
    fit.update({"depth": c["depth"], "F_z": c["F_z"], "L": L, "area": area, "fit_range": rng,
                "meta": meta})
    return fit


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


def dataset_path(data_dir: Path, tier: str) -> Path:
    """``xi_calibration.nc`` for the quick tier (the committed one), else with the tier."""
    return Path(data_dir) / ("xi_calibration.nc" if tier == "quick" else f"xi_calibration_{tier}.nc")


def dataset_spec(ctx, case_list) -> dict:
    return {"kind": "xi_calibration", "tier": ctx.tier,
            "runs": [run_spec(ctx.tables, ctx.tier, c) for c in case_list],
            "fit_range_L": list(FIT_RANGE_L), "linearity_tol": LINEARITY_TOL,
            "code": code_fingerprint(Path(__file__).resolve())}


def engine_source(names, log=print) -> str:
    """The dataset's ``source``: each engine's installed release and the plate script it ran,
    in the engines' order (``log``: kept for the callers' signature)."""
    return "; ".join(e.source(e.plate_script) for e in engines.ENGINES.values() if e.name in names)


def produce(ctx, workers: int | None = None) -> list[Path]:
    """Run (or reuse) every calibration run at ``ctx.tier``; write the dataset; return its path.

    The runs go through the executor seam (``ctx.executor``: a Dask cluster's workers, or
    ``workers`` local processes, default 2), each plate as soon as its bed has settled.  Smoke
    tier: the smoke bed and contacts (``smoke_cases``) at g = 9.8 and 39.2, one seed, no checks
    (the pipeline, not the physics; about 2 x 40 s on one core).
    """
    if ctx.tier == "smoke":  # the smoke bed at both DEM gravities, one seed
        case_list = smoke_cases(DEM_GRAVITIES)
    else:
        case_list = cases(ctx.tier)
    spec = dataset_spec(ctx, case_list)
    path = dataset_path(ctx.data_dir, ctx.tier)

    def compute():
        t0 = time.time()
        scenes = [case_scenes(ctx.tables, ctx.tier, c, ctx.data_dir, force=ctx.force)
                  for c in case_list]
        # beds first, each once (a bed is shared by the slow check and by the ladder's
        # stiffened beds), soft parents before the beds stiffened from them
        beds = list({b.folder: b for s in scenes for b in s[1]}.values())
        results = runner.run_scenes(beds + [s[2] for s in scenes],
                                    executor=ctx.executor, workers=workers, log=ctx.log,
                                    progress=ctx.progress)
        ds = build_dataset(ctx.tables, ctx.tier, [s[0] for s in scenes],
                           results[len(beds):])
        ds.attrs["total_wall_time_s"] = time.time() - t0
        return (ds, f"RFT xi of the DEM grains from vertical plate penetration, tier {ctx.tier}",
                engine_source({p.engine for _, _, p in scenes}, ctx.log))

    return [ensure_dataset(path, spec, compute, force=ctx.force, log=ctx.log)]
