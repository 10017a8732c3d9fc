"""Eq. 7 at the paper's stiffness: the xi plate in LAMMPS on a ladder of contact stiffness.

Slonaker et al. (Phys. Rev. E 95, 052901, 2017, Eq. 7) argue xi = rho g xi_hat(mu, mu_w) for
Coulomb grains, so xi(39.2)/xi(9.8) = 4 and xi(1.62)/xi(9.8) = 0.165.  The YADE calibration
(:mod:`replication.runs.xi_calibration`) measures the ratio at soft contacts, where it rises
with the stiffness; this ladder measures it up to the paper's stiffness, f = 1, in the paper's
engine.

Cases (:func:`rungs`, cheapest first, so that an interrupted launch has finished the cheap
rungs):

- the rungs ``STIFFNESSES``, each at ``GRAVITIES`` (in that order) x ``SEEDS``: the quick
  calibration's plate, speed, depth window and fit (``xi_calibration.BED_L``,
  ``SPEED_FACTOR``, ``MAX_DEPTH_L``, ``FIT_RANGE_L``) at the tier's engine, step and rest
  hold (``modelling.dem_tiers.paper``: LAMMPS, dt_factor 0.025, beds held at rest), each bed
  settled directly at its f (no stiffening stages: LAMMPS settles a bed at f = 1 itself);
- then the size checks ``SIZE_CHECKS`` at f = ``SIZE_CHECK_STIFFNESS``, seed ``SEEDS[0]``,
  g in ``SIZE_CHECK_GRAVITIES``: the deeper and the wider bed of the quick calibration;
- then the wider bed's further seeds ``WIDE_SEEDS``, so that its seed mean is set against the
  main runs' with an interval (one seed against one cannot tell a bed's effect from the
  seeds' scatter).

Dataset ``data/xi_ladder_<tier>.nc`` (:func:`build_dataset`), rewritten as each plate
finishes with every plate done so far (:func:`produce`): the calibration's per-run
variables (dimension ``run``); per stiffness and gravity the seed mean of xi, its seed scatter,
and the ratio xi(g)/xi(9.8) with its 95 % interval over the seeds (Fieller's,
``replication.dem.statistics.ratio_interval``) beside Eq. 7's g / 9.8; and the size checks'
change of xi against the seed scatter, with the ratio of their seed means to the main runs'.

Cost rule (``docs/xi_ladder.md``): a bed or a plate costs grains x steps; its steps go as
sqrt(f) (the step dt ~ 1 / sqrt(f)) times its travel time ~ 1 / sqrt(g) (speed ~ sqrt(g L),
settling ~ sqrt(L / g)), its grains as the bed's area, so :func:`cost_s` scales the one
measured bed and plate of ``BASE_COST_S``.  The f = 1 rung is about ten times the f = 0.1
rung's cost, and the 1.62 m/s^2 runs 2.5 times those at 9.8.

Reproduce: ``python -m replication figure xi_ladder --tier paper`` (resumable: a relaunch
reuses every finished bed and plate); ``python -m replication status --tier paper --xi-ladder``
says how far each has got.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import xarray as xr

from replication.datasets import (
    DatasetError,
    code_fingerprint,
    dataset_problem,
    ensure_dataset,
    read_dataset,
    spec_hash,
)
from replication.dem import runner, statistics
from replication.runs import xi_calibration as xc
from replication.runs import xi_ladder_cases, xi_ladder_summary

from .xi_ladder_cases import (  # noqa: F401 - the ladder's face
    BASE_CASE,
    BASE_COST_S,
    CROSS_ENGINE_AFTER,
    CROSS_ENGINE_CASE,
    CROSS_ENGINE_GRAVITIES,
    CROSS_ENGINE_STIFFNESS,
    ENGINE,
    GRAVITIES,
    SEEDS,
    SIZE_CHECK_GRAVITIES,
    SIZE_CHECK_STIFFNESS,
    SIZE_CHECKS,
    STIFFNESSES,
    WIDE_CHECK,
    WIDE_SEEDS,
    case,
    cases,
    check_tier,
    cost_s,
    plan_line,
    rungs,
    yade_case,
)
from .xi_ladder_summary import (  # noqa: F401 - the ladder's face
    KEPT_ATTRS,
    _interval,
    _with_cross_engine,
    _with_size_checks,
    _xi,
    build_dataset,
    join_rows,
    plates_done,
    rows_of,
    run_rows,
    summarise,
)


def scenes(tables, tier: str, c: dict, data_dir: Path, force: bool = False):
    """``xi_calibration.case_scenes`` of case ``c``, its scenes named with f and the bed."""
    spec, beds, plate = xc.case_scenes(tables, tier, c, data_dir, force=force)
    f, (lx, lz) = c["stiffness_factor"], c["bed_L"]
    beds = [replace(b, name=f"{b.name} f={f:g} bed {lx:g}x{lz:g} L") for b in beds]
    return spec, beds, replace(plate, name=f"{plate.name} f={f:g} bed {lx:g}x{lz:g} L")


def status_lines(tables, tier: str, data_dir: Path) -> list[str]:
    """How far each bed and plate of the ladder has got (runs nothing): a plate the dataset
    holds is done; the others, with their beds, as ``runner.scene_status`` reads the run
    cache; under each group's plan line and its count of finished plates."""
    check_tier(tables, tier)
    held = _held(dataset_path(data_dir, tier), tables, tier)
    in_dataset = set() if held is None else set(held["run_spec_hash"].values)
    out, seen = [], set()
    for label, group in rungs():
        lines, done = [], 0
        for c in group:
            spec, beds, plate = scenes(tables, tier, c, Path(data_dir).resolve())
            if spec_hash(spec) in in_dataset:
                done += 1
                lines.append(f"  {plate.name}: done, held in {dataset_path(data_dir, tier).name}")
                continue
            for s in [*beds, plate]:
                if s.folder not in seen:
                    seen.add(s.folder)
                    state = runner.scene_status(s)
                    done += s is plate and state == "done"
                    lines.append(f"  {s.name}: {state}  [{s.folder}]")
        out += [f"{plan_line(label, group)}: {done} of {len(group)} plates done", *lines]
    return out

