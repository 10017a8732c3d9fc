"""CF-style attributes and provenance of newly written datasets; units of every dataset.

A dataset written now names its software versions, appends to ``history``, stores structured
attributes as JSON and marks ``time`` as CF's time (found by cf-xarray); every ``units`` string
of every committed dataset parses with a UDUNITS-aware units registry (cf-xarray's pint one).
Nothing of this enters a spec: a dataset's ``spec_hash`` is what it was.
"""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from replication.datasets import inventory, provenance, read_dataset, spec_hash, write_dataset

REPO = Path(__file__).resolve().parents[1]
SPEC = {"engine": "test", "L": 0.1}


def _pair():
    """A small dataset shaped like the DEM pairs: a 2-D auxiliary time, a label coordinate."""
    t = np.linspace(0.0, 1.0, 5)
    return xr.Dataset(
        {"P": (("size", "sample"), np.ones((2, 5)), {"units": "W", "long_name": "motor power"}),
         "g": ("size", [9.81, 2.45], {"units": "m s-2"})},
        coords={"size": ("size", ["small", "big"], {"units": "1"}),
                "time": (("size", "sample"), np.stack([t, 2 * t]), {"units": "s"})},
        attrs={"settings": "{'periods': 12, 'steps': [1, 2]}", "history": "2026-01-01 earlier",
               "nested": [[1, 2], [3]], "label": "(big - small) / small"},
    )


def _written(tmp_path, ds=None):
    path = write_dataset(_pair() if ds is None else ds, tmp_path / "pair.nc", title="t",
                         source="test 1.0", spec=SPEC, wall_time_s=0.5)
    return read_dataset(path)


def test_new_datasets_name_their_software_versions(tmp_path):
    ds = _written(tmp_path)
    versions = json.loads(ds.attrs["software_versions"])
    for name in ("python", "numpy", "xarray", "netCDF4", "matplotlib", "replication"):
        assert versions[name] and versions[name] != "not installed", name
    assert versions["numpy"] == np.__version__
    assert ds.attrs["spec_hash"] == spec_hash(SPEC)  # provenance never enters the identity


def test_history_is_appended_and_structured_attributes_are_json(tmp_path):
    ds = _written(tmp_path)
    lines = ds.attrs["history"].splitlines()
    assert lines[0] == "2026-01-01 earlier" and "created by the replication package" in lines[1]
    assert json.loads(ds.attrs["settings"]) == {"periods": 12, "steps": [1, 2]}
    assert json.loads(ds.attrs["nested"]) == [[1, 2], [3]]
    assert ds.attrs["label"] == "(big - small) / small"  # text that only looks like a literal
    assert ds.attrs["Conventions"] == "CF-style"


def test_cf_xarray_finds_time_and_the_auxiliary_coordinates(tmp_path):
    cf_xarray = pytest.importorskip("cf_xarray")  # noqa: F841 - registers the .cf accessor
    path = tmp_path / "pair.nc"
    write_dataset(_pair(), path, title="t", source="test 1.0", spec=SPEC, wall_time_s=0.5)
    with xr.open_dataset(path) as ds:
        assert ds.cf.standard_names["time"] == ["time"]
        assert ds.cf.axes["T"] == ["time"] and ds.cf["T"].dims == ("size", "sample")
        assert "axis" not in ds["time"].attrs  # a 2-D auxiliary time: CF-style, no axis
    import netCDF4

    with netCDF4.Dataset(path) as raw:  # the file itself says which coordinates P has
        assert set(raw["P"].coordinates.split()) == {"time"}
    series = xr.Dataset({"P": ("time", np.ones(3), {"units": "W"})},
                        coords={"time": ("time", np.arange(3.0), {"units": "s"})})
    write_dataset(series, path, title="t", source="test 1.0", spec=SPEC, wall_time_s=0.5)
    with xr.open_dataset(path) as ds:
        assert ds["time"].attrs["axis"] == "T" and ds.cf.axes["T"] == ["time"]


def _units(path):
    with xr.open_dataset(path, decode_times=False) as ds:
        return {f"{path.name}:{name}": ds[name].attrs["units"] for name in ds.variables
                if "units" in ds[name].attrs}


def test_every_units_string_of_the_committed_datasets_parses():
    cfu = pytest.importorskip("cf_xarray.units")
    pytest.importorskip("pint")
    units = {}
    for path in sorted((REPO / "data").glob("*.nc")):
        units.update(_units(path))
    assert units, "no committed datasets"
    bad = {}
    for where, text in units.items():
        try:
            cfu.units.parse_units(text)
        except Exception as exc:  # noqa: BLE001 - every failure is listed
            bad[where] = f"{text!r} ({type(exc).__name__})"
    assert not bad, bad


def test_a_dirty_tree_is_stamped_listed_and_warned(tmp_path, monkeypatch, caplog):
    monkeypatch.setattr(provenance, "git_state", lambda: ("abc123", ["replication/cli.py"]))
    with caplog.at_level("WARNING", logger="replication"):
        ds = _written(tmp_path)
    assert ds.attrs["git_commit"] == "abc123-dirty"
    assert json.loads(ds.attrs["git_dirty_files"]) == ["replication/cli.py"]
    assert "written from a dirty tree" in caplog.text
    rows = inventory.provenance_rows(tmp_path)
    assert [(r.name, r.dirty) for r in rows] == [("pair.nc", True)]
    monkeypatch.setattr(provenance, "git_state", lambda: ("abc124", []))
    again = _written(tmp_path, ds)  # rewritten clean: the stamp goes
    assert again.attrs["git_commit"] == "abc124" and "git_dirty_files" not in again.attrs
