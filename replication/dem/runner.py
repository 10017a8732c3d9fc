"""Launch YADE scenes as subprocesses, show their progress, reuse finished ones by spec hash.

Each scene runs as ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR`` in its own cache folder
``data/cache/dem/{beds,runs,xi}/<key[:16]>/``, the key being the hash of the scene's spec
together with the fingerprint of the YADE scripts that run it (``SCENE_CODE``): a changed spec
or a changed scene never reuses an old result.  The folder holds ``spec.json`` (the spec and the
code fingerprint), the script's input, ``log.jsonl`` (its JSON progress lines) and its results.
A folder whose result reads back whole (:func:`result_problem`) and whose ``spec.json`` hashes
to the same key is reused, and the log says "reused"; a truncated or corrupt result is removed
and recomputed, never read; an interrupted run resumes from its checkpoint when launched again.

Sweeps (:func:`run_all`, :func:`run_scenes`) go through the executor seam
(``replication.executor``): two local processes by default, or the workers of a Dask cluster.
A worker runs YADE as a subprocess and returns the path of the finished result; the host draws
one progress bar per running scene and one for the sweep from the scenes' ``log.jsonl``
(:class:`SweepProgress`), which works the same for remote workers on a shared filesystem; off a
terminal (``nohup``, a batch job) it logs a plain progress line every ``line_s`` seconds instead.  Two
runs side by side by default: two single-thread runs use two cores better than one two-thread
run (``../shared/reference/dem.md``: 1.25-1.4x for two threads).
"""
from __future__ import annotations

import fcntl
import gzip
import json
import logging
import os
import subprocess
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Executor, wait
from contextlib import contextmanager
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from replication.datasets import code_fingerprint, legacy_spec, spec_hash, write_text_atomic
from replication.resources import scripts_dir

from . import lammps_env
from .specs import ENGINES, kind_on
from .yade_env import find_yade, yade_version

#: The folder of each engine's scene scripts.
SCRIPT_DIRS = {name: scripts_dir(folder) for name, folder in ENGINES.items()}
SCRIPTS = SCRIPT_DIRS["yade"]
_LOG = logging.getLogger(__name__)
#: Seconds between two plain progress lines off a terminal (a sweep's, or one scene's).
PROGRESS_LINE_S = 60.0


def _duration(seconds: float) -> str:
    """``"1 h 05 min"``, ``"12 min"``, ``"40 s"``."""
    seconds = max(0.0, float(seconds))
    if seconds >= 3600:
        return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"
    return f"{seconds / 60:.0f} min" if seconds >= 60 else f"{seconds:.0f} s"


def _scene_line(name: str, ev: dict) -> str:
    """A plain progress line from a scene's JSON progress event (fraction, t~, rate, ETA)."""
    parts = [f"{name}: {100 * min(1.0, ev['iter'] / ev['n_total']):.0f} % "
             f"({ev['iter']}/{ev['n_total']} steps)"]
    if "t_tilde" in ev:
        parts.append(f"t~ {ev['t_tilde']:.2f}" + (f"/{ev['duration_t_tilde']:g}"
                                                  if "duration_t_tilde" in ev else ""))
    if ev.get("steps_per_s"):
        parts.append(f"{ev['steps_per_s']:.0f} steps/s")
        eta = ev.get("eta_s", (ev["n_total"] - ev["iter"]) / ev["steps_per_s"])
        parts.append(f"ETA {_duration(eta)}")
    return ", ".join(parts)

#: The scripts each kind of scene runs (its own script, what it imports, and what built its
#: input bed): their fingerprint is part of the scene's cache key.
_SETTLED_CODE = {"beds": ("contact_law.py", "build_bed.py"),
                 "stiff_beds": ("contact_law.py", "build_bed.py", "scene_io.py", "stiffen_bed.py")}
_BED_CODE = {**_SETTLED_CODE,
             # the same beds held at rest (``BedSpec.rest_hold``)
             **{"rest_" + kind: tuple(dict.fromkeys(files + ("scene_io.py", "rest_bed.py")))
                for kind, files in _SETTLED_CODE.items()}}
