"""replication.datasets: provenance, units, atomic writes, cache identity, corrupt files."""

import json
import os

import numpy as np
import pytest
import xarray as xr

from replication.datasets import (
    REQUIRED_ATTRS,
    DatasetError,
    OutputError,
    canonical_json,
    ensure_dataset,
    is_current,
    read_dataset,
    spec_hash,
    spec_of,
    write_dataset,
)

SPEC = {"engine": "test", "L": 0.0168, "seeds": (1, 2), "nested": {"b": 2, "a": 1}}


def _small_dataset():
    t = np.linspace(0.0, 1.0, 11)
    return xr.Dataset(
        {"P": ("time", np.sin(t), {"units": "W", "long_name": "motor power"}),
         "P_tilde": ("time", np.cos(t), {"units": "1"})},
        coords={"time": ("time", t, {"units": "s"})},
        attrs={"converged": True, "settings": {"dt": 1e-3}},
    )


def test_round_trip_carries_provenance(tmp_path):
    path = write_dataset(_small_dataset(), tmp_path / "sub" / "run.nc", title="a test",
                         source="test engine 1.0", spec=SPEC, wall_time_s=1.5)
    ds = read_dataset(path)
    for attr in REQUIRED_ATTRS:
        assert attr in ds.attrs
    assert ds.attrs["references"].endswith("doi:10.1103/PhysRevE.95.052901")
    assert json.loads(ds.attrs["spec_json"]) == json.loads(canonical_json(SPEC))
    assert spec_of(ds)["nested"] == {"a": 1, "b": 2}
    assert ds.attrs["wall_time_s"] == 1.5
    assert ds.attrs["converged"] == "true"       # bool stored as a string
    assert json.loads(ds.attrs["settings"]) == {"dt": 0.001}
    np.testing.assert_array_equal(ds["P"].values, np.sin(np.linspace(0.0, 1.0, 11)))
    assert ds["time"].attrs["units"] == "s"
    assert [p.name for p in path.parent.iterdir()] == ["run.nc"]   # no temporary left
    umask = os.umask(0)
    os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o666 & ~umask            # as open() would make it


def test_spec_hash_is_canonical_and_sensitive():
    reordered = {"nested": {"a": 1, "b": 2}, "seeds": [1, 2], "L": 0.0168, "engine": "test"}
    assert spec_hash(reordered) == spec_hash(SPEC)
    assert spec_hash({**SPEC, "L": 0.0224}) != spec_hash(SPEC)
    assert len(spec_hash(SPEC)) == 64
    with pytest.raises(ValueError, match="not finite"):
        spec_hash({"dt": float("nan")})


def test_is_current_reuse_changed_spec_and_truncation(tmp_path):
    path = write_dataset(_small_dataset(), tmp_path / "run.nc", title="t", source="s",
                         spec=SPEC, wall_time_s=0.0)
    assert is_current(path, SPEC)
    assert not is_current(path, {**SPEC, "L": 0.0224})
    assert not is_current(tmp_path / "absent.nc", SPEC)
    size = path.stat().st_size
    with open(path, "r+b") as fh:
        fh.truncate(size // 2)
    assert not is_current(path, SPEC)
    with pytest.raises(DatasetError, match="unreadable"):
        read_dataset(path)


def test_missing_units_refused_and_nothing_written(tmp_path):
    ds = _small_dataset()
    ds["P"].attrs.pop("units")
    with pytest.raises(ValueError, match=r"without a 'units' attribute: \['P'\]"):
        write_dataset(ds, tmp_path / "run.nc", title="t", source="s", spec=SPEC, wall_time_s=0.0)
    assert list(tmp_path.iterdir()) == []


def test_failed_write_keeps_previous_result(tmp_path, monkeypatch):
    path = write_dataset(_small_dataset(), tmp_path / "run.nc", title="t", source="s",
                         spec=SPEC, wall_time_s=0.0)
    before = path.read_bytes()

    def boom(self, *args, **kwargs):
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", boom)
    with pytest.raises(OutputError, match="cannot be written \\(disk full\\)"):
        write_dataset(_small_dataset(), path, title="t", source="s",
                      spec={**SPEC, "L": 1.0}, wall_time_s=0.0)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]


def test_dataset_without_provenance_is_rejected(tmp_path):
    path = tmp_path / "plain.nc"
    plain = _small_dataset()
    plain.attrs = {}
    plain.to_netcdf(path)
    with pytest.raises(DatasetError, match="missing provenance"):
        read_dataset(path)


