"""The atomic writer (`plan --out`, REPORT.md, every dataset) and dataset content checksums.

Each test states what a user would lose without the fix: a device node, pipe or folder replaced
by a file, a symlink replaced instead of its target written, two writers sharing a temporary
file, an orphaned temporary, or a dataset whose bytes changed being reused and published.
"""

import os
import stat
import subprocess
import sys

import netCDF4
import numpy as np
import pytest
import xarray as xr

from replication.datasets import (
    CHECKSUM_ATTR,
    DatasetError,
    OutputError,
    atomic,
    check_output_dir,
    content_checksum,
    ensure_dataset,
    is_current,
    read_dataset,
    write_atomic,
    write_dataset,
    write_text_atomic,
)

SPEC = {"engine": "test", "L": 0.125}
MARKER = 1.2345678901234567   # a value whose 8 bytes occur nowhere else in the file


def _dataset():
    t = np.linspace(0.0, 1.0, 64)
    return xr.Dataset({"slope": ("time", np.full(64, MARKER), {"units": "1"})},
                      coords={"time": ("time", t, {"units": "s"})})


def _entries(folder):
    return sorted(p.name for p in folder.iterdir())


# --- what is at the path ----------------------------------------------------------------------


def test_device_node_is_refused_and_kept(tmp_path):
    dev = tmp_path / "full"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o600, os.makedev(1, 7))  # /dev/full's numbers
    except PermissionError:
        pytest.skip("mknod needs CAP_MKNOD")
    with pytest.raises(OutputError, match="is a character device, which a write would destroy"):
        write_text_atomic(dev, "{}")
    assert stat.S_ISCHR(dev.lstat().st_mode)
    assert _entries(tmp_path) == ["full"]