_RUN_CODE = {"runs": ("bar_wheel.py",), "drawbar_runs": ("bar_wheel.py", "drawbar_wheel.py")}
SCENE_CODE = {
    **_BED_CODE,
    # a run on a bed of kind "beds" is of kind "runs"; on "stiff_beds", of kind "stiff_runs";
    # on "rest_stiff_beds", "rest_stiff_runs"
    **{kind_on(bed, run): _BED_CODE[bed] + files
       for bed in _BED_CODE for run, files in _RUN_CODE.items()},
    # a plate on a bed of kind "beds" is of kind "xi"; on "stiff_beds" (the xi stiffness
    # ladder), "stiff_xi"; on "rest_beds", "rest_xi"
    **{kind_on(bed, "xi"): tuple(dict.fromkeys(files + ("scene_io.py", "xi_calibration.py")))
       for bed, files in _BED_CODE.items()},
    # LAMMPS (``lammps_scripts/``): a bed, and a run on it
    "lammps_beds": ("lmp_common.py", "build_bed.py"),
    "lammps_runs": ("lmp_common.py", "build_bed.py", "bar_wheel.py"),
    # YADE on a LAMMPS bed read from its bed.npz (``BedSpec.imported_from``)
    "imported_beds": ("contact_law.py", "scene_io.py", "import_bed.py"),
    "imported_runs": ("contact_law.py", "scene_io.py", "import_bed.py", "bar_wheel.py"),
}
#: Kinds whose key also fingerprints the LAMMPS scene that made their bed.
_ON_LAMMPS_BEDS = ("imported_beds", "imported_runs")


def engine_of(kind: str) -> str:
    """The engine that runs scenes of ``kind``."""
    return "lammps" if kind.startswith("lammps_") else "yade"


def scene_code(kind: str) -> list[Path]:
    """The script files whose fingerprint keys a scene of ``kind``."""
    files = [SCRIPT_DIRS[engine_of(kind)] / f for f in SCENE_CODE[kind]]
    if kind in _ON_LAMMPS_BEDS:
        files = [SCRIPT_DIRS["lammps"] / f for f in SCENE_CODE["lammps_beds"]] + files
    return files


def code_of(specs) -> str:
    """Fingerprint of the scripts a set of ``WheelRunSpec`` runs use (their kinds' union)."""
    files = sorted({f for r in specs for f in scene_code(r.scene_kind)})
    return code_fingerprint(*files)


def keyed_spec(kind: str, spec: dict) -> dict:
    """The spec as stored and hashed: the scene's spec plus its scripts' fingerprint."""
    if kind not in SCENE_CODE:
        raise ValueError(f"kind: {kind!r} is not one of {sorted(SCENE_CODE)}")
    return {"scene": spec, "code": code_fingerprint(*scene_code(kind))}


class EngineMismatch(RuntimeError):
    """The installed engine is another release than the one the scene's spec names."""


class SceneFailed(RuntimeError):
    """A YADE scene exited with an error; the message names its folder and the log's tail."""


def cache_dir(data_dir: Path, kind: str, spec: dict) -> Path:
    """Cache folder of a scene of ``kind`` ("beds" or "runs") with ``spec`` (see ``keyed_spec``)."""
    return Path(data_dir) / "cache" / "dem" / kind / spec_hash(keyed_spec(kind, spec))[:16]


#: Arrays every ``result.npz`` of these scenes holds (all of them are written in one ``np.savez``).
RESULT_KEYS = {"result.npz": ("meta_json",), "bed.npz": ("x", "z", "r", "meta_json")}
#: Files written beside a result that its readers need too.
COMPANIONS = {"bed.yade.gz": ("bed.json",), "bed.npz": ("bed.json",)}
#: Checkpoint files of either engine (a run resumes from them).
CHECKPOINTS = ("checkpoint.yade.gz", "checkpoint.npz", "checkpoint.restart")
#: The exit status of a bed script that wrote its bed without meeting its settling criterion.
NOT_SETTLED_EXIT = 3
#: YADE's message when a run was killed between writing its two checkpoint files.
_CHECKPOINT_MISMATCH = "checkpoint mismatch"


def _write_json(path: Path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=True))


