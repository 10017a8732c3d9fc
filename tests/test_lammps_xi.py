"""The xi plate in LAMMPS (``lammps_scripts/xi_plate.py``) through the calibration's runner.

A smoke-sized plate (``xi_calibration.smoke_cases``: a 2 x 0.6 L bed at the soft f = 0.001, the
smoke tier's step) on a LAMMPS bed held at rest, as the smoke LAMMPS pair of
``test_lammps_engine.py`` is.  Expected values come from the physics and the contract, not from
the code under test:

- the plate's motion is imposed (``fix move``): z_plate(t) = z0 - v t to round-off;
- RFT (Li et al. 2013): the force grows linearly with depth, and never below the weight of the
  grains above the plate (``test_xi_calibration._hydrostatic_xi``);
- YADE's plate on the same bed read from its ``bed.npz`` sees the same surface to the last digit
  and an xi within the engines' bound below.
"""
from __future__ import annotations

import math
import shutil
from types import SimpleNamespace

import numpy as np
import pytest
from test_xi_calibration import DATA, _hydrostatic_xi

from replication.datasets import read_dataset, spec_of
from replication.dem.specs import EngineOptions
from replication.runs import xi_calibration as xc
from replication.tables import load_tables

TABLES = load_tables()
#: Rest hold of the smoke LAMMPS bed [units of sqrt(2 r_min / g)].
HOLD = 1.0
#: Seed-to-seed relative standard deviation of the smoke plate's xi in LAMMPS [-], measured
#: over the beds of seeds 1-6 (docs/engines.md, "The xi plate").
SEED_SD = 0.092
#: Largest relative difference of xi between the engines on one bed [-].  Both runs start from
#: the same grains, but a plate's force chains diverge between any two integrations, so at
#: worst the two runs are independent draws of one distribution: their difference then has a
#: standard deviation sqrt(2) SEED_SD, and 2 sqrt(2) SEED_SD bounds it at two sigma.  A law,
#: unit or sampling fault between the engines shifts xi by more.
CROSS_ENGINE_TOL = 2.0 * math.sqrt(2.0) * SEED_SD


def _case(engine, imported_from=None):
    case = {**xc.smoke_cases((xc.G_REF,), 1)[0], "engine": engine, "rest_hold": HOLD}
    if imported_from is not None:
        case["imported_from"] = imported_from
    return case


@pytest.fixture(scope="module")
def lammps_plate(lammps, tmp_path_factory):
    """(case, spec, curve, meta, data folder) of the smoke plate in LAMMPS."""
    data = tmp_path_factory.mktemp("lammps_xi")
    case = _case(EngineOptions(name="lammps", version=lammps[1]))
    spec, res = xc.run_case(TABLES, "smoke", case, data, log=lambda m: None)
    curve, meta = xc._load(res)
    return case, spec, curve, meta, data


def _fit(curve):
    L = xc.plate_length(TABLES)
    return xc.fit_xi(curve["depth"], curve["F_z"], L * xc.plate_width(TABLES),
                     (xc.FIT_RANGE_L[0] * L, xc.FIT_RANGE_L[1] * L))


@pytest.mark.lammps
def test_lammps_plate_keeps_the_result_contract(lammps_plate):
    case, spec, c, meta, data = lammps_plate
    bed = xc.bed_of(TABLES, "smoke", case)
    assert xc.plate_kind(bed) == "lammps_xi"
    dt = bed.contact.dt
    inp = xc.plate_input(spec, "bed.npz", dt)
    assert "n_size_classes" not in inp and "fixer_period" not in inp  # YADE's options only
    every, p = inp["sample_every"], spec["plate"]
    k = np.arange(1, len(c["t"]) + 1)
    assert np.allclose(c["t"], k * every * dt, rtol=1e-12, atol=0)  # interval ends, first at 1
    # the speed is imposed exactly: the plate's centre read back moves at -v to round-off
    assert np.allclose(np.diff(c["z_plate"]) / np.diff(c["t"]), -p["speed"], rtol=1e-9)
    assert np.allclose(c["z_plate"], meta["z0"] - p["speed"] * c["t"], rtol=0, atol=1e-12)
    assert np.allclose(c["depth"], meta["z_surface_mean"] - (c["z_plate"] - p["sphere_radius"]))
    assert all(np.all(np.isfinite(c[key])) for key in ("F_z", "F_x"))
    deep = c["depth"] >= xc.FIT_RANGE_L[0] * p["L"]
    assert np.all(c["F_z"][deep] > 0)  # the grains push the plate up once it is in the bed
    max_depth = p["max_depth_L"] * p["L"]
    assert c["depth"][-1] >= max_depth > c["depth"][-2]  # stops at the first sample past it
    assert meta["reached_max_depth"] and meta["engine"] == "lammps"
    assert meta["lost_grains"] == 0 and meta["dt"] == dt
    logs = []
    xc.run_case(TABLES, "smoke", case, data, log=logs.append)
    assert logs and all(m.startswith("reused") for m in logs)


