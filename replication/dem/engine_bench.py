"""LAMMPS against YADE for ``nox -s bench``: the same bed and scene in both, in one invocation.

Measured here, side by side, on the quick tier's small walking bed built by LAMMPS and read
into YADE (``BedSpec.imported_from``; both cached under the data folder):

- particle-steps per second of one process in each engine, the two running at the same time
  (so both see the same machine), each the bar-wheel scene for ``DURATION_T_TILDE`` from the
  same bed (the scripts' own wall time: start-up excluded);
- one LAMMPS run on two MPI ranks against two single-rank runs side by side (throughput on
  two cores);
- the cost of one unit of t~ of a paper-stiffness run in each engine: the paper tier's bed
  (grains) times the steps per unit t~ at the step each engine's collision check allows
  (``replication.dem.collision_check``), over the measured speed.

A step's cost per grain barely depends on the stiffness (a settled bed's contact count does
not), so the speeds measured on the quick bed serve the paper tier's.
"""
from __future__ import annotations

import dataclasses
import math
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from replication.dem import runner, tiers
from replication.dem.assemble import load_result
from replication.dem.specs import EngineOptions
from replication.resources import default_data_dir
from replication.tables import load_tables

#: Length of each benchmark run [units of sqrt(L/g)].
DURATION_T_TILDE = 0.3
#: The collision check's largest passing dt_factor in each engine (``collision_check --ladder``;
#: YADE's from the tier comments of ``paper_tables.yaml``).
ALLOWED_DT_FACTOR = {"yade": 0.025, "lammps": 0.025}


def bench_runs(tables):
    """(LAMMPS run, YADE run) of the quick small walking test on one LAMMPS bed."""
    quick = tiers.run_specs(tables, "walking", "quick", duration_t_tilde=DURATION_T_TILDE)
    base = quick["small"]
    lammps = EngineOptions(name="lammps",
                           version=tables.modelling.dem_tiers["paper"].engine_version)
    lam = dataclasses.replace(base, bed=dataclasses.replace(base.bed, engine=lammps))
    yade = dataclasses.replace(base, bed=dataclasses.replace(base.bed, imported_from=lammps))
    return lam, yade


def _timed(scene) -> dict:
    """Run ``scene`` (forced, in its own folder) and return its speed."""
    path = runner.execute(dataclasses.replace(scene, force=True), log=lambda m: None)
    meta = load_result(path)["meta"]
    n = meta["n_grains_end"] + meta["removed_grains"]
    steps = meta["iterations"]
    return {"grains": n, "steps": steps, "wall_s": meta["wall_time_s"],
            "particle_steps_per_s": n * steps / meta["wall_time_s"]}


def run(data_dir: Path | None = None):
    """Yield report lines (beds cached under ``data_dir``, default ``./data``)."""
    data_dir = default_data_dir() if data_dir is None else Path(data_dir)
    tables = load_tables()
    lam, yade = bench_runs(tables)
    for bed_scene in runner.bed_scenes(yade.bed, data_dir):
        runner.execute(bed_scene, log=lambda m: None)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)

        def scene(run, name, ranks=1):
            s = runner.wheel_scene(run, data_dir, checkpoint_wall_s=1e9, ranks=ranks)
            return dataclasses.replace(s, folder=tmp / name)

        with ThreadPoolExecutor(2) as pool:
            pair = pool.map(_timed, [scene(lam, "lammps"), scene(yade, "yade")])
            one = dict(zip(("lammps", "yade"), pair, strict=True))
        two_ranks = _timed(scene(lam, "lammps_2ranks", ranks=2))
        start = time.perf_counter()
        with ThreadPoolExecutor(2) as pool:
            side = list(pool.map(_timed, [scene(lam, "side0"), scene(lam, "side1")]))
        side_wall = time.perf_counter() - start
    g = one["lammps"]["grains"]
    yield (f"bed: the quick tier's small walking bed, {g} grains (LAMMPS-built, read into "
           f"YADE), {DURATION_T_TILDE:g} t~ of the bar-wheel scene in each engine")
    for name, r in one.items():
        yield (f"{name:>7}: {r['particle_steps_per_s']:.3g} particle-steps/s on one core "
               f"({r['steps']} steps in {r['wall_s']:.1f} s)")
    ratio = one["lammps"]["particle_steps_per_s"] / one["yade"]["particle_steps_per_s"]
    yield f"LAMMPS / YADE per core: {ratio:.1f}x"
    side_sum = sum(r["particle_steps_per_s"] for r in side)
    yield (f"two cores: one LAMMPS run on 2 MPI ranks {two_ranks['particle_steps_per_s']:.3g} "
           f"particle-steps/s ({two_ranks['particle_steps_per_s'] / one['lammps']['particle_steps_per_s']:.2f}x "
           f"one rank); two 1-rank runs side by side {side_sum:.3g} in all "
           f"({side_sum / two_ranks['particle_steps_per_s']:.2f}x the 2-rank run; "
           f"{side_wall:.0f} s of wall time)")
    yield "cost of one t~ of a paper-stiffness run (the paper tier's beds), one core:"
    for size, r in tiers.run_specs(tables, "walking", "paper").items():
        est = tiers.cost_estimate(r)
        per_t = {}
        for engine, f in ALLOWED_DT_FACTOR.items():
            steps = math.ceil(r.t_scale / (f * r.bed.contact.time_unit))
            per_t[engine] = est["grains"] * steps / one[engine]["particle_steps_per_s"]
        yield (f"  {size}: {est['grains']:.0f} grains; LAMMPS {per_t['lammps'] / 60:.1f} min, "
               f"YADE {per_t['yade'] / 60:.1f} min per t~ ({per_t['yade'] / per_t['lammps']:.1f}x; "
               f"steps at dt_factor {ALLOWED_DT_FACTOR['lammps']:g} and "
               f"{ALLOWED_DT_FACTOR['yade']:g})")
