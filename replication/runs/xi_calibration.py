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

import time
from pathlib import Path

from replication.datasets import code_fingerprint, ensure_dataset
from replication.dem import engines, runner

from . import xi_cases, xi_fit
from .xi_cases import (  # noqa: F401 - the calibration's face
    BED_FIELDS,
    BED_L,
    CHECKS,
    DEEP_BED_L,
    DEM_GRAVITIES,
    FIT_RANGE_L,
    G_REF,
    GRAVITIES,
    LADDER_SEEDS,
    LINEARITY_TOL,
    MAX_DEPTH_L,
    MIN_FIT_SAMPLES,
    MOON_G,
    MOON_SEEDS,
    N_BINS,
    SAMPLE_DEPTH_L,
    SEEDS,
    SLOW_FACTOR,
    SMOKE_BED_L,
    SMOKE_LINEARITY_TOL,
    SMOKE_SPEED_FACTOR,
    SMOKE_STIFFNESS,
    SPEED_FACTOR,
    START_GAP_R,
    STIFFNESS_FACTOR,
    STIFFNESS_LADDER,
    WIDE_BED_L,
    CalibrationError,
    bed_of,
    case_scenes,
    cases,
    plate_input,
    plate_kind,
    plate_length,
    plate_width,
    run_case,
    run_spec,
    smoke_cases,
    stiffness_factor,
)
from .xi_fit import (  # noqa: F401 - the calibration's face
    _check,
    _load,
    _with_ladder,
    build_dataset,
    fit_xi,
    ladder_fit,
)

#: The modules whose code makes the calibration's dataset: its cases, its reductions and this.
CODE = tuple(Path(m.__file__).resolve() for m in (xi_cases, xi_fit)) + (Path(__file__).resolve(),)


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


def dataset_path(data_dir: Path, tier: str) -> Path:
    """``xi_calibration.nc`` for the quick tier (the committed one), else with the tier."""
    return Path(data_dir) / ("xi_calibration.nc" if tier == "quick" else f"xi_calibration_{tier}.nc")


def dataset_spec(ctx, case_list) -> dict:
    return {"kind": "xi_calibration", "tier": ctx.tier,
            "runs": [run_spec(ctx.tables, ctx.tier, c) for c in case_list],
            "fit_range_L": list(FIT_RANGE_L), "linearity_tol": LINEARITY_TOL,
            "code": code_fingerprint(*CODE)}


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
