"""Reuse by identity: a finished dataset is read, not recomputed, while it is current.

A dataset is current when it reads intact (:func:`~.netcdf.read_dataset`) and its stored
``spec_hash`` is that of the spec that would produce it now (:func:`dataset_problem`); a
truncated, corrupt or altered file is reported as not current, with the reason.
:func:`ensure_dataset` reuses or computes a cheap dataset; :func:`reuse_costly` refuses to
rebuild a damaged costly (DEM) one behind the user's back.  Within :func:`collecting_specs`
these three gather the spec each producer would write its dataset from, and compute, read and
write nothing (``replication.current``: which spec each dataset must have now).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

import xarray as xr

from .identity import IDENTITY_CHANGE, canonical_json, legacy_spec, spec_hash
from .netcdf import DatasetError, read_dataset, write_dataset

_LOG = logging.getLogger(__name__)
#: ``{file name: spec}`` gathered while :func:`collecting_specs` is active, else None.
_COLLECTED: ContextVar[dict | None] = ContextVar("collected_specs", default=None)


@contextmanager
def collecting_specs() -> Iterator[dict]:
    """Gather the spec each producer would write its dataset from; compute and write nothing.

    Within it, :func:`ensure_dataset`, :func:`reuse_costly` and :func:`is_current` record
    ``{file name: spec}`` in the dict this yields and answer "reuse it" without reading the
    file, so a producer called here returns at once; :func:`dataset_problem` carries nothing
    across (it only reads).

    Yields
    ------
    dict
        File name -> the spec its producer gave, filled as producers run.
    """
    found: dict = {}
    token = _COLLECTED.set(found)
    try:
        yield found
    finally:
        _COLLECTED.reset(token)


def _collected(path: Path | str, spec: Mapping) -> bool:
    """Record ``spec`` for ``path`` when collecting (:func:`collecting_specs`); whether it did."""
    found = _COLLECTED.get()
    if found is None:
        return False
    found[Path(path).name] = spec
    return True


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
    if _collected(path, spec):
        return True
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
            if _COLLECTED.get() is not None:
                return f"{path}: written before {IDENTITY_CHANGE}; not carried across here"
            carry_across(path, ds, spec)
            return None
        return f"{path}: produced from another spec (spec_hash {str(ds.attrs.get('spec_hash'))[:12]})"
    return None


def is_current(path: Path | str, spec: Mapping) -> bool:
    """True when ``path`` is a readable, intact dataset produced from exactly this spec."""
    if _collected(path, spec):
        return True
    return dataset_problem(path, spec) is None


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
    if _collected(path, spec):
        return path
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
