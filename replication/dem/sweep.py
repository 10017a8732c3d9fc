"""Sweeps: the scenes of ``BedSpec`` and ``WheelRunSpec``, run together, and their status.

:func:`bed_scenes` and :func:`wheel_scene` turn specs into scenes (a bed's parents first);
:func:`run_scenes` runs scenes through the executor seam (``replication.executor``), each
after the scenes it needs, with one progress display for the sweep; :func:`run_all` does so
for a list of runs and their beds; :func:`scene_status` says how far a scene has got, from its
folder alone.

Cost: two local processes by default, or the workers of a Dask cluster; two single-thread runs
use two cores better than one two-thread run.  Current results cost a check, not a run.
"""
from __future__ import annotations

import json
import logging
import time
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from dataclasses import replace
from pathlib import Path

from . import engines
from .cache import _is_done, _saved_spec_matches, adopt_legacy_folder, cache_dir, keyed_spec
from .lock import _is_locked
from .process import Scene, SceneFailed, execute, scene_task
from .progress import SweepProgress

_LOG = logging.getLogger(__name__)


def _key(folder) -> str:
    return str(Path(folder))


def run_scenes(scenes, *, executor: Executor | None = None, workers: int | None = None,
               log=_LOG.info, progress: bool = True, progress_file=None,
               on_done=None) -> list[Path]:
    """Run scenes through the executor seam, each after the scenes it needs; results in order.

    Scenes with the same folder run once (two runs on one bed build it once; a bed that one of
    them accepts unsettled and another does not must settle, see ``Scene.unsettled_ok``).  Current results
    are reused without submitting anything; the rest go to ``executor`` as soon as their
    ``needs`` are finished, so runs start while other beds still settle.  A failed scene does not
    stop the others (their results stay in the cache); the ones that need it are skipped, and
    :class:`SceneFailed` is raised at the end naming every failure.

    Parameters
    ----------
    scenes : iterable of Scene
        What to run; ``needs`` outside this list are taken as finished.
    executor : concurrent.futures.Executor, optional
        Where scenes run (``replication.executor.make_executor``: local processes or a Dask
        cluster).  Default: ``workers`` local processes for the duration of the call.
    workers : int, optional
        Local processes when no ``executor`` is given (default 2).
    log : callable
        Receives one-line messages; a worker's messages are logged when its scene ends.
    progress : bool
        Draw a bar for the sweep and one per running scene, or off a terminal log a plain
        progress line now and then (see :class:`SweepProgress`).
    progress_file : file-like, optional
        Where bars go (default stderr); nothing is drawn unless it is a terminal.
    on_done : callable, optional
        ``on_done(scene, result_path)``, called in this process for each reused scene
        before anything is submitted and for each submitted scene as it finishes, e.g. to
        write what is finished so far.

    Returns
    -------
    list of Path
        The result file of each scene, in the order given.
    """
    from replication.executor import make_executor

    scenes = list(scenes)
    unique: dict[str, Scene] = {}
    for s in scenes:
        key = _key(s.folder)
        if key not in unique or (unique[key].unsettled_ok and not s.unsettled_ok):
            unique[key] = s  # a bed also used without a hold must meet its builder's criterion
    done: dict[str, Path] = {}
    for key, s in unique.items():
        if adopt_legacy_folder(s):
            log(f"adopted {s.name}: its folder from before the identity change")
        if scene_reusable(s):
            log(f"reused {s.name}: {s.result_path}")
            done[key] = s.result_path
    todo = {k: s for k, s in unique.items() if k not in done}
    if on_done is not None:
        for key, path in done.items():
            on_done(unique[key], path)
    failed: dict[str, str] = {}
    if not todo:
        return [done[_key(s.folder)] for s in scenes]
    own = executor is None
    if own:
        executor = make_executor(workers)
    watch = SweepProgress(len(todo), enabled=progress, file=progress_file, log=log)
    running: dict = {}
    try:
        while todo or running:
            for key, s in list(todo.items()):
                needs = [_key(n) for n in s.needs if _key(n) in unique]
                lost = [n for n in needs if n in failed]
                if lost:
                    failed[key] = f"{s.name}: not run, it needs {', '.join(lost)}, which failed"
                    del todo[key]
                    watch.finish(key)
                elif all(n in done for n in needs):
                    watch.start(key, s)
                    running[executor.submit(scene_task, s)] = key
                    log(f"submitted {s.name}: {s.folder}")
                    del todo[key]
            if not running:
                break
            finished, _ = wait(list(running), timeout=watch.poll_s if watch.enabled else None,
                               return_when=FIRST_COMPLETED)
            watch.update()
            for fut in finished:
                key = running.pop(fut)
                watch.finish(key)
                try:
                    path, messages = fut.result()
                except Exception as exc:  # noqa: BLE001 - reported below with every failure
                    failed[key] = str(exc)
                    log(f"failed {unique[key].name}: {str(exc).splitlines()[0]}")
                    continue
                for m in messages:
                    log(m)
                done[key] = Path(path)
                if on_done is not None:
                    on_done(unique[key], done[key])
    finally:
        watch.close()
        if own:
            executor.shutdown(wait=True, cancel_futures=True)
    for key, s in todo.items():  # only if the needs form a cycle
        failed[key] = f"{s.name}: not run, its needs never finished ({', '.join(map(str, s.needs))})"
    if failed:
        raise SceneFailed(f"{len(failed)} of {len(unique)} scenes failed:\n"
                          + "\n".join(failed.values()))
    return [done[_key(s.folder)] for s in scenes]


