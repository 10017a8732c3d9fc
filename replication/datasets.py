"""The one writer and reader of this package's netCDF datasets.

Every dataset carries CF-style global attributes and its provenance (DESIGN.md, Datasets):
``Conventions``, ``title``, ``source`` (engine and version), ``history``, ``references`` (the
paper's DOI), ``spec_json`` (the whole run spec, canonical JSON), ``spec_hash`` (its sha256),
``git_commit`` and ``wall_time_s``; a dataset written by this version also names
``software_versions`` (JSON: Python, numpy, xarray, netCDF4 and its C libraries, matplotlib,
this package) and, when the code differed from the commit, ``git_dirty_files`` (JSON list).
Every variable and coordinate must have a ``units`` attribute ("1" for dimensionless, UDUNITS
syntax such as ``m s-2``). Writes are atomic (:func:`write_atomic`): a unique temporary file in
the same folder, fsynced, then ``os.replace``, so a reader never sees a half-written result where
a finished one would be; a path holding a folder, device or pipe is refused, and a symlink's
target is written.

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

Each dataset written here also stores ``data_sha256``, a checksum of its encoded contents
(:func:`content_checksum`). A finished dataset is reused when its ``spec_hash`` matches the spec
of the run that would produce it and its contents still match that checksum (:func:`is_current`;
datasets written before checksums existed have none and are reused on the spec hash alone); a
truncated, corrupt or altered file is reported as not current, with the reason.
"""

from __future__ import annotations

import ast
import datetime as _dt
import errno
import hashlib
import io
import json
import logging
import math
import os
import platform
import re
import shutil
import socket
import stat
import subprocess
import tempfile
import time
import tokenize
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
    """A dataset that is missing, unreadable, truncated or lacks the required attributes.

    Parameters
    ----------
    message : str
        The whole one-line message, path included.
    reason : str, optional
        The message without the path, for text that must not depend on where the data
        folder is (REPORT.md). Defaults to `message`.
    """

    def __init__(self, message: str, reason: str | None = None):
        super().__init__(message)
        self.reason = message if reason is None else reason


class OutputError(ValueError):
    """An output path that cannot take a file (a folder, a device, a pipe, unwritable, full).

    The message is one line naming the path, what is wrong and the fix; the CLI exits 2.
    """


#: The room a folder must have before a step computes anything into it.
MIN_FREE_BYTES = 64 * 2**20
_HOST = socket.gethostname().replace(".", "_") or "host"
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe"),
          (stat.S_ISSOCK, "a socket"))
#: A temporary file older than this, of a process this host cannot check, is left behind.
_STALE_AGE_S = 24 * 3600


def _destination(path: Path) -> Path:
    """The regular file a write to ``path`` replaces.

    A symlink is followed: its target is written (atomically), the link itself stays. Anything
    at the path that is not a regular file (a folder, a device node such as /dev/full, a named
    pipe, a socket) is refused, never replaced.
    """
    dest = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = dest.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):  # a new file, or a file in the folder's way
        return dest
    except OSError as exc:
        raise OutputError(f"{path}: cannot be inspected ({exc.strerror}); choose another path") from None
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
        via = f" (the target of the link {path})" if dest != path else ""
        raise OutputError(f"{dest}{via}: is {kind}, which a write would destroy; give the path "
                          "of a regular file to write")
    return dest


def _make_folder(folder: Path, what: str = "folder") -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise OutputError(f"{what} {folder}: a file is in the way (a folder is needed there); "
                          "give a folder path") from None
    except OSError as exc:
        raise OutputError(f"{what} {folder}: cannot be created ({exc.strerror}); give a "
                          "writable folder") from None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists, owned by another user
        return True
    return True


def remove_stale_temporaries(dest: Path) -> list[Path]:
    """Delete the temporary files that killed writers of ``dest`` left beside it.

    A temporary file is named ``.NAME.HOST.PID.XXXXXXXX.tmp``; one of this host whose process is
    gone is removed, and one of an older naming (no host and pid) once it is a day old. Those of
    other hosts (a cluster sharing the folder) are left to their own host.
    """
    pattern = re.compile(rf"^\.{re.escape(dest.name)}\.(?:(?P<host>[^.]+)\.(?P<pid>\d+)\.)?"
                         r"[^.]+\.tmp$")
    removed = []
    try:
        entries = list(os.scandir(dest.parent))
    except OSError:
        return removed
    for entry in entries:
        match = pattern.match(entry.name)
        if match is None or not entry.is_file(follow_symlinks=False):
            continue
        if match["host"] is None:
            try:
                stale = time.time() - entry.stat(follow_symlinks=False).st_mtime > _STALE_AGE_S
            except OSError:
                continue
        else:
            stale = match["host"] == _HOST and not _pid_alive(int(match["pid"]))
        if stale:
            try:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
            except OSError:
                pass
    return removed


