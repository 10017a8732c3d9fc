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

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import xarray as xr

from replication.datasets import (
    DatasetError,
    code_fingerprint,
    dataset_problem,
    ensure_dataset,
    read_dataset,
    spec_hash,
)
from replication.dem import runner, statistics, tiers
from replication.dem.specs import EngineOptions, SpecError
from replication.runs import xi_calibration as xc
from replication.tables import load_tables

# Parameters
#: Contact stiffness factors of the rungs, in launch order [-] (k used / k paper).
STIFFNESSES = (0.01, 0.1, 1.0)
#: Gravities of a rung, in launch order (the cheapest first: travel time ~ 1 / sqrt(g))
#: [m/s^2]; the ratios are to ``xi_calibration.G_REF``.
GRAVITIES = (39.2, xc.G_REF, xc.MOON_G)
#: Bed seeds of every rung.
SEEDS = (1, 2, 3)
#: Size checks (case, bed (length, depth) [L]) at ``SIZE_CHECK_STIFFNESS`` [-] and
#: ``SIZE_CHECK_GRAVITIES`` [m/s^2], seed ``SEEDS[0]``, against the main run of the same g.
SIZE_CHECKS = (("deep", xc.DEEP_BED_L), ("wide", xc.WIDE_BED_L))
SIZE_CHECK_STIFFNESS = 1.0
SIZE_CHECK_GRAVITIES = (39.2, xc.G_REF)
#: The size check run at every seed, its further seeds ``WIDE_SEEDS`` in a group after the
#: size checks: the seed mean of xi on that bed against the main runs', and Eq. 7's ratio on it.
WIDE_CHECK = "wide"
WIDE_SEEDS = SEEDS[1:]
#: The cross-engine check: YADE's plate (case ``CROSS_ENGINE_CASE``) on the LAMMPS beds of the
#: rung at ``CROSS_ENGINE_STIFFNESS`` [-], g in ``CROSS_ENGINE_GRAVITIES`` [m/s^2], every seed,
#: each against the LAMMPS plate on the same bed.
CROSS_ENGINE_STIFFNESS = 0.01
CROSS_ENGINE_GRAVITIES = (39.2, xc.G_REF)
CROSS_ENGINE_CASE = "yade"
#: The rung [-] after which the cross-engine check runs (before the dear f = 1 rung).
CROSS_ENGINE_AFTER = 0.1
#: The engine a tier must run: beds settle directly at f = 1 in LAMMPS only
#: (``docs/decisions.md#paper-yade-settling``).
ENGINE = "lammps"
#: Wall time of the bed and of the plate of one case at ``BASE_CASE`` [s], one process on a
#: shared core (``docs/xi_ladder.md``); :func:`cost_s` scales them.
BASE_CASE = {"stiffness_factor": 0.01, "g": xc.G_REF, "bed_L": xc.BED_L}
BASE_COST_S = {"bed": 54.0, "plate": 91.0}


def case(f: float, g: float, seed: int, name: str = "main", bed_L=xc.BED_L) -> dict:
    """One plate case of the ladder (the quick calibration's plate and speed at stiffness f)."""
    return {"case": name, "g": g, "seed": seed, "bed_L": bed_L,
            "speed_factor": xc.SPEED_FACTOR, "stiffness_factor": f}


def yade_case(tables, tier: str, f: float, g: float, seed: int) -> dict:
    """YADE's plate on the LAMMPS bed of the main case (f, g, seed): the bed read from the
    LAMMPS bed's ``bed.npz``, not rebuilt (``xi_calibration.BED_FIELDS``)."""
    lammps = tiers.bed_spec(tables, tier, g, xc.plate_length(tables), seed).engine
    return {**case(f, g, seed, CROSS_ENGINE_CASE), "engine": EngineOptions(),
            "imported_from": lammps}


