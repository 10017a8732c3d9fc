"""The one writer and reader of this package's netCDF datasets.

Every dataset carries CF-style global attributes and its provenance (DESIGN.md, Datasets):
``Conventions``, ``title``, ``source`` (engine and version), ``history``, ``references`` (the
paper's DOI), ``spec_json`` (the whole run spec, canonical JSON), ``spec_hash`` (its sha256),
``git_commit`` and ``wall_time_s``; a dataset written by this version also names
``software_versions`` (JSON: Python, numpy, xarray, netCDF4 and its C libraries, matplotlib,
this package) and, when the code differed from the commit, ``git_dirty_files`` (JSON list).
Every variable and coordinate must have a ``units`` attribute ("1" for dimensionless, UDUNITS
syntax such as ``m s-2``). Writes are atomic: a temporary file in the same folder, then
``os.replace``, so a reader never sees a half-written result where a finished one would be.

CF: ``history`` is appended to (one line per write), structured attributes are JSON (a dict is
stored as canonical JSON, a Python-repr dict or list is turned into JSON), xarray writes the
``coordinates`` attribute of every variable with auxiliary coordinates, and ``time`` [s] gets
``standard_name = "time"`` (``axis = "T"`` where it is a dimension).  Two points of CF are not
met, so the files say ``Conventions = "CF-style"`` rather than claiming CF-1.10: times are
elapsed seconds of a run, not "seconds since" a calendar date, and are often 2-D auxiliary
coordinates (test, sample) without ``axis``; label coordinates (``size``, ``mode``) carry
``units = "1"``.

Nothing here enters a spec or its hash: the attributes added are provenance of one write, so a
dataset written before them is still current.

A finished dataset is reused when its ``spec_hash`` matches the spec of the run that would
produce it (:func:`is_current`); a truncated or corrupt file is reported as not current.
"""

from __future__ import annotations

import ast
import datetime as _dt
import hashlib
import json
import logging
import math
import os
import platform
import subprocess
import tempfile
import time
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from .resources import checkout

PAPER_DOI = "doi:10.1103/PhysRevE.95.052901"
REFERENCES = (
    "Slonaker, Motley, Zhang, Townsend, Senatore, Iagnemma, Kamrin, General scaling relations "
    f"for locomotion in granular media, Phys. Rev. E 95, 052901 (2017), {PAPER_DOI}"
)
CONVENTIONS = "CF-style"
REQUIRED_ATTRS = (
    "Conventions", "title", "source", "history", "references", "spec_json", "spec_hash",
    "git_commit", "wall_time_s",
)
_REPO = Path(__file__).resolve().parent.parent
_LOG = logging.getLogger(__name__)
#: CF standard names of variables of these datasets, by variable name and units (where the CF
#: table has one; most quantities here, a wheel's power or slip, have none).
STANDARD_NAMES = {("time", "s"): "time"}


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_READABLE = 0o666 & ~_umask()  # what an ordinary open() would give a new file


class DatasetError(RuntimeError):
    """A dataset that is missing, unreadable, truncated or lacks the required attributes."""