def _fsync(path, flags=os.O_RDONLY) -> None:
    fd = os.open(path, flags)
    try:
        os.fsync(fd)
    except OSError:  # some filesystems cannot fsync a folder
        pass
    finally:
        os.close(fd)


def _write_failure(exc: BaseException, dest: Path, need_bytes: int) -> OutputError | None:
    """The one-line reason a write to ``dest`` failed, if it is the folder's fault."""
    try:
        free = shutil.disk_usage(dest.parent).free
    except OSError:
        free = None
    if (isinstance(exc, OSError) and exc.errno == errno.ENOSPC) or (
            free is not None and free < need_bytes):
        return OutputError(f"{dest}: no room left on its device ({free or 0} bytes free, about "
                           f"{need_bytes} needed); free some space or write elsewhere")
    if isinstance(exc, OSError):
        return OutputError(f"{dest}: cannot be written ({exc.strerror or exc}); choose a "
                           "writable path")
    return None


def write_atomic(path: Path | str, write, *, need_bytes: int = 0) -> Path:
    """Create ``path`` through ``write(tmp)`` on a temporary file, then a rename.

    The temporary file is unique (``tempfile.mkstemp`` in the same folder, named for this host
    and process), fsynced before the rename, and removed on any failure; temporaries that
    killed writers left are removed first (:func:`remove_stale_temporaries`). A symlink's target
    is written; a path that holds anything but a regular file is refused (:func:`_destination`).
    An existing file keeps its permission bits; a new one gets what ``open()`` would give it.

    Raises
    ------
    OutputError
        The path is a folder, device, pipe or socket, its folder cannot be made or written,
        or its device is full.
    """
    path = Path(path)
    dest = _destination(path)
    _make_folder(dest.parent)
    remove_stale_temporaries(dest)
    try:
        mode = stat.S_IMODE(dest.stat().st_mode)
    except OSError:
        mode = _READABLE
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.{_HOST}.{os.getpid()}.", suffix=".tmp",
                                   dir=dest.parent)
    except OSError as exc:
        raise _write_failure(exc, dest, need_bytes) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)  # mkstemp makes 0600; a shared data/ folder needs readers
        _fsync(tmp)
        os.replace(tmp, dest)
        _fsync(dest.parent)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        reason = _write_failure(exc, dest, need_bytes) if isinstance(exc, Exception) else None
        if reason is not None:
            raise reason from None
        raise
    return path


def write_text_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`write_atomic`; never half-written)."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda tmp: Path(tmp).write_bytes(data), need_bytes=len(data))