def result_problem(path: Path, unsettled_ok: bool = False) -> str | None:
    """Why the result file at ``path`` cannot be used, or ``None`` if it reads back whole.

    A ``.npz`` must open with ``numpy.load``, hold the arrays of ``RESULT_KEYS`` and read every
    array to its end (each is a zip member with a CRC-32, so a flipped or missing byte fails);
    a ``.gz`` must decompress to its end (gzip checks its CRC-32 and length); companion files
    (``COMPANIONS``) must parse as JSON, and a bed whose ``bed.json`` says it did not settle is
    not used unless ``unsettled_ok``.  A truncated file fails all of these.

    Parameters
    ----------
    path : Path
        A scene's result file, e.g. ``.../runs/<key>/result.npz``.
    unsettled_ok : bool
        Accept a bed whose script did not meet its settling criterion (the parent of a rest
        hold, which settles it; see :class:`Scene`).

    Returns
    -------
    str or None
        A short reason ("missing", "unreadable (BadZipFile: ...)", ...), or ``None``.
    """
    path = Path(path)
    if not path.is_file():
        return "missing"
    try:
        if path.suffix == ".npz":
            with np.load(path, allow_pickle=False) as d:
                absent = [k for k in RESULT_KEYS.get(path.name, ()) if k not in d.files]
                if absent:
                    return f"lacks the arrays {absent}"
                for key in d.files:
                    d[key]  # noqa: B018 - reading the member checks its CRC-32
                if "meta_json" in d.files:
                    json.loads(str(d["meta_json"]))
        elif path.name.endswith(".gz"):
            size = 0
            with gzip.open(path, "rb") as fh:
                while chunk := fh.read(1 << 22):
                    size += len(chunk)
            if size == 0:
                return "empty"
        elif path.stat().st_size == 0:
            return "empty"
    except Exception as exc:  # noqa: BLE001 - whatever stops it reading, the file is unusable
        return f"unreadable ({type(exc).__name__}: {exc})"
    for name in COMPANIONS.get(path.name, ()):
        try:
            info = json.loads((path.parent / name).read_text())
        except (OSError, ValueError) as exc:
            return f"its companion {name} is unreadable ({type(exc).__name__})"
        if isinstance(info, dict) and info.get("settled") is False and not unsettled_ok \
                and not _held_at_rest(info):
            # build_bed.py writes the bed and exits 3 when the settling criterion is not met
            return f"{name} says the bed did not settle"
    return None


def _held_at_rest(info: dict) -> bool:
    """A LAMMPS bed whose rest hold passed (``lammps_scripts/build_bed.py``): settled by the
    hold's stricter rule, whatever its builder's single undamped phase said before it."""
    hold = info.get("hold")
    return isinstance(hold, dict) and bool(hold.get("attempts")) and not hold.get("not_settled")


def adopt_legacy_folder(scene) -> bool:
    """Move a scene's result or checkpoint made before the identity change into its folder.

    The cache folder is named by the hash of the keyed spec; before the identity change it was
    the hash of ``legacy_spec`` of it (raw-byte fingerprints, YADE's engine as its options):
    the same scene of the same code.  If only that folder exists, and no process runs in it,
    it is renamed to the scene's and its ``spec.json`` rewritten, so a finished result is reused
    and an interrupted run resumes.  True if a folder was adopted.
    """
    folder = Path(scene.folder)
    if folder.exists():
        return False
    old = folder.parent / spec_hash(legacy_spec(scene.spec))[:16]
    if old == folder or not old.is_dir() or _is_locked(old) \
            or not _saved_spec_matches(old, legacy_spec(scene.spec)):
        return False
    try:
        old.rename(folder)
    except OSError:
        return False
    _write_json(folder / "spec.json", scene.spec)
    return True


def _saved_spec_matches(folder: Path, spec: dict) -> bool:
    try:
        saved = json.loads((folder / "spec.json").read_text())
    except (OSError, ValueError):
        return False
    return spec_hash(saved) == spec_hash(spec)


def _is_done(folder: Path, spec: dict, result: str, unsettled_ok: bool = False) -> bool:
    """The folder holds a readable ``result`` of exactly ``spec`` (see :func:`result_problem`)."""
    return (_saved_spec_matches(Path(folder), spec)
            and result_problem(Path(folder) / result, unsettled_ok) is None)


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
    engine: str = "yade"
    ranks: int = 1

    @property
    def result_path(self) -> Path:
        """Where the finished result is."""
        return Path(self.folder) / self.result

    def command(self, exe: str = "yade") -> list[str]:
        """The command line that runs the scene: YADE with one thread, no GUI, exiting when
        done; LAMMPS's Python (``exe``) on ``ranks`` MPI ranks."""
        folder = Path(self.folder)
        args = [str(SCRIPT_DIRS[self.engine] / self.script), str(folder / "input.json"),
                str(folder)]
        if self.engine == "yade":
            return [exe, "-n", "-j1", "-x", *args]
        prefix = [*lammps_env.mpirun(), "-np", str(self.ranks)] if self.ranks > 1 else []
        return [*prefix, exe, *args]

    def find_engine(self, log) -> str:
        """The executable that runs it; a LAMMPS release other than the spec's is refused."""
        scene = self.spec.get("scene", {})
        wanted = (scene.get("engine") or scene.get("bed", {}).get("engine") or {}).get("version")
        if self.engine == "yade":
            exe = find_yade(log=log)
            version = yade_version(exe).removeprefix("YADE ") if wanted else None
        else:
            exe, version = lammps_env.find_lammps()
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