def rungs(tables=None, tier: str = "paper") -> list[tuple[str, list[dict]]]:
    """``[(label, cases)]`` in launch order: the rungs of ``STIFFNESSES`` (gravities in the
    order of ``GRAVITIES``, seeds within) with the cross-engine check after the rung
    ``CROSS_ENGINE_AFTER``, then the size checks.  ``tables`` (default: the package's) and ``tier`` name the
    LAMMPS engine the cross-engine check reads its beds from."""
    tables = load_tables() if tables is None else tables
    out = [(f"rung f={f:g}", [case(f, g, s) for g in GRAVITIES for s in SEEDS])
           for f in STIFFNESSES]
    cross = [yade_case(tables, tier, CROSS_ENGINE_STIFFNESS, g, s)
             for g in CROSS_ENGINE_GRAVITIES for s in SEEDS]
    checks = [case(SIZE_CHECK_STIFFNESS, g, SEEDS[0], name, bed)
              for name, bed in SIZE_CHECKS for g in SIZE_CHECK_GRAVITIES]
    wide = [case(SIZE_CHECK_STIFFNESS, g, s, WIDE_CHECK, dict(SIZE_CHECKS)[WIDE_CHECK])
            for g in SIZE_CHECK_GRAVITIES for s in WIDE_SEEDS]
    i = STIFFNESSES.index(CROSS_ENGINE_AFTER) + 1
    return (out[:i] + [(f"cross-engine f={CROSS_ENGINE_STIFFNESS:g}", cross)] + out[i:]
            + [(f"size checks f={SIZE_CHECK_STIFFNESS:g}", checks),
               (f"{WIDE_CHECK}-bed seeds f={SIZE_CHECK_STIFFNESS:g}", wide)])


def cases(tables=None, tier: str = "paper") -> list[dict]:
    """Every case of :func:`rungs`, in launch order."""
    return [c for _, group in rungs(tables, tier) for c in group]


def check_tier(tables, tier: str) -> None:
    """Raise ``SpecError`` unless the tier's engine is ``ENGINE``."""
    engine = tiers.tier_of(tables, tier).engine
    if engine != ENGINE:
        raise SpecError(f"tier: {tier!r} runs {engine}; the xi ladder settles its beds "
                        f"directly at f = 1, which needs {ENGINE}: give --tier paper")


def cost_s(c: dict) -> dict:
    """Projected wall time [s] of the bed and of the plate of case ``c``: ``BASE_COST_S``
    times sqrt(f / f_0) sqrt(g_0 / g) times the bed's area over the base bed's; a YADE plate
    (the cross-engine check) at YADE's throughput (``tiers.THROUGHPUT``), on the LAMMPS bed of
    its main case (no bed of its own to build)."""
    b = BASE_CASE
    scale = (math.sqrt(c["stiffness_factor"] / b["stiffness_factor"]) * math.sqrt(b["g"] / c["g"])
             * (c["bed_L"][0] * c["bed_L"][1]) / (b["bed_L"][0] * b["bed_L"][1]))
    cost = {k: v * scale for k, v in BASE_COST_S.items()}
    if c["case"] == CROSS_ENGINE_CASE:
        slower = tiers.THROUGHPUT[ENGINE] / tiers.THROUGHPUT["yade"]
        cost = {"bed": 0.0, "plate": cost["plate"] * slower}
    return cost


def scenes(tables, tier: str, c: dict, data_dir: Path, force: bool = False):
    """``xi_calibration.case_scenes`` of case ``c``, its scenes named with f and the bed."""
    spec, beds, plate = xc.case_scenes(tables, tier, c, data_dir, force=force)
    f, (lx, lz) = c["stiffness_factor"], c["bed_L"]
    beds = [replace(b, name=f"{b.name} f={f:g} bed {lx:g}x{lz:g} L") for b in beds]
    return spec, beds, replace(plate, name=f"{plate.name} f={f:g} bed {lx:g}x{lz:g} L")


def plan_line(label: str, group: list[dict]) -> str:
    """The group's plates and their projected wall time on one process, beds and plates."""
    cost = [cost_s(c) for c in group]
    beds, plates = (sum(x[k] for x in cost) for k in ("bed", "plate"))
    where = ("each on its own bed" if beds else
             f"on the LAMMPS beds of the rung f={CROSS_ENGINE_STIFFNESS:g}")
    return (f"xi ladder, {label}: {len(group)} plates, {where}, about "
            f"{(beds + plates) / 60:.0f} min of one process ({beds / 60:.0f} min beds, "
            f"{plates / 60:.0f} min plates; docs/xi_ladder.md)")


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
            "code": code_fingerprint(Path(__file__).resolve(), Path(xc.__file__).resolve(),
                                     Path(statistics.__file__).resolve())}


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