def test_named_pipe_is_refused_and_kept(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    with pytest.raises(OutputError, match="is a named pipe"):
        write_text_atomic(fifo, "{}")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    assert _entries(tmp_path) == ["pipe"]


def test_folder_is_refused_and_kept(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "keep.txt").write_text("keep")
    with pytest.raises(OutputError, match="is a folder"):
        write_text_atomic(tmp_path / "d", "{}")
    assert (tmp_path / "d" / "keep.txt").read_text() == "keep"


def test_symlink_target_is_written_and_link_kept(tmp_path):
    target = tmp_path / "real.json"
    target.write_text("old")
    target.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(target)
    write_text_atomic(link, "new")
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text() == "new"
    assert stat.S_IMODE(target.stat().st_mode) == 0o640      # an existing file keeps its mode
    assert _entries(tmp_path) == ["link.json", "real.json"]


def test_symlink_to_a_device_is_refused(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    (tmp_path / "link").symlink_to(fifo)
    with pytest.raises(OutputError, match="pipe.*the target of the link"):
        write_text_atomic(tmp_path / "link", "{}")
    assert stat.S_ISFIFO(fifo.lstat().st_mode) and (tmp_path / "link").is_symlink()


def test_a_file_where_the_folder_should_be_is_one_line(tmp_path):
    (tmp_path / "f").write_text("keep")
    with pytest.raises(OutputError, match="a file is in the way"):
        write_text_atomic(tmp_path / "f" / "plan.json", "{}")
    assert (tmp_path / "f").read_text() == "keep"


# --- temporary files --------------------------------------------------------------------------


def test_two_writers_use_distinct_temporaries(tmp_path):
    """With one fixed temporary name the inner write removed the outer one's file."""
    path, seen = tmp_path / "x.txt", []

    def outer(tmp):
        seen.append(tmp)
        write_atomic(path, lambda inner_tmp: (seen.append(inner_tmp),
                                              open(inner_tmp, "w").write("inner")))
        with open(tmp, "w") as fh:
            fh.write("outer")

    write_atomic(path, outer)
    assert len(set(seen)) == 2
    assert path.read_text() == "outer" and _entries(tmp_path) == ["x.txt"]


def test_the_temporary_is_fsynced_before_the_rename(tmp_path, monkeypatch):
    events = []
    real_fsync, real_replace = os.fsync, os.replace
    monkeypatch.setattr(os, "fsync", lambda fd: (events.append("fsync"), real_fsync(fd)))
    monkeypatch.setattr(os, "replace", lambda a, b: (events.append("replace"), real_replace(a, b)))
    write_text_atomic(tmp_path / "x.txt", "data")
    assert events[:2] == ["fsync", "replace"]


def test_temporaries_of_killed_writers_are_removed(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    host = atomic._HOST
    orphan = tmp_path / f".x.nc.{host}.{dead.pid}.abcd1234.tmp"
    live = tmp_path / f".x.nc.{host}.{os.getpid()}.abcd1234.tmp"
    other_host = tmp_path / f".x.nc.otherhost.{dead.pid}.abcd1234.tmp"
    old_style, new_old_style = tmp_path / ".x.nc.ab12cd34.tmp", tmp_path / ".x.nc.ef56gh78.tmp"
    for p in (orphan, live, other_host, old_style, new_old_style):
        p.write_bytes(b"partial")
    two_days_ago = os.path.getmtime(old_style) - 2 * 86400
    os.utime(old_style, (two_days_ago, two_days_ago))
    write_text_atomic(tmp_path / "x.nc", "done")
    assert _entries(tmp_path) == sorted([
        live.name, other_host.name, new_old_style.name, "x.nc"])


# --- write failures and fail-fast checks ------------------------------------------------------


class _Usage:
    def __init__(self, free):
        self.free = free


def test_full_disk_is_one_line_and_keeps_the_previous_file(tmp_path, monkeypatch):
    path = write_dataset(_dataset(), tmp_path / "run.nc", title="t", source="s", spec=SPEC,
                         wall_time_s=0.0)
    before = path.read_bytes()

    def hdf5_full(self, *args, **kwargs):
        raise RuntimeError("NetCDF: Can't open HDF5 attribute")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf5_full)
    monkeypatch.setattr(atomic.shutil, "disk_usage", lambda p: _Usage(100))
    with pytest.raises(OutputError, match="no room left on its device"):
        write_dataset(_dataset(), path, title="t", source="s", spec=SPEC, wall_time_s=0.0)
    assert path.read_bytes() == before and _entries(tmp_path) == ["run.nc"]


def test_check_output_dir_refuses_a_file_a_full_or_unwritable_folder(tmp_path, monkeypatch):
    (tmp_path / "file").write_text("keep")
    with pytest.raises(OutputError, match="--data-dir .*file: a file is in the way"):
        check_output_dir(tmp_path / "file", "--data-dir")
    assert check_output_dir(tmp_path / "new" / "data", "--data-dir").is_dir()
    monkeypatch.setattr(atomic.shutil, "disk_usage", lambda p: _Usage(10))
    with pytest.raises(OutputError, match="--fig-dir .*only 10 bytes free"):
        check_output_dir(tmp_path, "--fig-dir")

    def read_only(*args, **kwargs):
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", read_only)
    with pytest.raises(OutputError, match="--data-dir .*not writable \\(Read-only file system\\)"):
        check_output_dir(tmp_path, "--data-dir")


# --- content checksums ------------------------------------------------------------------------


def _corrupt(path, old: float, new: float):
    raw = path.read_bytes()
    old_b, new_b = np.float64(old).tobytes(), np.float64(new).tobytes()
    assert raw.count(old_b) == 64
    path.write_bytes(raw.replace(old_b, new_b, 1))


def test_changed_bytes_are_detected_before_reuse(tmp_path):
    path = write_dataset(_dataset(), tmp_path / "run.nc", title="t", source="s", spec=SPEC,
                         wall_time_s=0.0)
    assert read_dataset(path)["slope"].values[0] == MARKER
    _corrupt(path, MARKER, 123.456)
    with xr.open_dataset(path) as ds:          # the file still opens: only the checksum tells
        assert ds["slope"].values[0] == 123.456
    with pytest.raises(DatasetError, match="corrupted: its contents no longer match"):
        read_dataset(path)
    assert not is_current(path, SPEC)
    messages = []
    ensure_dataset(path, SPEC, lambda: (_dataset(), "t", "s"), log=messages.append)
    assert messages[0].startswith(f"recomputing {path}: ") and "corrupted" in messages[0]
    assert read_dataset(path)["slope"].values[0] == MARKER


def test_checksum_is_of_the_contents_and_not_returned_as_data(tmp_path):
    path = write_dataset(_dataset(), tmp_path / "run.nc", title="t", source="s", spec=SPEC,
                         wall_time_s=0.0)
    with netCDF4.Dataset(path) as nc:
        stored = nc.getncattr(CHECKSUM_ATTR)
    assert stored == content_checksum(path) and len(stored) == 64
    assert CHECKSUM_ATTR not in read_dataset(path).attrs   # a property of the file, not the data
    with netCDF4.Dataset(path, "r+") as nc:               # an attribute is covered too
        nc.setncattr("title", "altered")
    assert content_checksum(path) != stored
    with pytest.raises(DatasetError, match="corrupted"):
        read_dataset(path)


def test_a_dataset_without_checksum_is_refused(tmp_path):
    """Deleting the checksum was a way past it: contents altered, then the attribute removed."""
    path = write_dataset(_dataset(), tmp_path / "run.nc", title="t", source="s", spec=SPEC,
                         wall_time_s=0.0)
    with netCDF4.Dataset(path, "r+") as nc:
        nc.variables["slope"][0] = 5 * MARKER
        nc.delncattr(CHECKSUM_ATTR)
    with pytest.raises(DatasetError, match=f"no {CHECKSUM_ATTR}: its contents cannot be verified"):
        read_dataset(path)
    assert not is_current(path, SPEC)