def bed_scene(bed, data_dir, ranks: int = 1) -> Scene:
    """The scene that makes the bed of a ``BedSpec`` (never forced: beds are shared).

    A stiffened bed (``bed.stiffened_from``) needs its soft parent's scene (see
    :func:`bed_scenes`).  ``ranks``: MPI ranks of a LAMMPS scene (not part of its spec).
    """
    spec = bed.to_json()
    folder = cache_dir(data_dir, bed.scene_kind, spec)
    name = f"bed g={bed.g:g} L={bed.L:g} seed={bed.seed}"
    engine = {"engine": bed.engine.name, "ranks": bed.engine.engine.ranks(ranks)}
    if bed.parent is None:
        return Scene(bed.builder, keyed_spec(bed.scene_kind, spec), bed.yade_input(), folder,
                     bed.result_file, name=name if bed.engine.engine is engines.DEFAULT else f"{name} ({bed.engine.name})",
                     **engine)
    parent = bed_scene(bed.parent, data_dir, ranks)
    if bed.imported_from is not None:
        step = f"read into YADE from {bed.imported_from.name}"
    elif bed.scaled_from is not None:
        step = f"scaled from g={bed.scaled_from.g:g} L={bed.scaled_from.L:g}"
    elif bed.rest_hold is not None:
        step = f"held at rest for {bed.rest_hold:g} sqrt(2 r_min/g)"
    else:
        step = f"stiffened to f={bed.contact.stiffness_factor:g}"
    return Scene(bed.builder, keyed_spec(bed.scene_kind, spec),
                 bed.yade_input(str(parent.result_path)), folder, bed.result_file,
                 name=f"{name} {step}", needs=(parent.folder,), **engine)


def bed_scenes(bed, data_dir, ranks: int = 1) -> list[Scene]:
    """The scenes that make a bed, the ones it needs first (soft parent, then the bed).

    The parent of a rest hold is accepted even if its script did not meet its settling
    criterion (``Scene.unsettled_ok``): the hold settles it.  An imported bed is its parent's
    state exactly, so it is accepted whenever its parent is (the parent scene is judged).
    """
    first = bed_scene(bed, data_dir, ranks)
    out = [replace(first, unsettled_ok=True) if bed.imported_from is not None else first]
    while bed.parent is not None:
        held = bed.rest_hold is not None and bed.imported_from is None
        bed = bed.parent
        out.insert(0, replace(bed_scene(bed, data_dir), unsettled_ok=held))
    return out


def wheel_scene(run, data_dir, checkpoint_wall_s: float = 300.0, force: bool = False,
                ranks: int = 1) -> Scene:
    """The scene of a ``WheelRunSpec``; it needs ``bed_scene(run.bed, data_dir)``.

    ``checkpoint_wall_s`` (wall seconds between two checkpoints) and ``ranks`` (MPI ranks of a
    LAMMPS run) are not part of the spec: a run checkpointed at any interval, or split over
    any number of ranks, is the same run.
    """
    bed = bed_scene(run.bed, data_dir)
    spec = run.to_json()
    folder = cache_dir(data_dir, run.scene_kind, spec)
    return Scene(run.script, keyed_spec(run.scene_kind, spec),
                 run.yade_input(str(bed.result_path), checkpoint_wall_s), folder, "result.npz",
                 name=f"{run.mode} {run.size}" + (f" pull {run.drawbar_ratio:g}" if run.drawbar_force else ""),
                 needs=(bed.folder,), force=force, engine=run.engine,
                 ranks=run.bed.engine.engine.ranks(ranks))


def build_bed(bed, data_dir, **kw) -> Path:
    """Settled bed file of a ``BedSpec`` (built once, shared by every run on it), in this process.

    A stiffened bed's soft parent is made first.  Processes or threads that need the same bed
    wait for one build (the folder's lock, see :func:`execute`).
    """
    path = None
    for scene in bed_scenes(bed, data_dir):
        path = execute(scene, **kw)
    return path


def run_wheel(run, data_dir, checkpoint_wall_s=300.0, **kw) -> Path:
    """``result.npz`` of a ``WheelRunSpec`` in this process (builds its bed first if needed)."""
    force = kw.pop("force", False)
    build_bed(run.bed, data_dir, **kw)
    return execute(wheel_scene(run, data_dir, checkpoint_wall_s, force=force), **kw)


