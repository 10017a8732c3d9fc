"""Every committed dataset is current at HEAD: its checksum matches its contents and its
spec hash is that of the spec the pipeline would produce it from now.

The specs come from the producers themselves (``replication.current.expected_specs``); no
engine runs and nothing in ``data/`` is written.  When a change to the code or the tables
moves a dataset's spec (an engine script, a tier's number), this names the dataset: rerun
what produces it, or carry it across when the runs and their reduction did not change.
"""
from pathlib import Path

import netCDF4
import pytest

from replication import current
from replication.datasets import CHECKSUM_ATTR, content_checksum, spec_hash
from replication.dem import runner
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture
def no_engine(monkeypatch):
    """Any run handed to the runner fails the test."""
    def refuse(*args, **kwargs):
        pytest.fail("collecting the specs started a run")

    for name in ("run_all", "run_scenes"):
        monkeypatch.setattr(runner, name, refuse)


def _stamp(path: Path) -> tuple[str, str | None]:
    """(stored spec_hash, stored checksum) of a file, read without loading its data."""
    with netCDF4.Dataset(path) as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
    return str(attrs.get("spec_hash")), attrs.get(CHECKSUM_ATTR)


def test_every_committed_dataset_is_current_at_head(no_engine):
    expected = current.expected_specs(load_tables(), DATA)
    assert expected, "no dataset in data/"
    stale = {}
    for name, want in expected.items():
        stored, checksum = _stamp(DATA / name)
        if checksum is None or checksum != content_checksum(DATA / name):
            stale[name] = "its contents do not match its data_sha256 (or it has none)"
        elif want.unavailable is not None:
            stale[name] = want.unavailable
        elif stored not in {spec_hash(s) for s in want.specs}:
            stale[name] = f"spec_hash {stored[:12]}: {current.problem(DATA / name, want)}"
    assert not stale, stale


def test_an_unknown_dataset_is_an_error(tmp_path, no_engine):
    (tmp_path / "dem_walking_quick.nc").write_bytes((DATA / "dem_walking_quick.nc").read_bytes())
    (tmp_path / "my_own_run.nc").write_bytes((DATA / "dem_walking_quick.nc").read_bytes())
    with pytest.raises(current.UnknownDataset, match="my_own_run.nc: no step of the pipeline"):
        current.expected_specs(load_tables(), tmp_path)
