"""Every DEM pair of a tier in one sweep, for a long run in the background.

``replication launch --tier T [--modes M ...] [--set NAME=VALUE ...]`` runs both tests of each
mode with the knobs of ``--set`` (``replication.dem.knobs``) and writes their datasets through
the pairs' one producer, ``replication.runs.dem_pairs.produce_variants``; ``--assemble-only`` writes the datasets of the modes whose
runs have finished (or are held by a committed dataset, ``replication.dem.committed_runs``),
running nothing (a mode whose dataset is current is assembled again from its own tests); ``replication status`` says how far each bed and run has
got.  Relaunching the same command reuses finished beds and runs and resumes interrupted runs
from their checkpoints.  The cost of each run is printed first (``tiers.cost_estimate``).
"""
from __future__ import annotations

from pathlib import Path

from replication.datasets import is_current, read_dataset
from replication.dem import committed_runs, runner, tiers
from replication.runs.dem_pairs import dataset_path, write_pair
from replication.vocabulary import SIZES


class NothingDone(RuntimeError):
    """``--assemble-only`` found no mode whose runs are all done."""


def pair_specs(tables, tier: str, modes, variant: dict) -> dict:
    """``{mode: {size: WheelRunSpec}}`` of the sweep."""
    return {m: tiers.run_specs(tables, m, tier, **variant) for m in modes}


def cost_lines(specs: dict, data_dir: Path | None = None) -> list[str]:
    """One line per run: its grains, steps and expected wall time, or, with ``data_dir``, the
    committed dataset it is taken from instead (``committed_runs.holder``)."""
    out = []
    for runs in specs.values():
        for r in (runs[s] for s in SIZES):
            found = None if data_dir is None else committed_runs.holder(r, data_dir)
            if found is not None:
                out.append(f"{r.mode} {r.size}: taken from {found[0].name} (its {found[1]} "
                           "test), not run")
                continue
            est = tiers.cost_estimate(r)
            out.append(f"{r.mode} {r.size}: {est['grains']:.0f} grains, {est['steps']} steps of "
                       f"{est['dt_s']:.3g} s, about {est['wall_s'] / 60:.0f} min at "
                       f"{est['rate']:.2g} particle-steps/s ({r.engine}, two runs on two idle "
                       "cores; slower when the machine is shared)")
    return out


def status(specs: dict, data_dir: Path, checkpoint_wall_s: float, log=print) -> None:
    """Log how far each bed and run of the sweep has got (runs nothing); a run a committed
    dataset holds is said to be taken from it (``committed_runs.holder``)."""
    seen = set()
    data_dir = Path(data_dir).resolve()
    order = [runs[s] for runs in specs.values() for s in SIZES]
    scenes = runner.sweep_scenes(order, data_dir, checkpoint_wall_s)
    held = {runner.wheel_scene(r, data_dir).folder: committed_runs.holder(r, data_dir)
            for r in order}
    for scene in scenes:
        if scene.folder not in seen:
            seen.add(scene.folder)
            found = held.get(scene.folder)
            state = (f"taken from {found[0].name}, not run" if found is not None
                     else runner.scene_status(scene))
            log(f"{scene.name}: {state}  [{scene.folder}]")


def assemble_again(mode: str, runs: dict, tier: str, variant: dict, data_dir: Path,
                   log=print) -> bool:
    """Assemble a current pair's dataset again from its own two tests (after a change to the
    assembler, not to the runs); True if it was rewritten, False if it is not current."""
    path = dataset_path(data_dir, mode, tier, runs["small"].drawbar_ratio, **_named(variant))
    if not is_current(path, tiers.pair_spec(runs)):
        return False
    res = {s: committed_runs.take_from(runs[s], path, s, data_dir, log=log) for s in SIZES}
    if any(p is None for p in res.values()):
        return False
    write_pair(data_dir, mode, tier, runs, res, log=log, again=read_dataset(path),
               **_named(variant))
    return True


def assemble_only(specs: dict, tier: str, variant: dict, data_dir: Path, log=print) -> int:
    """Write the dataset of each mode whose runs are done; return how many were written.

    A mode whose dataset is current is assembled again from its own tests
    (:func:`assemble_again`); the others from their runs in the cache, or the tests committed
    datasets hold (``replication.dem.committed_runs``)."""
    assembled = 0
    for m, runs in specs.items():
        if assemble_again(m, runs, tier, variant, data_dir, log=log):
            assembled += 1
            continue
        res = {s: runner.wheel_scene(runs[s], data_dir).result_path for s in SIZES}
        for s in SIZES:
            if runner.result_problem(res[s]) is not None:
                res[s] = committed_runs.take(runs[s], data_dir, log=log) or res[s]
        if all(runner.result_problem(p) is None for p in res.values()):
            write_pair(data_dir, m, tier, runs, res, log=log, **_named(variant))
            assembled += 1
        else:
            log(f"{m}: not all runs finished ({', '.join(str(p) for p in res.values())})")
    if not assembled:
        raise NothingDone(f"--assemble-only: no mode of {list(specs)} has both runs finished, so "
                          "nothing was written; run them first (without --assemble-only)")
    return assembled


def _named(variant: dict) -> dict:
    """The knobs ``write_pair`` names itself from the runs left out (the pull)."""
    return {k: v for k, v in variant.items() if k != "drawbar_ratio"}
