"""One scene in one engine process: what it runs, where, and running it unless it is current.

A scene runs as ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR`` (or LAMMPS's Python on ``ranks``
MPI ranks) in its cache folder (:mod:`replication.dem.cache`), under the folder's lock
(:mod:`replication.dem.lock`): a second launch of the same scene waits and then reuses the
result.  A current result is reused and the log says "reused"; a truncated or corrupt result is
removed and recomputed, never read; an interrupted run resumes from its checkpoint when
launched again.  :func:`scene_task` is what a worker of a sweep runs.

Cost: a YADE scene takes one core (one thread); a LAMMPS scene one core per rank.
"""
from __future__ import annotations

import json
import logging
import shutil
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from . import engines
from .cache import (
    CHECKPOINTS,
    NOT_SETTLED_EXIT,
    _is_done,
    _saved_spec_matches,
    _write_json,
    adopt_legacy_folder,
    result_problem,
)
from .lock import _locked
from .progress import PROGRESS_LINE_S, _free, _scene_line, _slot

_LOG = logging.getLogger(__name__)
#: YADE's message when a run was killed between writing its two checkpoint files.
_CHECKPOINT_MISMATCH = "checkpoint mismatch"


class EngineMismatch(RuntimeError):
    """The installed engine is another release than the one the scene's spec names."""


class SceneFailed(RuntimeError):
    """A YADE scene exited with an error; the message names its folder and the log's tail."""


@dataclass(frozen=True)
class Scene:
    """One YADE scene: what it runs, where, and which scenes must finish before it.

    Attributes
    ----------
    script : str
        File name in ``yade_scripts/``.
    spec : dict
        The hashed spec (a ``keyed_spec``), stored as ``spec.json``; its hash names ``folder``.
    yade_input : dict
        What the script reads (the spec in the script's terms, plus absolute file paths).
    folder : Path
        The scene's cache folder (absolute; on a cluster, on the shared filesystem).
    result : str
        File name the script writes when done (``bed.yade.gz`` or ``result.npz``).
    name : str
        Label in logs and progress bars.
    needs : tuple of Path
        Folders of scenes whose results this one reads (its bed).
    force : bool
        Recompute even if a current result exists.
    unsettled_ok : bool
        A bed the script wrote without meeting its settling criterion (``bed.json`` says
        ``settled: false``, exit ``NOT_SETTLED_EXIT``) is used all the same.  Set only for the
        parent of a rest hold (``BedSpec.rest_hold``): the hold settles the bed again until it
        stays at rest, by a stricter criterion than the builder's single check.
    """

    script: str
    spec: dict
    yade_input: dict
    folder: Path
    result: str
    name: str
    needs: tuple[Path, ...] = ()
    force: bool = False
    unsettled_ok: bool = False
    engine: str = engines.DEFAULT.name
    ranks: int = 1

    @property
    def result_path(self) -> Path:
        """Where the finished result is."""
        return Path(self.folder) / self.result

    def command(self, exe: str) -> list[str]:
        """The command line that runs the scene in its engine (``exe``: what
        :meth:`find_engine` found)."""
        folder = Path(self.folder)
        return engines.engine(self.engine).command(exe, self.script, folder / "input.json",
                                                   folder, self.ranks)

    def find_engine(self, log) -> str:
        """The executable that runs it; an installed release other than the spec's is refused."""
        scene = self.spec.get("scene", {})
        wanted = (scene.get("engine") or scene.get("bed", {}).get("engine") or {}).get("version")
        exe, version = engines.engine(self.engine).find(log=log)
        if wanted and wanted != version:
            raise EngineMismatch(
                f"engine.version: {self.name} is specified for {self.engine} {wanted}, and "
                f"{exe} is {self.engine} {version}; install {wanted}, or name the installed "
                "release in the spec (a tier's engine_version; YADE's default is "
                "replication.dem.specs.YADE_RELEASE): its results are then new ones")
        return exe

    def prepare(self) -> None:
        """Create the folder and write ``spec.json`` and ``input.json`` (atomically)."""
        folder = Path(self.folder)
        folder.mkdir(parents=True, exist_ok=True)
        _write_json(folder / "spec.json", self.spec)
        _write_json(folder / "input.json", self.yade_input)


def _clear(folder: Path, *names: str) -> None:
    for f in names:
        if (folder / f).is_dir():
            shutil.rmtree(folder / f)
        else:
            (folder / f).unlink(missing_ok=True)