_bar_lock = threading.Lock()
_bar_slots = [False, False, False, False]


def _slot():
    with _bar_lock:
        for i, used in enumerate(_bar_slots):
            if not used:
                _bar_slots[i] = True
                return i
        return 0


def _free(i):
    with _bar_lock:
        _bar_slots[i] = False


def _clear(folder: Path, *names: str) -> None:
    for f in names:
        (folder / f).unlink(missing_ok=True)


@contextmanager
def _locked(folder: Path, name: str, log):
    """Hold the folder's ``.lock`` (``flock``), waiting while another process holds it.

    The lock's file descriptor is handed to YADE too (``pass_fds``), so a YADE process whose
    launcher died (a lost Dask worker) keeps the folder locked until it exits: a relaunch waits
    instead of running a second YADE into the same folder.
    """
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            log(f"waiting for {name}: another process runs it in {folder}")
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield fd
    finally:
        os.close(fd)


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
                log(f"{scene.name}: its builder's undamped phase missed the settling criterion; "
                    "a rest hold settles it")
            break
        if attempt == 1 and any(_CHECKPOINT_MISMATCH in line for line in tail):
            log(f"{scene.name}: its two checkpoint files disagree (killed while writing them); "
                "restarting from the beginning")
            _clear(folder, *CHECKPOINTS)
            continue
        raise SceneFailed(f"{scene.name}: {scene.engine} exited with {rc} in {folder} (result: "
                          f"{problem or 'written'}); last output:\n"
                          + "\n".join(tail + _engine_errors(folder)))
    log(f"computed {scene.name}: {result}")
    return result


def _engine_errors(folder: Path) -> list[str]:
    """The ERROR lines of a LAMMPS scene's own log (it stops the process on an error)."""
    try:
        lines = (Path(folder) / "lammps.log").read_text(errors="replace").splitlines()
    except OSError:
        return []
    return [line for line in lines if line.startswith("ERROR")][-3:]


def run_scene(script: str, spec: dict, yade_input: dict, folder: Path, result: str, *,
              name: str, force: bool = False, log=_LOG.info, progress: bool = True) -> Path:
    """Run one scene in this process unless its result is current; return the result file.

    Parameters
    ----------
    script : str
        File name in ``yade_scripts/``.
    spec : dict
        The hashed, engine-neutral spec (stored as ``spec.json``).
    yade_input : dict
        What the script reads (the spec in the script's terms, plus file paths).
    folder : Path
        The scene's cache folder.
    result : str
        File name the script writes when done (``bed.yade.gz`` or ``result.npz``).

    See Also
    --------
    execute, run_scenes
    """
    return execute(Scene(script, spec, yade_input, Path(folder), result, name, force=force),
                   log=log, progress=progress)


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


class _Tail:
    """Reads a job's ``log.jsonl`` from where it stood at submission, for its progress."""

    def __init__(self, path: Path):
        self.path = Path(path)
        try:
            self.offset = self.path.stat().st_size
        except OSError:
            self.offset = 0
        self.partial = ""
        self.started = False
        self.fraction = 0.0
        self.resumed = False
        self.last: dict = {}  # the last progress event (t~, steps/s, ETA)
        self.warnings: list[str] = []  # the script's warnings not yet logged

    def poll(self) -> None:
        try:
            with open(self.path) as fh:
                fh.seek(self.offset)
                chunk = fh.read()
                self.offset = fh.tell()
        except OSError:
            return
        lines = (self.partial + chunk).split("\n")
        self.partial = lines.pop()
        for line in lines:
            try:
                ev = json.loads(line)
            except ValueError:
                continue
            self.started = True
            kind = ev.get("event")
            if kind == "start":
                self.resumed = bool(ev.get("resumed"))
            if ev.get("n_total") and "iter" in ev:
                self.fraction = min(1.0, max(0.0, ev["iter"] / ev["n_total"]))
            if kind == "progress" and ev.get("n_total"):
                self.last = ev
            if kind == "warning":
                self.warnings.append(str(ev.get("message", ev)))
            if kind == "done":
                self.fraction = 1.0


