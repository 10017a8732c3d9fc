"""Provenance: where a dataset came from (the paper, the commit, the software versions).

:func:`provenance_attrs` gives the global attributes DESIGN.md requires of every dataset:
``Conventions``, ``title``, ``source`` (engine and version), ``history``, ``references`` (the
paper's DOI), ``spec_json`` (the whole run spec, canonical JSON), ``spec_hash`` (its sha256),
``git_commit``, ``wall_time_s`` and ``software_versions`` (JSON: Python, numpy, xarray, netCDF4
and its C libraries, matplotlib, this package); when the code differed from the commit, also
``git_dirty_files`` (JSON list).  Nothing here enters a spec or its hash: these attributes are
provenance of one write, so a dataset written before one of them existed is still current.
"""

from __future__ import annotations

import datetime as _dt
import math
import platform
import subprocess
from collections.abc import Mapping

from ..resources import checkout
from .identity import canonical_json, spec_hash

PAPER_DOI = "doi:10.1103/PhysRevE.95.052901"
REFERENCES = (
    "Slonaker, Motley, Zhang, Townsend, Senatore, Iagnemma, Kamrin, General scaling relations "
    f"for locomotion in granular media, Phys. Rev. E 95, 052901 (2017), {PAPER_DOI}"
)
CONVENTIONS = "CF-style"


#: What can change a result: "-dirty" flags uncommitted changes here, not in the README or data.
_CODE_PATHS = ("replication", "rft_model", "yade_scripts", "lammps_scripts", "paper_tables.yaml",
               "pyproject.toml")


def git_state() -> tuple[str, list[str]]:
    """HEAD of the checkout the package runs from and the code files that differ from it.

    Returns
    -------
    (str, list of str)
        The commit (``"unknown"`` for an installed wheel or outside git) and the paths under
        ``_CODE_PATHS`` with uncommitted changes (empty when clean).
    """
    root = checkout()
    if root is None:  # an installed wheel: site-packages may sit in someone's repository
        return "unknown", []
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=10,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no", "--", *_CODE_PATHS],
            cwd=root, capture_output=True, text=True, timeout=10, check=True,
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

    from .. import __version__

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