@pytest.mark.lammps
def test_lammps_plate_gives_a_linear_xi_above_hydrostatic(lammps_plate):
    fit = _fit(lammps_plate[2])
    assert fit["n"] >= xc.MIN_FIT_SAMPLES
    assert fit["xi"] > _hydrostatic_xi(xc.G_REF)
    assert fit["linearity"] < xc.SMOKE_LINEARITY_TOL


@pytest.mark.lammps
@pytest.mark.yade
def test_yade_plate_on_the_lammps_bed_gives_the_same_xi(lammps_plate):
    """YADE's plate on the LAMMPS bed read from its ``bed.npz``: the same surface and plate
    start to the last digit, and xi within ``CROSS_ENGINE_TOL`` of LAMMPS's."""
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (sudo apt-get install -y yade)")
    case, _, c_l, meta_l, data = lammps_plate
    yade_case = _case(EngineOptions(), imported_from=case["engine"])
    bed = xc.bed_of(TABLES, "smoke", yade_case)
    assert xc.plate_kind(bed) == "imported_xi" and bed.parent == xc.bed_of(TABLES, "smoke", case)
    logs = []
    _, res = xc.run_case(TABLES, "smoke", yade_case, data, log=logs.append)
    assert any(m.startswith("reused bed") and "(lammps)" in m for m in logs)  # not rebuilt
    c_y, meta_y = xc._load(res)
    assert meta_y["z_surface_mean"] == pytest.approx(meta_l["z_surface_mean"], rel=1e-12)
    assert meta_y["z_surface_max"] == pytest.approx(meta_l["z_surface_max"], rel=1e-12)
    assert meta_y["n_grains"] == meta_l["n_grains"] and meta_y["reached_max_depth"]
    xi_l, xi_y = _fit(c_l)["xi"], _fit(c_y)["xi"]
    assert abs(xi_y / xi_l - 1.0) < CROSS_ENGINE_TOL, (xi_l, xi_y)


def test_yade_cases_keep_their_specs_and_scenes(tmp_path):
    """The engine seam leaves every YADE plate as it was: the committed dataset's run specs
    are what the cases give now, each run by YADE's scene script in a YADE cache kind."""
    path = DATA / "xi_calibration.nc"
    if not path.is_file():
        pytest.skip(f"{path} not produced yet (python -m replication figure xi)")
    ctx = SimpleNamespace(tier="quick", tables=TABLES)
    case_list = xc.cases("quick")
    assert xc.dataset_spec(ctx, case_list)["runs"] == spec_of(read_dataset(path))["runs"]
    for case in case_list:
        _, _, plate = xc.case_scenes(TABLES, "quick", case, tmp_path)
        assert (plate.script, plate.engine) == ("xi_calibration.py", "yade")
        assert plate.folder.parent.name in ("xi", "stiff_xi")
        assert {"n_size_classes", "fixer_period"} <= set(plate.yade_input)


def test_a_case_engine_that_is_not_engine_options_is_named():
    case = {**xc.smoke_cases()[0], "engine": "lammps"}
    with pytest.raises(xc.CalibrationError, match="case engine: 'lammps'.*EngineOptions"):
        xc.bed_of(TABLES, "smoke", case)