#: The modules whose code makes the ladder's dataset: its cases and reductions, this, the
#: calibration's (its plates and fits) and the statistics of its intervals.
CODE = (*(Path(m.__file__).resolve() for m in (xi_ladder_cases, xi_ladder_summary)),
        Path(__file__).resolve(), *xc.CODE, Path(statistics.__file__).resolve())


def dataset_path(data_dir: Path, tier: str) -> Path:
    """``xi_ladder_<tier>.nc``: apart from ``xi_calibration_<tier>.nc``, which the
    calibration (and the RFT cross-check through it) writes at every tier but the quick."""
    return Path(data_dir) / f"xi_ladder_{tier}.nc"


def dataset_spec(tables, tier: str, specs) -> dict:
    """The spec of the ladder's dataset holding the runs ``specs`` (run specs, in launch
    order); ``groups`` names the groups of :func:`rungs` it holds whole."""
    held = {spec_hash(s) for s in specs}
    whole = [label for label, group in rungs(tables, tier)
             if all(spec_hash(xc.run_spec(tables, tier, c)) in held for c in group)]
    return {"kind": "xi_ladder", "tier": tier, "groups": whole, "runs": list(specs),
            "fit_range_L": list(xc.FIT_RANGE_L), "level": statistics.LEVEL,
            "code": code_fingerprint(*CODE)}


def _held(path: Path, tables, tier: str) -> xr.Dataset | None:
    """The per-run rows of the ladder's dataset at ``path`` if today's code made it (its spec
    as :func:`dataset_spec` gives it for the runs it holds), else ``None``."""
    if not Path(path).is_file():
        return None
    try:
        ds = read_dataset(path)
    except DatasetError:
        return None
    held = set(ds["run_spec_hash"].values) if "run_spec_hash" in ds else set()
    specs = [s for s in (xc.run_spec(tables, tier, c) for c in cases(tables, tier))
             if spec_hash(s) in held]
    if not specs or dataset_problem(path, dataset_spec(tables, tier, specs)) is not None:
        return None
    return rows_of(ds)