def run_all(runs, data_dir, workers: int | None = None, *, executor: Executor | None = None,
            checkpoint_wall_s: float = 300.0, force: bool = False, log=_LOG.info,
            progress: bool = True, progress_file=None, ranks: int = 1, on_done=None) -> list:
    """Run several ``WheelRunSpec`` (and their beds) through the executor seam; results in order.

    Parameters
    ----------
    runs : iterable of WheelRunSpec
        The runs; each bed is built once, before the runs on it.
    data_dir : Path
        The data folder (absolute; shared by every worker on a cluster).
    workers : int, optional
        Local processes when no ``executor`` is given (default 2).
    executor : concurrent.futures.Executor, optional
        See :func:`run_scenes`.
    checkpoint_wall_s : float
        Wall seconds between two checkpoints of a run.
    force : bool
        Recompute the runs (not their beds) even if current.
    log, progress, progress_file
        See :func:`run_scenes`.
    ranks : int
        MPI ranks of each LAMMPS scene (not part of its spec; YADE scenes run on one thread).
    on_done : callable, optional
        See :func:`run_scenes` (called for the beds too).

    Returns
    -------
    list of Path
        Each run's ``result.npz``.
    """
    runs = list(runs)
    scenes = sweep_scenes(runs, data_dir, checkpoint_wall_s, force, ranks)
    paths = run_scenes(scenes, executor=executor, workers=workers, log=log, progress=progress,
                       progress_file=progress_file, on_done=on_done)
    return paths[len(paths) - len(runs):]


def sweep_scenes(runs, data_dir, checkpoint_wall_s: float = 300.0,
                 force: bool = False, ranks: int = 1) -> list[Scene]:
    """Every scene of a sweep of ``WheelRunSpec``, in the order :func:`run_all` gives them to
    :func:`run_scenes`: each run's bed scenes (parent first), then the runs.  A bed shared by
    several runs appears once per run; ``run_scenes`` runs it once.  ``ranks`` applies to the
    runs alone: a bed is built on one rank, which repeats it to the bit, whereas N ranks sum
    its forces in another order and settle it into another bed under the same key (an exact
    twin's big test must start from its small test's very bed)."""
    data_dir = Path(data_dir).resolve()
    runs = list(runs)
    scenes = [s for r in runs for s in bed_scenes(r.bed, data_dir)]
    return scenes + [wheel_scene(r, data_dir, checkpoint_wall_s, force=force, ranks=ranks)
                     for r in runs]


def _last_event(log_path: Path) -> dict | None:
    """The last complete JSON line of a scene's ``log.jsonl``, or None."""
    try:
        lines = log_path.read_text().splitlines()
    except OSError:
        return None
    for line in reversed(lines):
        try:
            return json.loads(line)
        except ValueError:
            continue
    return None


def scene_reusable(scene: Scene) -> bool:
    """Whether the result in ``scene``'s folder is current, so that :func:`run_scenes` reuses
    it instead of running the scene (never for a forced scene)."""
    return not scene.force and _is_done(Path(scene.folder), scene.spec, scene.result,
                                        scene.unsettled_ok)


def scene_status(scene: Scene) -> str:
    """How far a scene has got, read from its folder, in one line (nothing is run).

    "done", "done, not settled (a hold's parent: accepted)", or for an unfinished scene whether
    it is running now (its folder's lock is held), its last logged step (a run: the fraction of
    its steps and t_tilde; a bed: the settling phase and step), whether a checkpoint is there to
    resume from, and the age of that log line; "not started" if it has no log.
    """
    folder = Path(scene.folder)
    if scene_reusable(scene):
        info = folder / "bed.json"
        if scene.unsettled_ok and info.is_file() and \
                json.loads(info.read_text()).get("settled") is False:
            return "done, not settled (a hold's parent: accepted)"
        return "done"
    log_path = folder / "log.jsonl"
    ev = _last_event(log_path) if _saved_spec_matches(folder, scene.spec) else None
    if ev is None:
        return "not started"
    if ev.get("n_total") and "iter" in ev:
        where = f"{ev['iter'] / ev['n_total']:.0%} of {ev['n_total']} steps"
        if "t_tilde" in ev:
            where += f", t~ {ev['t_tilde']:.2f} of {ev.get('duration_t_tilde', float('nan')):g}"
    elif "steps" in ev:
        where = f"{ev.get('event', 'step')} phase (damping {ev.get('damping', 0):g}), step {ev['steps']}"
        budget = scene.yade_input.get("max_settle_steps")
        where += f" of at most {budget} per phase" if budget else ""
        if "need" in ev:  # a rest hold: checks passed in a row, of those it needs
            where += f", {ev.get('held', 0)} of {ev['need']} checks at rest in a row"
    else:
        where = f"last event {ev.get('event', '?')!r}"
    state = "running" if _is_locked(folder) else "stopped"
    resume = (", a checkpoint to resume from"
              if any((folder / f).is_file() for f in ("checkpoint.yade.gz", "checkpoint/samples.npz"))
              else "")
    age = time.time() - log_path.stat().st_mtime
    return f"{state}: {where}{resume} (logged {age / 60:.0f} min ago)"