def check_output_dir(folder: Path | str, what: str = "folder",
                     need_bytes: int = MIN_FREE_BYTES) -> Path:
    """Fail fast, before any compute: ``folder`` must be (or become) a writable folder with room.

    Parameters
    ----------
    folder : path-like
        Where results will be written; created if missing.
    what : str
        How the message names it, e.g. ``"--data-dir"``.
    need_bytes : int
        Free space required [bytes].

    Raises
    ------
    OutputError
        It is a file, cannot be created or written, or has less than ``need_bytes`` free.
    """
    folder = Path(folder)
    _make_folder(folder, what)
    try:
        fd, probe = tempfile.mkstemp(prefix=f".write-probe.{_HOST}.{os.getpid()}.", dir=folder)
    except OSError as exc:
        raise OutputError(f"{what} {folder}: not writable ({exc.strerror}); give a writable "
                          "folder") from None
    os.close(fd)
    os.unlink(probe)
    free = shutil.disk_usage(folder).free
    if free < need_bytes:
        raise OutputError(f"{what} {folder}: only {free} bytes free, {need_bytes} needed; free "
                          "some space or write elsewhere")
    return folder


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
    note: str | None = None,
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
    note : str, optional
        What this write did, for the ``history`` line (default: "created ...").

    Returns
    -------
    pathlib.Path
        The written file.
    """
    path = Path(path)
    _check_units(ds)
    out = ds.copy()
    stamp = provenance_attrs(title=title, source=source, spec=spec, wall_time_s=wall_time_s)
    if note is not None:
        stamp["history"] = stamp["history"].split(" created ")[0] + f" {note}"
    stamp["history"] = _history(ds.attrs.get("history"), stamp["history"])
    if "git_dirty_files" not in stamp:
        out.attrs.pop("git_dirty_files", None)  # a clean write of a dataset once written dirty
    out.attrs = _storable_attrs({**out.attrs, **stamp})
    for name in list(out.data_vars) + list(out.coords):
        out[name].attrs = _storable_attrs(out[name].attrs)
    _cf_attrs(out)
    out.attrs.pop(CHECKSUM_ATTR, None)
    if "git_dirty_files" in stamp:
        _LOG.warning(f"{path.name}: written from a dirty tree ({stamp['git_commit']}; changed: "
                     f"{', '.join(json.loads(stamp['git_dirty_files']))}); "
                     "`replication provenance` lists such datasets")

    def write(tmp):
        out.to_netcdf(tmp, engine="netcdf4")
        _store_checksum(tmp)

    write_atomic(path, write, need_bytes=2 * out.nbytes + 2**20)
    return path


#: The global attribute that holds :func:`content_checksum` of the file, set at write time.
CHECKSUM_ATTR = "data_sha256"


def _feed(digest, *items) -> None:
    """Add each item to ``digest``, length-prefixed, so that no two sequences collide."""
    for item in items:
        if isinstance(item, str):
            data = b"s" + item.encode("utf-8", "surrogatepass")
        elif isinstance(item, bytes):
            data = b"b" + item
        else:
            arr = np.asarray(item)
            if arr.dtype.kind == "O":
                data = b"o" + "\0".join(map(str, arr.ravel().tolist())).encode("utf-8", "surrogatepass")
            else:
                data = f"a{arr.dtype.str}{arr.shape}".encode() + np.ascontiguousarray(arr).tobytes()
        digest.update(len(data).to_bytes(8, "little"))
        digest.update(data)


def content_checksum(path: Path | str) -> str:
    """sha256 (hex) of a netCDF file's encoded contents, as the file stores them.

    Covers every variable's name, type, dimensions, attributes and raw (not unpacked) values,
    and every global attribute but :data:`CHECKSUM_ATTR` itself; not the HDF5 layout, so the
    same contents always give the same checksum.
    """
    import netCDF4

    digest = hashlib.sha256()
    with netCDF4.Dataset(path) as nc:
        nc.set_auto_maskandscale(False)
        nc.set_auto_chartostring(False)
        for name in sorted(nc.ncattrs()):
            if name != CHECKSUM_ATTR:
                _feed(digest, "global", name, nc.getncattr(name))
        for name in sorted(nc.variables):
            var = nc.variables[name]
            _feed(digest, "variable", name, str(var.dtype), "/".join(var.dimensions))
            for attr in sorted(var.ncattrs()):
                _feed(digest, attr, var.getncattr(attr))
            _feed(digest, var[...])
    return digest.hexdigest()


def _store_checksum(path: Path | str) -> None:
    import netCDF4

    checksum = content_checksum(path)
    with netCDF4.Dataset(path, "r+") as nc:
        nc.setncattr(CHECKSUM_ATTR, checksum)


def read_dataset(path: Path | str) -> xr.Dataset:
    """Read a dataset fully into memory, check its contents and close the file.

    A dataset written with a :data:`CHECKSUM_ATTR` (every one :func:`write_dataset` writes) must
    still match it; one written before checksums existed is read as it is.

    Raises
    ------
    DatasetError
        If the file is missing, unreadable (truncated, corrupt), its contents differ from the
        checksum stored when it was written, or it lacks a required attribute.
    """
    path = Path(path)
    if not path.is_file():
        reason = "no such dataset; run the pipeline that produces it"
        raise DatasetError(f"{path}: {reason}", reason)
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            loaded = ds.load()
        stored = loaded.attrs.pop(CHECKSUM_ATTR, None)
        actual = None if stored is None else content_checksum(path)
    except Exception as exc:  # netCDF4 raises OSError, RuntimeError or ValueError by cause
        reason = f"unreadable ({type(exc).__name__}: {exc}); delete it and rerun"
        raise DatasetError(f"{path}: {reason}", reason) from None
    if stored is not None and stored != actual:
        reason = (f"corrupted: its contents no longer match the {CHECKSUM_ATTR} stored when "
                  "it was written; delete it and rerun what produces it")
        raise DatasetError(f"{path}: {reason}", reason)
    missing = [a for a in REQUIRED_ATTRS if a not in loaded.attrs]
    if missing:
        reason = f"missing provenance attributes {missing}; rerun to regenerate it"
        raise DatasetError(f"{path}: {reason}", reason)
    return loaded


def reuse_costly(path: Path | str, spec: Mapping, *, force: bool = False, log=print) -> bool:
    """Whether to reuse a dataset that takes hours to rebuild (a DEM one): the reuse check.

    True (and "reused PATH" logged) when ``path`` is current; False when it must be computed,
    with the reason logged unless it is absent. A file that is there but damaged (unreadable,
    or its contents no longer matching their checksum) is not rebuilt behind the user's back,
    as on a fresh clone that would quietly start hours of DEM: it raises, with the commands.

    Raises
    ------
    DatasetError
        The file is damaged and ``force`` is off.
    """
    path = Path(path)
    if force:
        return False
    if path.exists():
        try:
            read_dataset(path)
        except DatasetError as exc:
            raise DatasetError(f"{exc} (not rebuilt unasked: that reruns DEM for hours; restore "
                               f"it with `git checkout -- {path}`, or rebuild it with --force)") from None
    problem = dataset_problem(path, spec)
    if problem is None:
        log(f"reused {path}")
        return True
    if problem != "absent":
        log(f"recomputing {path}: {problem}")
    return False


def unreadable_datasets(folder: Path | str) -> list[str]:
    """One line for each ``*.nc`` in ``folder`` that :func:`read_dataset` refuses.

    A figure whose dataset is unreadable says "Not available", as for one never produced; this
    tells them apart, so that a report built over a damaged dataset does not pass as complete.
    """
    out = []
    for path in sorted(Path(folder).glob("*.nc")):
        try:
            read_dataset(path)
        except DatasetError as exc:
            out.append(str(exc))
    return out


def dataset_problem(path: Path | str, spec: Mapping) -> str | None:
    """Why ``path`` is not a current result of ``spec`` (``None`` when it is).

    "absent" when there is no file; otherwise the reason (unreadable, corrupted, other spec).
    """
    if not Path(path).exists():
        return "absent"
    try:
        ds = read_dataset(path)
    except DatasetError as exc:
        return str(exc)
    if ds.attrs.get("spec_hash") != spec_hash(spec):
        if ds.attrs.get("spec_hash") == spec_hash(legacy_spec(spec)):
            carry_across(path, ds, spec)
            return None
        return f"{path}: produced from another spec (spec_hash {str(ds.attrs.get('spec_hash'))[:12]})"
    return None


def is_current(path: Path | str, spec: Mapping) -> bool:
    """True when ``path`` is a readable, intact dataset produced from exactly this spec."""
    return dataset_problem(path, spec) is None


def code_text(source: str) -> str:
    """Python source without its comments, docstrings, blank lines and trailing blanks.

    What :func:`code_fingerprint` hashes, so that editing a comment or a docstring leaves a
    dataset's identity as it was, while any change to the code itself changes it.  Comments are
    the tokenizer's ``COMMENT`` tokens; docstrings the first string statement of a module, class
    or function (``ast``); both are stable across Python releases, unlike the token stream.
    """
    lines = source.splitlines()
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT:
            row, col = tok.start
            lines[row - 1] = lines[row - 1][:col]
    drop = set()
    for node in ast.walk(ast.parse(source)):
        body = getattr(node, "body", None)
        if (isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef)
                and body and isinstance(body[0], ast.Expr)
                and isinstance(body[0].value, ast.Constant)
                and isinstance(body[0].value.value, str)):
            drop.update(range(body[0].lineno, body[0].end_lineno + 1))
    kept = (line.rstrip() for k, line in enumerate(lines, 1) if k not in drop)
    return "\n".join(line for line in kept if line)


#: Each fingerprint this process computed, with the fingerprint of the same files' raw bytes,
#: the rule of datasets written before code_text: :func:`legacy_spec` maps one to the other.
_BYTE_FINGERPRINTS: dict[str, str] = {}


def code_fingerprint(*roots: Path | str) -> str:
    """sha256 (first 16 hex digits) of the code of the Python sources under ``roots``.

    Put it in a run's spec so that a change to the code that produces a dataset changes the
    dataset's identity, and an old result is never reused for new code (a cache by content).
    Each file counts by its :func:`code_text`, so comments and docstrings do not count.
    """
    digest, raw = hashlib.sha256(), hashlib.sha256()
    for root in roots:
        root = Path(root)
        if not root.is_absolute():
            root = _REPO / root
        if not root.exists():
            raise FileNotFoundError(f"{root}: no such source file or folder to fingerprint")
        files = sorted(root.rglob("*.py")) if root.is_dir() else [root]
        for file in files:
            name = (file.relative_to(root).as_posix() if root.is_dir() else file.name).encode()
            data = file.read_bytes()
            for d, body in ((digest, code_text(data.decode("utf-8")).encode()), (raw, data)):
                d.update(name)
                d.update(b"\0")
                d.update(body)
    out = digest.hexdigest()[:16]
    _BYTE_FINGERPRINTS[out] = raw.hexdigest()[:16]
    return out


#: The identity change :func:`legacy_spec` undoes, in words.
IDENTITY_CHANGE = ("the identity change (code fingerprints of code text, engine name and "
                   "release in every DEM spec)")


def legacy_spec(spec):
    """The spec as it was written before this package's identity change: code fingerprints of
    raw bytes (not :func:`code_text`), and a YADE scene's engine as its options alone (no
    engine name or release).  A dataset whose stored spec is this one holds the same runs of
    the same code, and is carried across (:func:`dataset_problem`) instead of rerun."""
    if isinstance(spec, Mapping):
        out = {k: legacy_spec(v) for k, v in spec.items()}
        if out.get("name") == "yade" and {"n_size_classes", "fixer_period"} <= set(out):
            out.pop("name")
            out.pop("version", None)
        return out
    if isinstance(spec, list | tuple):
        return [legacy_spec(v) for v in spec]
    if isinstance(spec, str):
        return _BYTE_FINGERPRINTS.get(spec, spec)
    return spec


def carry_across(path: Path | str, ds: xr.Dataset, spec: Mapping, why: str = IDENTITY_CHANGE) -> Path:
    """Rewrite a dataset made before an identity change under ``spec``'s new identity.

    Its data are kept as they are; ``spec_json``/``spec_hash`` become the new spec's,
    ``git_commit`` this checkout's, and ``carried_across`` records the former hash and commit
    (the software versions of the original run were not recorded).  ``why``: what changed in
    the identity while the runs and the code that reduces them stayed the same (default: the
    change :func:`legacy_spec` undoes), for the ``history`` line.
    """
    old = {"spec_hash": ds.attrs.get("spec_hash"), "git_commit": ds.attrs.get("git_commit"),
           "software_versions": ds.attrs.get("software_versions", "not recorded")}
    out = ds.copy()
    out.attrs["carried_across"] = canonical_json(old)
    write_dataset(out, path, title=ds.attrs["title"], source=ds.attrs["source"], spec=spec,
                  wall_time_s=float(ds.attrs["wall_time_s"]),
                  note=f"carried across {why}: the same runs of the same code, formerly "
                       f"spec_hash {str(old['spec_hash'])[:12]}")
    _LOG.info(f"carried {path} across {why} (same runs and code; new spec hash)")
    return Path(path)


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
        Receives "reused PATH", or why it recomputes and then "computed PATH (N s)".
    """
    path = Path(path)
    problem = "recompute forced (--force)" if force else dataset_problem(path, spec)
    if problem is None:
        log(f"reused {path}")
        return path
    if problem != "absent":
        log(f"recomputing {path}: {problem}")
    start = time.perf_counter()
    ds, title, source = compute()
    wall = time.perf_counter() - start
    write_dataset(ds, path, title=title, source=source, spec=spec, wall_time_s=wall)
    log(f"computed {path} ({wall:.1f} s)")
    return path


def spec_of(ds: xr.Dataset) -> dict:
    """The run spec a dataset was produced from."""
    return json.loads(ds.attrs["spec_json"])


def engine_of(ds: xr.Dataset, default: str = "?") -> str:
    """The engine a dataset's ``source`` attribute names first ("YADE", "LAMMPS"), or
    ``default`` without one."""
    return str(ds.attrs.get("source", default)).split(" ")[0]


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
