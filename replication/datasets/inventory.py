"""The provenance of every dataset in a folder, each read in full against its checksum
(``replication provenance``): what :mod:`.provenance` stamped on it when it was written."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .netcdf import DatasetError, read_dataset


@dataclass(frozen=True)
class ProvenanceRow:
    """What one dataset says of the code and software that wrote it.

    ``problem`` is why it cannot be trusted (unreadable, no checksum, contents altered, not
    current), else None.
    """

    name: str
    git_commit: str
    dirty: bool
    versions: dict
    problem: str | None = None

    def line(self) -> str:
        """``name  commit  [dirty]  python X numpy Y ...`` (or "no software versions"), then
        ``NOT CURRENT: why`` for a dataset with a problem."""
        versions = " ".join(f"{k} {v}" for k, v in self.versions.items()) or "no software versions"
        line = (f"{self.name:<40} {self.git_commit[:12]:<12} "
                f"{'dirty' if self.dirty else 'clean':<5}  {versions}")
        return line if self.problem is None else f"{line}  NOT CURRENT: {self.problem}"


def _row(path: Path) -> ProvenanceRow:
    """The row of one file: its contents verified (``read_dataset``) before its stamp is read."""
    try:
        attrs = read_dataset(path).attrs
    except DatasetError as exc:
        return ProvenanceRow(path.name, "unknown", False, {}, exc.reason)
    commit = str(attrs.get("git_commit", "unknown"))
    try:
        versions = json.loads(attrs.get("software_versions", "{}"))
    except ValueError:
        versions = {}
    return ProvenanceRow(path.name, commit, commit.endswith("-dirty"), versions)


def provenance_rows(data_dir: Path | str) -> list[ProvenanceRow]:
    """One row per ``*.nc`` of ``data_dir``, each read in full and checked against its
    checksum: a damaged file is a row with its ``problem``, never left out.

    Raises
    ------
    FileNotFoundError, NotADirectoryError
        ``data_dir`` is missing or not a folder.
    """
    data_dir = Path(data_dir)
    if not data_dir.exists():
        raise FileNotFoundError(f"{data_dir}: no such folder")
    if not data_dir.is_dir():
        raise NotADirectoryError(f"{data_dir}: not a folder")
    return [_row(path) for path in sorted(data_dir.glob("*.nc"))]
