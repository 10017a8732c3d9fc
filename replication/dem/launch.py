"""Run every DEM pair of a tier (six runs, two at a time) and write their datasets.

Usage::

    python -m replication.dem.launch --tier quick            # all three modes
    nohup setsid python -m replication.dem.launch --tier quick > data/cache/dem/quick.log 2>&1 &
    python -m replication.dem.launch --tier paper --scheduler tcp://HOST:8786 --data-dir /shared/data

``--assemble-only`` writes the datasets of the modes whose runs have finished, without running
anything; ``--status`` says how far each bed and run has got (done, running or stopped, its last
logged step, whether a checkpoint is there to resume from), without running anything.  Relaunching the same command reuses finished beds and runs and resumes interrupted runs from
their checkpoints (every ``--checkpoint`` seconds of wall time).  ``--scheduler`` sends the beds
and runs to the workers of a Dask cluster (``replication.executor``); they write into
``--data-dir``, which must then be on a filesystem the workers share with this host.

Exit status: 0 on success; 2 on bad input, before anything runs (one line naming the option:
``--checkpoint`` outside 1 s to a day or not a number, ``--workers`` outside 1 to the CPU
count, a ``--data-dir`` that is a file, unwritable or full, a variant out of range); 3 when
``--assemble-only`` finds no mode whose two runs are done, so it wrote nothing.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from replication.datasets import OutputError, check_output_dir, is_current
from replication.dem import runner, tiers
from replication.executor import check_workers, make_executor
from replication.resources import default_data_dir
from replication.runs.dem_pairs import dataset_path, write_pair
from replication.tables import DEM_TIERS, load_tables

#: Checkpoint periods a run accepts [wall s]: more often rewrites the state more than it runs;
#: less often (a day) loses a day's work to a kill.
MIN_CHECKPOINT_S, MAX_CHECKPOINT_S = 1.0, 86400.0
EXIT_BAD_INPUT, EXIT_NOTHING_DONE = 2, 3


def _bad(message: str) -> int:
    print(f"error: {message}", file=sys.stderr)
    return EXIT_BAD_INPUT


def _check_options(args) -> str | None:
    """Why the options cannot run (one line naming the option and the fix), or None."""
    if not (math.isfinite(args.checkpoint) and MIN_CHECKPOINT_S <= args.checkpoint <= MAX_CHECKPOINT_S):
        return (f"--checkpoint: must be {MIN_CHECKPOINT_S:g} to {MAX_CHECKPOINT_S:g} wall seconds, "
                f"got {args.checkpoint!r} (a killed run resumes from its last checkpoint)")
    if args.scheduler is None:
        try:
            check_workers(args.workers)
        except ValueError as exc:
            return f"--{exc}"
    try:
        check_output_dir(args.data_dir, "--data-dir")
    except OutputError as exc:
        return str(exc)
    return None


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tier", default="quick", choices=DEM_TIERS)
    ap.add_argument("--modes", nargs="+", default=list(tiers.MODES), choices=list(tiers.MODES))
    ap.add_argument("--data-dir", type=Path, default=default_data_dir())
    ap.add_argument("--workers", type=int, default=2, help="local worker processes")
    ap.add_argument("--scheduler", default=None,
                    help="Dask scheduler tcp://HOST:PORT: runs go to its workers, which must "
                         "share --data-dir with this host")
    ap.add_argument("--checkpoint", type=float, default=300.0,
                    help=f"wall seconds between checkpoints ({MIN_CHECKPOINT_S:g} to "
                         f"{MAX_CHECKPOINT_S:g}; default 300)")
    ap.add_argument("--ranks", type=int, default=1,
                    help="MPI ranks of each LAMMPS scene (a tier with engine: lammps)")
    ap.add_argument("--no-progress", action="store_true")
    ap.add_argument("--seed", type=int, default=None,
                    help="bed seed other than the tier's (a replicate for the run-to-run noise): "
                         "datasets dem_<mode>_seed<n>_<tier>.nc")
    ap.add_argument("--stiffness", type=float, default=None,
                    help="stiffness factor k / k_paper other than the tier's, for both tests "
                         "and their beds: datasets dem_<mode>_f<k>_<tier>.nc")
    ap.add_argument("--depth", type=float, default=None,
                    help="settled bed depth in units of L other than the tier's, for both "
                         "tests: datasets dem_<mode>_d<depth>_<tier>.nc")
    ap.add_argument("--hold", type=float, default=None,
                    help="rest hold of the beds in units of sqrt(2 r_min / g) other than the "
                         "tier's, 0 for beds as built: datasets dem_<mode>_hold<h>_<tier>.nc, "
                         "dem_<mode>_asbuilt_<tier>.nc")
    ap.add_argument("--duration", type=float, default=None,
                    help="run length in t_tilde other than the tier's, for both tests: "
                         "datasets dem_<mode>_t<d>_<tier>.nc")
    ap.add_argument("--assemble-only", action="store_true",
                    help="run nothing; write the datasets of the modes whose two runs are done")
    ap.add_argument("--status", action="store_true",
                    help="run nothing; say how far each bed and run of the sweep has got")
    args = ap.parse_args(argv)
    args.data_dir = args.data_dir.resolve()  # workers run in their own folders: absolute paths
    if not args.status and (problem := _check_options(args)) is not None:
        return _bad(problem)
    tables = load_tables()
    flags = {"seed": "--seed", "stiffness_factor": "--stiffness", "bed_depth_L": "--depth",
             "rest_hold": "--hold", "duration_t_tilde": "--duration"}
    variant = {"seed": args.seed, "stiffness_factor": args.stiffness,
               "bed_depth_L": args.depth, "rest_hold": args.hold,
               "duration_t_tilde": args.duration}
    try:
        specs = {m: tiers.run_specs(tables, m, args.tier, **variant) for m in args.modes}
    except ValueError as exc:
        field = str(exc).split(":")[0]
        return _bad(f"{flags.get(field, field)}: {exc}")
    order = [specs[m][s] for m in args.modes for s in tiers.SIZES]
    for r in order:
        est = tiers.cost_estimate(r)
        print(f"{r.mode} {r.size}: {est['grains']:.0f} grains, {est['steps']} steps of "
              f"{est['dt_s']:.3g} s, about {est['wall_s'] / 60:.0f} min at 1.2e6 particle-steps/s "
              f"(the rate alone on a core; slower when the machine is shared)", flush=True)

    def log(msg):
        print(msg, flush=True)

    if args.status:
        seen = set()
        for scene in runner.sweep_scenes(order, args.data_dir, args.checkpoint):
            if scene.folder not in seen:
                seen.add(scene.folder)
                log(f"{scene.name}: {runner.scene_status(scene)}  [{scene.folder}]")
        return 0

    if args.assemble_only:
        assembled = 0
        for m in args.modes:
            res = {s: runner.wheel_scene(specs[m][s], args.data_dir).result_path
                   for s in tiers.SIZES}
            if all(runner.result_problem(p) is None for p in res.values()):
                write_pair(args.data_dir, m, args.tier, specs[m], res, log=log, **variant)
                assembled += 1
            else:
                log(f"{m}: not all runs finished ({', '.join(str(p) for p in res.values())})")
        if not assembled:
            print(f"error: --assemble-only: no mode of {args.modes} has both runs finished, so "
                  "nothing was written; run them first (without --assemble-only)", file=sys.stderr)
            return EXIT_NOTHING_DONE
        return 0

    try:
        executor = make_executor(args.workers, args.scheduler)
    except ValueError as exc:
        return _bad(str(exc))
    try:
        paths = runner.run_all(order, args.data_dir, executor=executor, log=log,
                               progress=not args.no_progress, checkpoint_wall_s=args.checkpoint,
                               ranks=args.ranks)
    finally:
        executor.shutdown()
    for i, m in enumerate(args.modes):
        path = dataset_path(args.data_dir, m, args.tier, **variant)
        if is_current(path, tiers.pair_spec(specs[m])):
            log(f"reused {path}")
            continue
        write_pair(args.data_dir, m, args.tier, specs[m],
                   {"small": paths[2 * i], "big": paths[2 * i + 1]}, log=log, **variant)
    return 0


if __name__ == "__main__":
    sys.exit(main())