def write_text_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` through a temporary file and a rename (never half-written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def _jsonable(value):
    """Turn numpy scalars/arrays, tuples, paths and dataclass-free containers into JSON types."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"spec value {value!r} is not finite; specs must be finite numbers")
    return value


def canonical_json(spec: Mapping) -> str:
    """The canonical JSON text of a spec: sorted keys, no whitespace, finite numbers only."""
    return json.dumps(_jsonable(spec), sort_keys=True, separators=(",", ":"), allow_nan=False)


def spec_hash(spec: Mapping) -> str:
    """sha256 (hex) of the spec's canonical JSON: the run's identity and cache key."""
    return hashlib.sha256(canonical_json(spec).encode("utf-8")).hexdigest()


#: What can change a result: "-dirty" flags uncommitted changes here, not in the README or data.
_CODE_PATHS = ("replication", "rft_model", "yade_scripts", "paper_tables.yaml", "pyproject.toml")


def git_state() -> tuple[str, list[str]]:
    """HEAD of the checkout the package runs from and the code files that differ from it.

    Returns
    -------
    (str, list of str)
        The commit (``"unknown"`` for an installed wheel or outside git) and the paths under
        ``_CODE_PATHS`` with uncommitted changes (empty when clean).
    """
    if checkout() is None:  # an installed wheel: site-packages may sit in someone's repository
        return "unknown", []
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=_REPO, capture_output=True, text=True, timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", *_CODE_PATHS],
            cwd=_REPO, capture_output=True, text=True, timeout=10, check=True,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown", []
    return head, sorted(line[3:].strip() for line in dirty.splitlines() if line.strip())


def git_commit() -> str:
    """HEAD, with ``-dirty`` if the code or tables differ from it; "unknown" outside git."""
    head, dirty = git_state()
    return f"{head}-dirty" if dirty else head


def software_versions() -> dict[str, str]:
    """The versions of Python and of the libraries a dataset's numbers pass through."""
    from importlib import metadata

    import netCDF4

    from . import __version__

    versions = {"python": platform.python_version(), "replication": __version__}
    for name in ("numpy", "xarray", "netCDF4", "matplotlib"):
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    versions["netcdf-c"] = str(getattr(netCDF4, "__netcdf4libversion__", "unknown"))
    versions["hdf5"] = str(getattr(netCDF4, "__hdf5libversion__", "unknown"))
    return versions


def provenance_attrs(*, title: str, source: str, spec: Mapping, wall_time_s: float) -> dict:
    """The global attributes DESIGN.md requires, as netCDF-storable strings and numbers."""
    if not title or not source:
        raise ValueError("title and source must be non-empty strings")
    if not (isinstance(wall_time_s, int | float) and math.isfinite(wall_time_s) and wall_time_s >= 0):
        raise ValueError(f"wall_time_s: must be a finite number >= 0 s, got {wall_time_s!r}")
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    head, dirty = git_state()
    attrs = {
        "Conventions": CONVENTIONS,
        "title": title,
        "source": source,
        "history": f"{now} created by the replication package (python -m replication)",
        "references": REFERENCES,
        "spec_json": canonical_json(spec),
        "spec_hash": spec_hash(spec),
        "git_commit": f"{head}-dirty" if dirty else head,
        "wall_time_s": float(wall_time_s),
        "software_versions": canonical_json(software_versions()),
    }
    if dirty:
        attrs["git_dirty_files"] = canonical_json(dirty)
    return attrs


def _check_units(ds: xr.Dataset) -> None:
    missing = [name for name in list(ds.data_vars) + list(ds.coords) if "units" not in ds[name].attrs]
    if missing:
        raise ValueError(
            f"variables without a 'units' attribute: {missing}; set units "
            "(use '1' for dimensionless quantities)"
        )


def _repr_to_json(text: str) -> str:
    """A Python-repr dict or list (``"{'periods': 12}"``) as JSON; any other text unchanged."""
    if (text[:1], text[-1:]) not in (("{", "}"), ("[", "]")):
        return text
    try:
        json.loads(text)
        return text
    except ValueError:
        pass
    try:
        value = ast.literal_eval(text)
    except (ValueError, SyntaxError, MemoryError, RecursionError):
        return text
    try:
        return canonical_json(value)
    except (TypeError, ValueError):
        return text


def _storable_attrs(attrs: Mapping) -> dict:
    """netCDF attributes cannot be bool or dict: store those as strings (DESIGN.md); structured
    values (dicts, nested lists, Python-repr dicts) as JSON."""
    out = {}
    for key, value in attrs.items():
        if isinstance(value, bool | np.bool_):
            out[key] = str(bool(value)).lower()
        elif isinstance(value, Mapping):
            out[key] = canonical_json(value)
        elif isinstance(value, list | tuple) and any(
                isinstance(v, Mapping | list | tuple) for v in value):
            out[key] = canonical_json(value)  # netCDF holds flat arrays only
        elif value is None:
            out[key] = "none"
        elif isinstance(value, str):
            out[key] = _repr_to_json(value)
        else:
            out[key] = value
    return out


def _cf_attrs(ds: xr.Dataset) -> None:
    """Add the CF attributes a variable's name and units determine (in place)."""
    for name in list(ds.data_vars) + list(ds.coords):
        attrs = ds[name].attrs
        standard = STANDARD_NAMES.get((str(name), attrs.get("units")))
        if standard is not None:
            attrs.setdefault("standard_name", standard)
            if standard == "time" and ds[name].dims == (name,):
                attrs.setdefault("axis", "T")


def _history(previous, line: str) -> str:
    """CF's audit trail: the earlier lines, then this write's."""
    previous = str(previous or "").rstrip("\n")
    return f"{previous}\n{line}" if previous else line


def write_dataset(
    ds: xr.Dataset,
    path: Path | str,
    *,
    title: str,
    source: str,
    spec: Mapping,
    wall_time_s: float,
) -> Path:
    """Add provenance to ``ds`` and write it atomically to ``path`` (netCDF4).

    Parameters
    ----------
    ds : xarray.Dataset
        The data; every variable and coordinate must carry ``units``.
    path : path-like
        Destination ``.nc`` file; its folder is created if needed.
    title : str
        What the dataset is.
    source : str
        The engine and its version (e.g. ``"rft_model 0.1.0"``, ``"YADE 2023.02a"``).
    spec : mapping
        The full run spec; stored as ``spec_json`` and hashed into ``spec_hash``.
    wall_time_s : float
        Wall time that produced the data [s].

    Returns
    -------
    pathlib.Path
        The written file.
    """
    path = Path(path)
    _check_units(ds)
    out = ds.copy()
    stamp = provenance_attrs(title=title, source=source, spec=spec, wall_time_s=wall_time_s)
    stamp["history"] = _history(ds.attrs.get("history"), stamp["history"])
    if "git_dirty_files" not in stamp:
        out.attrs.pop("git_dirty_files", None)  # a clean write of a dataset once written dirty
    out.attrs = _storable_attrs({**out.attrs, **stamp})
    for name in list(out.data_vars) + list(out.coords):
        out[name].attrs = _storable_attrs(out[name].attrs)
    _cf_attrs(out)
    if "git_dirty_files" in stamp:
        _LOG.warning(f"{path.name}: written from a dirty tree ({stamp['git_commit']}; changed: "
                     f"{', '.join(json.loads(stamp['git_dirty_files']))}); "
                     "`replication provenance` lists such datasets")
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        out.to_netcdf(tmp, engine="netcdf4")
        os.chmod(tmp, _READABLE)  # mkstemp makes 0600; a shared data/ folder needs readers
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_dataset(path: Path | str) -> xr.Dataset:
    """Read a dataset fully into memory and close the file.

    Raises
    ------
    DatasetError
        If the file is missing, unreadable (truncated, corrupt) or lacks a required attribute.
    """
    path = Path(path)
    if not path.is_file():
        raise DatasetError(f"{path}: no such dataset; run the pipeline that produces it")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            loaded = ds.load()
    except Exception as exc:  # netCDF4 raises OSError, RuntimeError or ValueError by cause
        raise DatasetError(f"{path}: unreadable ({type(exc).__name__}: {exc}); delete it and rerun") from None
    missing = [a for a in REQUIRED_ATTRS if a not in loaded.attrs]
    if missing:
        raise DatasetError(f"{path}: missing provenance attributes {missing}; rerun to regenerate it")
    return loaded


def is_current(path: Path | str, spec: Mapping) -> bool:
    """True when ``path`` is a readable dataset produced from exactly this spec."""
    try:
        ds = read_dataset(path)
    except DatasetError:
        return False
    return ds.attrs.get("spec_hash") == spec_hash(spec)


def code_fingerprint(*roots: Path | str) -> str:
    """sha256 (first 16 hex digits) of the Python sources under ``roots``.

    Put it in a run's spec so that a change to the code that produces a dataset changes the
    dataset's identity, and an old result is never reused for new code (a cache by content).
    """
    digest = hashlib.sha256()
    for root in roots:
        root = Path(root)
        if not root.is_absolute():
            root = _REPO / root
        if not root.exists():
            raise FileNotFoundError(f"{root}: no such source file or folder to fingerprint")
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for file in files:
            digest.update((file.relative_to(root).as_posix() if root.is_dir() else file.name).encode())
            digest.update(b"\0")
            digest.update(file.read_bytes())
    return digest.hexdigest()[:16]


def ensure_dataset(path: Path | str, spec: Mapping, compute, *, force: bool = False,
                   log=print) -> Path:
    """Reuse ``path`` if it was produced from ``spec``; otherwise compute and write it.

    Parameters
    ----------
    path : path-like
        The dataset file.
    spec : mapping
        The run spec (including a :func:`code_fingerprint` of the producing code).
    compute : callable
        ``compute() -> (dataset, title, source)``; timed, then written with provenance.
    force : bool
        Recompute even when the file is current.
    log : callable
        Receives "reused PATH" or "computed PATH (N s)".
    """
    path = Path(path)
    if not force and is_current(path, spec):
        log(f"reused {path}")
        return path
    start = time.perf_counter()
    ds, title, source = compute()
    wall = time.perf_counter() - start
    write_dataset(ds, path, title=title, source=source, spec=spec, wall_time_s=wall)
    log(f"computed {path} ({wall:.1f} s)")
    return path


def spec_of(ds: xr.Dataset) -> dict:
    """The run spec a dataset was produced from."""
    return json.loads(ds.attrs["spec_json"])


@dataclass(frozen=True)
class ProvenanceRow:
    """What one dataset says of the code and software that wrote it."""

    name: str
    git_commit: str
    dirty: bool
    versions: dict

    def line(self) -> str:
        """``name  commit  [dirty]  python X numpy Y ...`` (or "no software versions")."""
        versions = " ".join(f"{k} {v}" for k, v in self.versions.items()) or "no software versions"
        return f"{self.name:<40} {self.git_commit[:12]:<12} {'dirty' if self.dirty else 'clean':<5}  {versions}"


def provenance_rows(data_dir: Path | str) -> list[ProvenanceRow]:
    """One row per dataset in ``data_dir`` (attributes only; an unreadable file is skipped)."""
    rows = []
    for path in sorted(Path(data_dir).glob("*.nc")):
        try:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                attrs = dict(ds.attrs)
        except Exception:  # noqa: BLE001 - a corrupt file is what read_dataset reports
            continue
        commit = str(attrs.get("git_commit", "unknown"))
        try:
            versions = json.loads(attrs.get("software_versions", "{}"))
        except ValueError:
            versions = {}
        rows.append(ProvenanceRow(path.name, commit, commit.endswith("-dirty"), versions))
    return rows