class SweepProgress:
    """The sweep's progress, with ETA, from the jobs' logs: bars on a terminal, lines elsewhere.

    The host reads each submitted job's ``log.jsonl`` in its cache folder (the YADE script's
    JSON progress lines), so this works the same whether the job runs in a local process or
    on a Dask worker that writes to the shared data folder.  When ``file`` (default stderr) is
    a terminal, one bar for the sweep and one per running job: a job's bar appears when its log
    grows (the job started, not merely queued) and closes when it finishes.  Otherwise (a
    ``nohup`` run, a batch job, CI) nothing is drawn on ``file``; every ``line_s`` seconds one
    plain line goes to ``log`` instead, e.g.::

        sweep: 1.43/6 jobs (24 %), 0.52 jobs/h, ETA 8 h 47 min; walking small 31 % t~ 4.97/16

    (jobs done counting the running ones' fractions; the rate since this sweep started), and a
    job's warnings are logged as they appear in its log.

    Parameters
    ----------
    total : int
        Jobs in the sweep that are not reused.
    enabled : bool
        ``False`` shows nothing and reads no logs.
    file : file-like, optional
        Where bars are drawn (default ``sys.stderr``).
    log : callable, optional
        Receives the plain lines (default: INFO records of this module's logger).
    """

    #: Seconds between two reads of the logs while jobs run.
    poll_s = 1.0
    #: Seconds between two plain progress lines (off a terminal).
    line_s = PROGRESS_LINE_S

    def __init__(self, total: int, enabled: bool = True, file=None, log=None):
        self.file = sys.stderr if file is None else file
        self.enabled = bool(enabled)
        self.bars_on = self.enabled and bool(getattr(self.file, "isatty", lambda: False)())
        self.log = _LOG.info if log is None else log
        self.total = total
        self.jobs: dict[str, tuple[str, _Tail]] = {}
        self.bars: dict[str, object] = {}
        self.slots: dict[str, int] = {}
        self.finished = 0
        self.sweep = None
        self.started = self.last_line = time.monotonic()
        if self.bars_on:
            from tqdm import tqdm

            self._tqdm = tqdm
            self.sweep = tqdm(total=total, desc="sweep", unit="job", position=0, file=self.file,
                              dynamic_ncols=True,
                              bar_format="{desc}: {n:.2f}/{total} jobs |{bar}| "
                                         "{elapsed}<{remaining}")

    def _position(self) -> int:
        used = set(self.slots.values())
        return next(i for i in range(1, len(used) + 2) if i not in used)

    def start(self, key: str, scene: Scene) -> None:
        """Watch a job just submitted."""
        if self.enabled:
            self.jobs[key] = (scene.name, _Tail(Path(scene.folder) / "log.jsonl"))

    def done(self) -> float:
        """Jobs done, counting each running job's fraction."""
        return self.finished + sum(t.fraction for _, t in self.jobs.values())

    def line(self, now: float | None = None) -> str:
        """The plain progress line: done/total, fraction, rate, ETA, each running job's t~."""
        now = time.monotonic() if now is None else now
        done = self.done()
        head = f"sweep: {done:.2f}/{self.total} jobs ({100 * done / max(self.total, 1):.0f} %)"
        rate = done / max(now - self.started, 1e-9)
        if done > 0:
            head += (f", {3600 * rate:.2g} jobs/h, "
                     f"ETA {_duration((self.total - done) / rate)}")
        running = []
        for name, tail in self.jobs.values():
            if tail.started:
                job = f"{name} {100 * tail.fraction:.0f} %"
                if "t_tilde" in tail.last:
                    job += f" t~ {tail.last['t_tilde']:.2f}" + (
                        f"/{tail.last['duration_t_tilde']:g}" if "duration_t_tilde" in tail.last
                        else "")
                running.append(job)
        return head + ("; " + ", ".join(running) if running else "")

    def update(self) -> None:
        """Read what the running jobs logged and redraw (or, off a terminal, log a line)."""
        if not self.enabled:
            return
        if not self.bars_on:
            for name, tail in self.jobs.values():
                tail.poll()
                for warning in tail.warnings:
                    self.log(f"{name}: warning: {warning}")
                tail.warnings.clear()
            now = time.monotonic()
            if now - self.last_line >= self.line_s:
                self.last_line = now
                self.log(self.line(now))
            return
        for key, (name, tail) in self.jobs.items():
            tail.poll()
            bar = self.bars.get(key)
            if bar is None and tail.started:
                self.slots[key] = self._position()
                bar = self.bars[key] = self._tqdm(
                    total=1.0, initial=tail.fraction, desc=name + (" (resumed)" if tail.resumed
                                                                   else ""),
                    position=self.slots[key], file=self.file, leave=False, dynamic_ncols=True,
                    bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}")
            if bar is not None:
                bar.n = tail.fraction
                bar.refresh()
        self.sweep.n = self.done()
        self.sweep.refresh()

    def finish(self, key: str) -> None:
        """A job ended (finished or failed): drop its bar, count it."""
        if not self.enabled:
            return
        self.jobs.pop(key, None)
        self.slots.pop(key, None)
        bar = self.bars.pop(key, None)
        if bar is not None:
            bar.close()
        self.finished += 1
        self.update()

    def close(self) -> None:
        """Close every bar."""
        for bar in self.bars.values():
            bar.close()
        self.bars.clear()
        self.slots.clear()
        if self.sweep is not None:
            self.sweep.close()