def test_ensure_dataset_reuses_forces_and_recomputes_on_change(tmp_path):
    calls, messages = [], []

    def compute():
        calls.append(1)
        return _small_dataset(), "t", "s"

    path = tmp_path / "run.nc"
    ensure_dataset(path, SPEC, compute, log=messages.append)
    ensure_dataset(path, SPEC, compute, log=messages.append)
    ensure_dataset(path, SPEC, compute, force=True, log=messages.append)
    ensure_dataset(path, {**SPEC, "L": 1.0}, compute, log=messages.append)
    assert len(calls) == 3
    assert [m.split()[0] for m in messages] == [
        "computed", "reused", "recomputing", "computed", "recomputing", "computed"]
    assert "forced" in messages[2] and "another spec" in messages[4]   # a recompute says why
    with open(path, "r+b") as fh:        # a truncated file is recomputed, never read
        fh.truncate(64)
    ensure_dataset(path, {**SPEC, "L": 1.0}, compute, log=messages.append)
    assert len(calls) == 4 and messages[-1].startswith("computed")
    assert "unreadable" in messages[-2]


def test_code_fingerprint_tracks_source(tmp_path):
    from replication.datasets import code_fingerprint

    src = tmp_path / "engine"
    src.mkdir()
    (src / "law.py").write_text("K_N = 16411.0  # N/m\n")
    before = code_fingerprint(src)
    assert code_fingerprint(src) == before and len(before) == 16
    (src / "law.py").write_text("K_N = 164.11  # N/m\n")
    changed = code_fingerprint(src)
    assert changed != before
    (src / "notes.txt").write_text("not code")
    assert code_fingerprint(src) == changed  # only Python sources count
    other = tmp_path / "other"
    other.mkdir()
    (other / "law.py").write_text("K_N = 16411.0  # N/m\n")
    assert code_fingerprint(other) == before      # same file content and name, same identity
    with pytest.raises(FileNotFoundError, match="no such source"):
        code_fingerprint(tmp_path / "absent")


def test_write_text_atomic_replaces_whole_and_leaves_no_temporary(tmp_path):
    from replication.datasets import write_text_atomic

    path = write_text_atomic(tmp_path / "sub" / "REPORT.md", "first")
    write_text_atomic(path, "second")
    assert path.read_text() == "second"
    assert [p.name for p in path.parent.iterdir()] == ["REPORT.md"]


def test_fingerprint_ignores_comments_and_docstrings_not_code(tmp_path):
    """Editing a comment or a docstring keeps a source's fingerprint; editing code changes it
    (and the raw-bytes fingerprint of old datasets is remembered for legacy_spec)."""
    from replication.datasets.identity import _BYTE_FINGERPRINTS, code_fingerprint

    src = tmp_path / "scene.py"
    src.write_text('"""A scene."""\nK = 2.0  # [N/m]\n\n\ndef f(x):\n    """Doc."""\n    return K * x\n')
    base = code_fingerprint(src)
    src.write_text('"""A scene, reworded."""\nK = 2.0  # [N/m], from the paper\n\ndef f(x):\n'
                   '    """Other doc,\n    on two lines."""\n    return K * x\n')
    assert code_fingerprint(src) == base
    src.write_text('"""A scene."""\nK = 2.5  # [N/m]\n\n\ndef f(x):\n    """Doc."""\n    return K * x\n')
    assert code_fingerprint(src) != base
    assert _BYTE_FINGERPRINTS[base] != base  # the bytes differ from the code text


def test_a_dataset_of_the_legacy_identity_is_carried_across_not_rerun(tmp_path):
    """A dataset whose stored spec is legacy_spec(spec) is rewritten under spec's identity
    (same data, history and carried_across saying so); any other spec is not current."""
    import xarray as xr

    from replication.datasets import code_fingerprint, legacy_spec, spec_hash

    src = tmp_path / "m.py"
    src.write_text("X = 1  # a comment\n")
    spec = {"kind": "t", "code": code_fingerprint(src),
            "bed": {"engine": {"name": "yade", "version": "2023.02a", "n_size_classes": 8,
                               "fixer_period": 5}}}
    old = legacy_spec(spec)
    assert old["code"] != spec["code"] and "name" not in old["bed"]["engine"]
    path = tmp_path / "d.nc"
    ds = xr.Dataset({"v": ("t", [1.0, 2.0], {"units": "1"})}, coords={"t": ("t", [0.0, 1.0], {"units": "s"})})
    write_dataset(ds, path, title="t", source="test", spec=old, wall_time_s=1.0)
    assert not is_current(path, {**spec, "kind": "other"})
    assert is_current(path, spec)
    back = read_dataset(path)
    assert back.attrs["spec_hash"] == spec_hash(spec)
    assert json.loads(back.attrs["carried_across"])["spec_hash"] == spec_hash(old)
    assert "carried across" in back.attrs["history"]
    assert back["v"].values.tolist() == [1.0, 2.0]
