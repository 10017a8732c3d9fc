"""The one writer and reader of this package's netCDF datasets.

Every variable and coordinate must have a ``units`` attribute ("1" for dimensionless, UDUNITS
syntax such as ``m s-2``); :func:`write_dataset` adds the provenance attributes
(:mod:`.provenance`) and writes atomically (:mod:`.atomic`).

CF: ``history`` is appended to (one line per write), structured attributes are JSON (a dict is
stored as canonical JSON, a Python-repr dict or list is turned into JSON), xarray writes the
``coordinates`` attribute of every variable with auxiliary coordinates, and ``time`` [s] gets
``standard_name = "time"`` (``axis = "T"`` where it is a dimension).  Two points of CF are not
met, so the files say ``Conventions = "CF-style"`` rather than claiming CF-1.10: times are
elapsed seconds of a run, not "seconds since" a calendar date, and are often 2-D auxiliary
coordinates (test, sample) without ``axis``; label coordinates (``size``, ``mode``) carry
``units = "1"``.

Each dataset written here also stores ``data_sha256``, a checksum of its encoded contents
(:func:`content_checksum`); :func:`read_dataset` refuses a file whose contents no longer match
it, and one without it (its contents cannot be verified: removing the attribute must not be a
way past the check).
"""

from __future__ import annotations

import ast
import hashlib
import json
import logging
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import xarray as xr

from ..files import not_regular
from .atomic import write_atomic
from .identity import canonical_json
from .provenance import provenance_attrs

REQUIRED_ATTRS = (
    "Conventions", "title", "source", "history", "references", "spec_json", "spec_hash",
    "git_commit", "wall_time_s",
)

_LOG = logging.getLogger(__name__)
#: CF standard names of variables of these datasets, by variable name and units (where the CF
#: table has one; most quantities here, a wheel's power or slip, have none).
STANDARD_NAMES = {("time", "s"): "time"}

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

    Every dataset :func:`write_dataset` writes stores its :data:`CHECKSUM_ATTR`; the contents
    must still match it, and a file without one is refused (its contents cannot be verified).

    Raises
    ------
    DatasetError
        If the file is missing, not a regular file (a named pipe), unreadable (truncated,
        corrupt), lacks a required attribute or its checksum, or its contents differ from the
        checksum stored when it was written.
    """
    path = Path(path)
    kind = not_regular(path)
    if kind is not None:  # opening a named pipe would wait for ever
        reason = f"is {kind}, not a dataset file; remove it, or give the netCDF file"
        raise DatasetError(f"{path}: {reason}", reason)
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
    missing = [a for a in REQUIRED_ATTRS if a not in loaded.attrs]
    if missing:
        reason = f"missing provenance attributes {missing}; rerun to regenerate it"
        raise DatasetError(f"{path}: {reason}", reason)
    if stored is None:
        reason = (f"no {CHECKSUM_ATTR}: its contents cannot be verified; restore it (`git "
                  "checkout -- FILE` for a committed one) or rerun what produces it")
        raise DatasetError(f"{path}: {reason}", reason)
    if stored != actual:
        reason = (f"corrupted: its contents no longer match the {CHECKSUM_ATTR} stored when "
                  "it was written; delete it and rerun what produces it")
        raise DatasetError(f"{path}: {reason}", reason)
    return loaded

def spec_of(ds: xr.Dataset) -> dict:
    """The run spec a dataset was produced from."""
    return json.loads(ds.attrs["spec_json"])


def engine_of(ds: xr.Dataset, default: str = "?") -> str:
    """The engine a dataset's ``source`` attribute names first ("YADE", "LAMMPS"), or
    ``default`` without one."""
    return str(ds.attrs.get("source", default)).split(" ")[0]
