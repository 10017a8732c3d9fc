"""The DEM cache: a scene's folder and key, and whether the result in it can be used.

A scene of kind ``kind`` lives in ``data/cache/dem/<kind>/<key[:16]>/``, the key being the hash
of its spec together with the fingerprint of the engine scripts that run it (``SCENE_CODE``): a
changed spec or a changed scene never reuses an old result.  The folder holds ``spec.json``
(the spec and the code fingerprint), the script's input, ``log.jsonl`` (its JSON progress lines)
and its results.  A folder whose result reads back whole (:func:`result_problem`) and whose
``spec.json`` hashes to the same key is current (:func:`_is_done`); a folder named by the key
of before the identity change is adopted (:func:`adopt_legacy_folder`).

Cost: hashing reads the scene's few script files; checking a result reads it to its end (every
CRC), so a check costs one read of the result, never a run.
"""
from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np

from replication.datasets import code_fingerprint, legacy_spec, spec_hash, write_text_atomic

from . import engines
from .lock import _is_locked

#: Every scene kind, with the script files (``"<scripts folder>/<file>"``) whose fingerprint is
#: part of its key: its own script, what it imports and what built its input bed
#: (``replication.dem.engines``).
SCENE_CODE = engines.scene_kinds()


def engine_of(kind: str) -> str:
    """The name of the engine that runs scenes of ``kind``."""
    return engines.owner(kind).name


def scene_code(kind: str) -> list[Path]:
    """The script files whose fingerprint keys a scene of ``kind``."""
    return engines.owner(kind).code_files(kind)


def code_of(specs) -> str:
    """Fingerprint of the scripts a set of ``WheelRunSpec`` runs use (their kinds' union)."""
    files = sorted({f for r in specs for f in scene_code(r.scene_kind)})
    return code_fingerprint(*files)


def keyed_spec(kind: str, spec: dict) -> dict:
    """The spec as stored and hashed: the scene's spec plus its scripts' fingerprint."""
    return {"scene": spec, "code": code_fingerprint(*scene_code(kind))}


def cache_dir(data_dir: Path, kind: str, spec: dict) -> Path:
    """Cache folder of a scene of ``kind`` ("beds" or "runs") with ``spec`` (see ``keyed_spec``)."""
    return Path(data_dir) / "cache" / "dem" / kind / spec_hash(keyed_spec(kind, spec))[:16]


#: Arrays every ``result.npz`` of these scenes holds (all of them are written in one ``np.savez``).
RESULT_KEYS = {"result.npz": ("meta_json",), "bed.npz": ("x", "z", "r", "meta_json")}
#: Files written beside a result that its readers need too, each with the keys every bed script
#: writes into it (``build_bed.py``, ``stiffen_bed.py``, ``rest_bed.py``, ``import_bed.py`` of
#: either engine).
BED_INFO_KEYS = ("spec", "n_grains", "settled")
COMPANIONS = {"bed.yade.gz": {"bed.json": BED_INFO_KEYS}, "bed.npz": {"bed.json": BED_INFO_KEYS}}
#: Checkpoint files and folders of either engine (a run resumes from them): YADE's pair, and
#: LAMMPS's folder with the two it may leave while replacing it.
CHECKPOINTS = ("checkpoint.yade.gz", "checkpoint.npz", "checkpoint", "checkpoint.new",
               "checkpoint.old")
#: The exit status of a bed script that wrote its bed without meeting its settling criterion.
NOT_SETTLED_EXIT = 3


def _write_json(path: Path, obj) -> None:
    write_text_atomic(path, json.dumps(obj, indent=1, sort_keys=True))


def result_problem(path: Path, unsettled_ok: bool = False) -> str | None:
    """Why the result file at ``path`` cannot be used, or ``None`` if it reads back whole.

    A ``.npz`` must open with ``numpy.load``, hold the arrays of ``RESULT_KEYS`` and read every
    array to its end (each is a zip member with a CRC-32, so a flipped or missing byte fails);
    a ``.gz`` must decompress to its end (gzip checks its CRC-32 and length); companion files
    (``COMPANIONS``) must parse as JSON objects holding their keys (a ``bed.json`` of ``{}``
    does not), and a bed whose ``bed.json`` says it did not settle is not used unless
    ``unsettled_ok``.  A truncated file fails all of these.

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
    for name, keys in COMPANIONS.get(path.name, {}).items():
        try:
            info = json.loads((path.parent / name).read_text())
        except (OSError, ValueError) as exc:
            return f"its companion {name} is unreadable ({type(exc).__name__})"
        if not isinstance(info, dict):
            return f"its companion {name} is not a JSON object"
        absent = [k for k in keys if k not in info]
        if absent:
            return f"its companion {name} lacks {absent}"
        if info["settled"] is False and not unsettled_ok and not _held_at_rest(info):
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
