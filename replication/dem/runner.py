"""Launch YADE scenes as subprocesses, show their progress, reuse finished ones by spec hash.

Each scene runs as ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR`` in its own cache folder
``data/cache/dem/{beds,runs}/<spec hash[:16]>/``; the folder holds ``spec.json`` (the hashed
spec), the script's input, ``log.jsonl`` (its JSON progress lines) and its results.  A folder
whose result exists and whose ``spec.json`` hashes to the same value is reused, and the log says
"reused"; an interrupted run resumes from its checkpoint when launched again.  Two runs go side
by side by default: two single-thread runs use two cores better than one two-thread run
(``../shared/reference/dem.md``: 1.25-1.4x for two threads).
"""
from __future__ import annotations

import json
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from replication.datasets import spec_hash, write_text_atomic

from .yade_env import find_yade

SCRIPTS = Path(__file__).resolve().parents[2] / "yade_scripts"


class SceneFailed(RuntimeError):
    """A YADE scene exited with an error; the message names its folder and the log's tail."""


def cache_dir(data_dir: Path, kind: str, spec: dict) -> Path:
    return Path(data_dir) / "cache" / "dem" / kind / spec_hash(spec)[:16]


def _write_json(path: Path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=True))


def _is_done(folder: Path, spec: dict, result: str) -> bool:
    try:
        saved = json.loads((folder / "spec.json").read_text())
    except (OSError, ValueError):
        return False
    return (folder / result).is_file() and spec_hash(saved) == spec_hash(spec)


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


def run_scene(script: str, spec: dict, yade_input: dict, folder: Path, result: str, *,
              name: str, force: bool = False, log=print, progress: bool = True) -> Path:
    """Run one scene unless its result is current; return the result file.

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
    """
    folder = Path(folder)
    if not force and _is_done(folder, spec, result):
        log(f"reused {name}: {folder / result}")
        return folder / result
    exe = find_yade(log=log)
    folder.mkdir(parents=True, exist_ok=True)
    if force:
        for f in ("checkpoint.yade.gz", "checkpoint.npz", result):
            (folder / f).unlink(missing_ok=True)
    _write_json(folder / "spec.json", spec)
    _write_json(folder / "input.json", yade_input)
    cmd = [exe, "-n", "-j1", "-x", str(SCRIPTS / script), str(folder / "input.json"), str(folder)]
    log(f"computing {name}: {' '.join(cmd)}")
    bar = None
    slot = _slot()
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=1.0, desc=name, position=slot, leave=True,
                   bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}")
    tail = []
    with open(folder / "log.jsonl", "a") as jl, subprocess.Popen(
            cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
            bufsize=1) as proc:
        for line in proc.stdout:
            tail = (tail + [line.rstrip()])[-20:]
            if not line.startswith("{"):
                continue
            jl.write(line)
            jl.flush()
            try:
                ev = json.loads(line)
            except ValueError:
                continue
            if bar is not None and ev.get("event") == "progress" and ev.get("n_total"):
                bar.n = min(1.0, ev["iter"] / ev["n_total"])
                bar.refresh()
        rc = proc.wait()
    if bar is not None:
        bar.close()
    _free(slot)
    if rc != 0 or not (folder / result).is_file():
        raise SceneFailed(f"{name}: yade exited with {rc} in {folder}; last output:\n"
                          + "\n".join(tail))
    log(f"computed {name}: {folder / result}")
    return folder / result


_bed_locks: dict = {}
_bed_locks_guard = threading.Lock()


def build_bed(bed, data_dir, **kw) -> Path:
    """Settled bed file of a ``BedSpec`` (built once, shared by every run on it).

    Threads that need the same bed wait for one build.
    """
    spec = bed.to_json()
    folder = cache_dir(data_dir, "beds", spec)
    with _bed_locks_guard:
        lock = _bed_locks.setdefault(str(folder), threading.Lock())
    with lock:
        return run_scene("build_bed.py", spec, bed.yade_input(), folder, "bed.yade.gz",
                         name=f"bed g={bed.g:g} L={bed.L:g} seed={bed.seed}", **kw)


def run_wheel(run, data_dir, checkpoint_wall_s=300.0, **kw) -> Path:
    """``result.npz`` of a ``WheelRunSpec`` (builds its bed first if needed)."""
    bed_file = build_bed(run.bed, data_dir, **{k: v for k, v in kw.items() if k != "force"})
    spec = run.to_json()
    folder = cache_dir(data_dir, "runs", spec)
    return run_scene("bar_wheel.py", spec, run.yade_input(str(bed_file), checkpoint_wall_s),
                     folder, "result.npz", name=f"{run.mode} {run.size}", **kw)


def run_all(runs, data_dir, workers: int = 2, **kw) -> list:
    """Run several ``WheelRunSpec`` two at a time; results in order.

    Each run builds its bed first if no other run has (one build per bed, see ``build_bed``).
    """
    with ThreadPoolExecutor(max_workers=workers) as pool:
        return list(pool.map(lambda r: run_wheel(r, data_dir, **kw), runs))
