"""Smoke tier end to end in YADE: settled bed, bar wheel, dataset.

One session fixture (``conftest.smoke_walking``) runs the walking smoke pair (two beds, two
runs, about a minute on two cores) into a temporary data folder; the tests read what it
produced, and other test files copy its beds.
"""
import json
import math
import subprocess
from pathlib import Path

import numpy as np
import pytest

from replication.datasets import read_dataset
from replication.dem import runner, tiers

pytestmark = pytest.mark.yade
SCRIPTS = Path(__file__).resolve().parents[1] / "yade_scripts"
REQUIRED_ATTRS = ("Conventions", "title", "source", "history", "references", "spec_json",
                  "spec_hash", "git_commit", "wall_time_s")


@pytest.fixture(scope="session")
def smoke(smoke_walking):
    return smoke_walking


def test_dataset_has_design_variables_and_attributes(smoke):
    ctx, paths = smoke
    assert paths == [ctx.data_dir / "dem_walking_smoke.nc"]
    ds = read_dataset(paths[0])
    for a in REQUIRED_ATTRS:
        assert a in ds.attrs, a
    assert list(ds["size"].values) == ["small", "big"]
    for name in ("time", "t_tilde", "x", "z", "angle", "V", "T_y", "P", "P_tilde", "V_tilde",
                 "g", "L", "M", "omega", "rho_tilde", "g_tilde", "resumed", "run_segments"):
        assert name in ds.variables, name
    for name in ds.variables:
        assert "units" in ds[name].attrs, name
    # the paper's dimensionless inputs of the walking pair: rho~ = 44.4, g~ = 14.8 (Fig. 6)
    assert ds["rho_tilde"].values == pytest.approx([44.4, 44.4], rel=0.01)
    assert ds["g_tilde"].values == pytest.approx([14.8, 14.8], rel=0.01)
    spec = json.loads(ds.attrs["spec_json"])
    assert spec["kind"] == "dem_pair"


def test_reused_by_spec_hash(smoke):
    ctx, paths = smoke
    from replication.runs.dem_pairs import produce

    messages = []
    ctx2 = type(ctx)(tier=ctx.tier, force=False, data_dir=ctx.data_dir, fig_dir=ctx.fig_dir,
                     tables=ctx.tables, log=messages.append)
    assert produce(ctx2, "walking") == paths
    assert any(m.startswith("reused") for m in messages)


def _bed_info(ctx, size):
    run = tiers.run_specs(ctx.tables, "walking", "smoke")[size]
    folder = runner.cache_dir(ctx.data_dir, "beds", run.bed.to_json())
    return run, json.loads((folder / "bed.json").read_text())


@pytest.mark.parametrize("size", ["small", "big"])
def test_settled_bed_at_rest_and_2d(smoke, size):
    ctx, _ = smoke
    run, info = _bed_info(ctx, size)
    assert info["settled"]
    g = run.bed.g
    r_min = run.bed.contact.r_min
    # the builder's documented criterion: max speed < 0.01 sqrt(g 2 r_min)
    assert info["max_speed_m_s"] < 0.01 * math.sqrt(g * 2 * r_min)
    r_mean = 0.5 * (r_min + run.bed.contact.r_max)
    m_mean = 2500 * 4 / 3 * math.pi * r_mean**3
    assert info["settle_final_undamped"]["ke_per_grain"] < 1e-6 * m_mean * g * 2 * r_mean
    assert info["max_abs_y_m"] == 0.0
    assert info["max_abs_vy_m_s"] == 0.0
    assert info["max_abs_omega_x_z_rad_s"] == 0.0


def test_omega_held_and_torque_is_sum_over_members(smoke, tmp_path):
    ctx, _ = smoke
    run = tiers.run_specs(ctx.tables, "trudging", "smoke")["small"]
    bed = runner.cache_dir(ctx.data_dir, "beds", run.bed.to_json()) / "bed.yade.gz"
    inp = run.yade_input(str(bed), checkpoint_wall_s=1e9)
    inp["check_torque"] = True
    inp["duration_t_tilde"] = 0.3
    (tmp_path / "in.json").write_text(json.dumps(inp))
    subprocess.run(["yade", "-n", "-j1", "-x", str(SCRIPTS / "bar_wheel.py"),
                    str(tmp_path / "in.json"), str(tmp_path)], check=True, capture_output=True,
                   timeout=300)
    with np.load(tmp_path / "result.npz") as d:
        omega = d["series_omega_y"]
        check = d["series_torque_check"]
        T = d["series_T_y"]
    assert np.all(omega == run.omega)  # imposed exactly
    assert np.any(T != 0.0)  # the bar touched the bed
    # clump torque vs the sum over its members of (r_i - r_c) x F_i + T_i, evaluated after the
    # integrator has turned the lever arms by omega dt: equal to O(omega dt)
    dt = run.bed.contact.dt
    assert np.max(check) < 20 * run.omega * dt