def _launch(scene: Scene, exe: str, progress: bool, lock_fd: int,
            log=_LOG.info) -> tuple[int, list[str]]:
    """Run the scene's YADE process to its end; stream its JSON lines into ``log.jsonl``.

    With ``progress``: a bar on a terminal, else a plain line to ``log`` every
    ``PROGRESS_LINE_S`` seconds (and the script's warnings as they come).
    """
    folder = Path(scene.folder)
    bar = None
    slot = _slot()
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=1.0, desc=scene.name, position=slot, leave=True, disable=None,
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}")
    plain = progress and bar.disable
    last_line = time.monotonic()
    tail = []
    try:
        with open(folder / "log.jsonl", "a") as jl, subprocess.Popen(
                scene.command(exe), cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True, bufsize=1, pass_fds=(lock_fd,)) as proc:
            for line in proc.stdout:
                tail = (tail + [line.rstrip()])[-20:]
                if not line.startswith("{"):
                    continue
                jl.write(line)
                jl.flush()
                if bar is None:
                    continue
                try:
                    ev = json.loads(line)
                except ValueError:
                    continue
                if plain and ev.get("event") == "warning":
                    log(f"{scene.name}: warning: {ev.get('message', ev)}")
                if ev.get("event") == "progress" and ev.get("n_total"):
                    if plain and time.monotonic() - last_line >= PROGRESS_LINE_S:
                        last_line = time.monotonic()
                        log(_scene_line(scene.name, ev))
                    bar.n = min(1.0, ev["iter"] / ev["n_total"])
                    bar.refresh()
            rc = proc.wait()
    finally:
        if bar is not None:
            bar.close()
        _free(slot)
    return rc, tail


def execute(scene: Scene, *, log=_LOG.info, progress: bool = False) -> Path:
    """Run one scene in this process unless its result is current; return the result file.

    A current result (same ``spec.json`` hash, readable, see :func:`result_problem`) is reused
    and the log says "reused".  A result that does not read back whole is removed and the scene
    recomputed; an interrupted run resumes from its checkpoint (written by the YADE script every
    ``checkpoint_wall_s``).  A run killed between writing its two checkpoint files (YADE says
    "checkpoint mismatch") restarts once from the beginning.  While it runs, the folder is
    locked (``.lock``): a second launch of the same scene, from this or another process or
    host, waits for it and then reuses its result.

    Parameters
    ----------
    scene : Scene
        What to run.
    log : callable
        Receives one-line messages ("reused ...", "computing ...", "computed ...").
    progress : bool
        Show a progress bar for this run on stderr if it is a terminal, else log a plain
        progress line every ``PROGRESS_LINE_S`` seconds.

    Returns
    -------
    Path
        ``scene.result_path``.

    Raises
    ------
    SceneFailed
        YADE exited with an error or left no readable result.
    """
    folder = Path(scene.folder)
    if adopt_legacy_folder(scene):
        log(f"adopted {scene.name}: its folder from before the identity change")
    if not scene.force and _is_done(folder, scene.spec, scene.result, scene.unsettled_ok):
        log(f"reused {scene.name}: {scene.result_path}")
        return scene.result_path
    folder.mkdir(parents=True, exist_ok=True)
    with _locked(folder, scene.name, log) as lock_fd:
        return _execute_locked(scene, log, progress, lock_fd)


def _execute_locked(scene: Scene, log, progress: bool, lock_fd: int) -> Path:
    folder = Path(scene.folder)
    result = scene.result_path
    if not scene.force:  # again: another process may have finished it while we waited
        same_spec = _saved_spec_matches(folder, scene.spec)
        problem = result_problem(result, scene.unsettled_ok)
        if same_spec and problem is None:
            log(f"reused {scene.name}: {result}")
            return result
        if result.exists():
            why = problem if same_spec else "left by another spec"
            log(f"discarding {result}: {why}; recomputing")
            _clear(folder, scene.result)
        if not same_spec:  # a checkpoint of another spec must not be resumed
            _clear(folder, *CHECKPOINTS)
    exe = scene.find_engine(log)
    if scene.force:
        _clear(folder, *CHECKPOINTS, scene.result)
    scene.prepare()
    for attempt in (1, 2):
        log(f"computing {scene.name}: {' '.join(scene.command(exe))}")
        rc, tail = _launch(scene, exe, progress, lock_fd, log)
        problem = result_problem(result, scene.unsettled_ok)
        if problem is None and rc in (0, NOT_SETTLED_EXIT):
            if rc:  # result_problem accepted it: a hold's parent, or a bed its own hold settled
                log(f"{scene.name}: written without meeting its settling criterion; "
                    "a rest hold settles it")
            break
        if attempt == 1 and any(_CHECKPOINT_MISMATCH in line for line in tail):
            log(f"{scene.name}: its two checkpoint files disagree (killed while writing them); "
                "restarting from the beginning")
            _clear(folder, *CHECKPOINTS)
            continue
        raise SceneFailed(f"{scene.name}: {scene.engine} exited with {rc} in {folder} (result: "
                          f"{problem or 'written'}); last output:\n"
                          + "\n".join(tail + engines.engine(scene.engine).errors(folder)))
    log(f"computed {scene.name}: {result}")
    return result


def scene_task(scene: Scene) -> tuple[str, list[str]]:
    """What a worker runs: one scene, its messages collected for the host to log.

    Returns
    -------
    (str, list of str)
        The result file's path and the log messages.
    """
    messages: list[str] = []
    path = execute(scene, log=messages.append, progress=False)
    return str(path), messages