def _key(folder) -> str:
    return str(Path(folder))


def run_scenes(scenes, *, executor: Executor | None = None, workers: int | None = None,
               log=_LOG.info, progress: bool = True, progress_file=None) -> list[Path]:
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
        if not s.force and _is_done(Path(s.folder), s.spec, s.result, s.unsettled_ok):
            log(f"reused {s.name}: {s.result_path}")
            done[key] = s.result_path
    todo = {k: s for k, s in unique.items() if k not in done}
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
    engine = {"engine": bed.engine.name, "ranks": ranks if bed.engine.name == "lammps" else 1}
    if bed.parent is None:
        return Scene(bed.builder, keyed_spec(bed.scene_kind, spec), bed.yade_input(), folder,
                     bed.result_file, name=name if bed.engine.name == "yade" else f"{name} (lammps)",
                     **engine)
    parent = bed_scene(bed.parent, data_dir, ranks)
    if bed.imported_from is not None:
        step = f"read into YADE from {bed.imported_from.name}"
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
    criterion (``Scene.unsettled_ok``): the hold settles it.
    """
    out = [bed_scene(bed, data_dir, ranks)]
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
                 ranks=ranks if run.engine == "lammps" else 1)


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
            progress: bool = True, progress_file=None, ranks: int = 1) -> list:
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

    Returns
    -------
    list of Path
        Each run's ``result.npz``.
    """
    runs = list(runs)
    scenes = sweep_scenes(runs, data_dir, checkpoint_wall_s, force, ranks)
    paths = run_scenes(scenes, executor=executor, workers=workers, log=log, progress=progress,
                       progress_file=progress_file)
    return paths[len(paths) - len(runs):]


def sweep_scenes(runs, data_dir, checkpoint_wall_s: float = 300.0,
                 force: bool = False, ranks: int = 1) -> list[Scene]:
    """Every scene of a sweep of ``WheelRunSpec``, in the order :func:`run_all` gives them to
    :func:`run_scenes`: each run's bed scenes (parent first), then the runs.  A bed shared by
    several runs appears once per run; ``run_scenes`` runs it once."""
    data_dir = Path(data_dir).resolve()
    runs = list(runs)
    scenes = [s for r in runs for s in bed_scenes(r.bed, data_dir, ranks)]
    return scenes + [wheel_scene(r, data_dir, checkpoint_wall_s, force=force, ranks=ranks)
                     for r in runs]


def _is_locked(folder: Path) -> bool:
    """True while a process holds the folder's ``.lock`` (a scene running there)."""
    try:
        fd = os.open(folder / ".lock", os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # closing releases a lock taken here
    return False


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


def scene_status(scene: Scene) -> str:
    """How far a scene has got, read from its folder, in one line (nothing is run).

    "done", "done, not settled (a hold's parent: accepted)", or for an unfinished scene whether
    it is running now (its folder's lock is held), its last logged step (a run: the fraction of
    its steps and t_tilde; a bed: the settling phase and step), whether a checkpoint is there to
    resume from, and the age of that log line; "not started" if it has no log.
    """
    folder = Path(scene.folder)
    if not scene.force and _is_done(folder, scene.spec, scene.result, scene.unsettled_ok):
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
              if any((folder / f).is_file() for f in ("checkpoint.yade.gz", "checkpoint.restart"))
              else "")
    age = time.time() - log_path.stat().st_mtime
    return f"{state}: {where}{resume} (logged {age / 60:.0f} min ago)"