def _take(held: xr.Dataset | None, specs) -> xr.Dataset | None:
    """The rows of ``held`` of the runs ``specs``, in their order; ``None`` unless every one
    is there."""
    if held is None:
        return None
    where = {h: i for i, h in enumerate(held["run_spec_hash"].values)}
    idx = [where.get(spec_hash(s)) for s in specs]
    return None if None in idx else held.isel(run=idx)


def groups_done(data_dir: Path, tier: str, tables) -> list[str]:
    """The labels of the groups of :func:`rungs` whose every run the dataset at ``data_dir``
    holds, as today's code makes them."""
    held = _held(dataset_path(data_dir, tier), tables, tier)
    return [label for label, group in rungs(tables, tier)
            if _take(held, [xc.run_spec(tables, tier, c) for c in group]) is not None]


def produce(ctx, workers: int | None = None) -> list[Path]:
    """Run (or reuse) every bed and plate of the ladder at ``ctx.tier``, one group of
    :func:`rungs` after another, and rewrite the dataset as each plate finishes; return its
    path.

    A plate the dataset holds is taken from it, and one whose result the run cache holds from
    there (its bed not rebuilt); the rest of each group go through ``runner.run_scenes`` on
    ``ctx.executor`` (or ``workers`` local processes, default 2), each plate as soon as its
    bed is held at rest.  The dataset holds every plate finished so far (its spec lists
    them), so a stop loses no finished plate and a lost run cache costs none.
    """
    check_tier(ctx.tables, ctx.tier)
    specs = {spec_hash(s): s for s in (xc.run_spec(ctx.tables, ctx.tier, c)
                                       for c in cases(ctx.tables, ctx.tier))}
    path = dataset_path(ctx.data_dir, ctx.tier)
    held = None if ctx.force else _held(path, ctx.tables, ctx.tier)
    rows: dict[str, xr.Dataset] = {}
    if held is not None:
        rows = {h: held.isel(run=[i]) for i, h in enumerate(held["run_spec_hash"].values)}
        ctx.log(f"reused {path}: {len(rows)} plates"
                + "".join(f", {label}" for label in groups_done(ctx.data_dir, ctx.tier,
                                                                ctx.tables)))
    rewrite = [ctx.force]

    def add(spec, result):
        rows[spec_hash(spec)] = run_rows(ctx.tables, ctx.tier, [spec], [result])

    def write():
        done = [h for h in specs if h in rows]

        def compute():
            joined = None
            for h in done:
                joined = join_rows(joined, rows[h])
            engines = {ENGINE} | ({"yade"} if CROSS_ENGINE_CASE in joined["case"].values
                                  else set())
            return (summarise(joined), f"RFT xi of the DEM grains on a stiffness ladder to the "
                                       f"paper's, tier {ctx.tier}",
                    xc.engine_source(engines, ctx.log))

        ensure_dataset(path, dataset_spec(ctx.tables, ctx.tier, [specs[h] for h in done]),
                       compute, force=rewrite[0], log=ctx.log)
        rewrite[0] = False

    for label, group in rungs(ctx.tables, ctx.tier):
        made = [(c, *scenes(ctx.tables, ctx.tier, c, ctx.data_dir, force=ctx.force))
                for c in group]
        made = [m for m in made if spec_hash(m[1]) not in rows]
        cached = [m for m in made if runner.scene_reusable(m[3])]
        for _, spec, _, plate in cached:
            ctx.log(f"reused {plate.name}: {plate.result_path}")
            add(spec, plate.result_path)
        if cached:
            write()
        todo = [m for m in made if spec_hash(m[1]) not in rows]
        if not todo:
            continue
        ctx.log(plan_line(label, [c for c, *_ in todo]))
        plates = {str(plate.folder): spec for _, spec, _, plate in todo}

        def finished(scene, result, plates=plates):
            spec = plates.get(str(scene.folder))
            if spec is not None:
                add(spec, result)
                write()

        beds = list({b.folder: b for _, _, bs, _ in todo for b in bs}.values())
        runner.run_scenes(beds + [plate for *_, plate in todo], executor=ctx.executor,
                          workers=workers, log=ctx.log, progress=ctx.progress,
                          on_done=finished)
        ctx.log(f"xi ladder, {label}: done")
    return [path]
