"""The DEM drawbar pull (Eq. 9): its spec, and the force YADE puts on the wheel.

The pull is checked where its effect is known exactly: a wheel released high above the bed is
in free flight, so its hub moves under gravity and the pull alone, V_x(t) = -(F_d / M) t and
z(t) = z_0 - g t^2 / 2 (Newton's second law; no grain touches it).  The same holds after a
checkpoint and resume, which is where a permanent force could be lost (YADE does not save it
with the scene).  With no pull the drawbar scene must be the plain bar-wheel scene bit for bit.
"""
import dataclasses
import json
import shutil
import signal

import numpy as np
import pytest
from yade_kill import kill_after_first_checkpoint

from replication.dem import runner, tiers
from replication.dem.specs import SpecError
from replication.tables import load_tables


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _needs_yade():
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")


def test_no_pull_keeps_the_plain_scene_and_its_hash(tables):
    # on beds as built (a run on held beds has its own folder kind, ``rest_runs``)
    plain = tiers.run_specs(tables, "trudging", "quick", rest_hold=0.0)["small"]
    pulled = tiers.run_specs(tables, "trudging", "quick", drawbar_ratio=0.3, rest_hold=0.0)["small"]
    assert "drawbar_force" not in plain.to_json()
    assert (plain.script, plain.scene_kind) == ("bar_wheel.py", "runs")
    assert (pulled.script, pulled.scene_kind) == ("drawbar_wheel.py", "drawbar_runs")
    assert pulled.hash != plain.hash
    assert pulled.drawbar_force == pytest.approx(0.3 * plain.M * plain.bed.g, rel=1e-12)
    assert pulled.drawbar_ratio == pytest.approx(0.3, rel=1e-12)
    assert pulled.yade_input("bed.yade.gz")["drawbar_force"] == pulled.drawbar_force


def test_both_sizes_share_the_dimensionless_pull(tables):
    runs = tiers.run_specs(tables, "trudging", "quick", drawbar_ratio=0.1)
    ratios = [r.drawbar_force / (r.M * r.bed.g) for r in runs.values()]
    assert ratios == pytest.approx([0.1, 0.1], rel=1e-12)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), float("inf")])
def test_a_bad_pull_is_refused_with_its_field(tables, bad):
    run = tiers.run_specs(tables, "trudging", "quick")["small"]
    with pytest.raises(SpecError, match="run.drawbar_force"):
        dataclasses.replace(run, drawbar_force=bad)
    with pytest.raises(ValueError, match="drawbar_ratio"):
        tiers.run_specs(tables, "trudging", "quick", drawbar_ratio=bad)


def _free_flight_run(tables, ratio, duration):
    """Smoke walking small, released 1.5 L above the surface: the bar's tips (L/2 from the hub)
    reach the grains after falling 1 L, at t~ = sqrt(2) = 1.41."""
    run = tiers.run_specs(tables, "walking", "smoke", drawbar_ratio=ratio)["small"]
    return dataclasses.replace(run, hub_height_L=1.5, duration_t_tilde=duration,
                               snapshot_t_tilde=(duration,))


def _series(path):
    with np.load(path) as d:
        return {k[len("series_"):]: d[k] for k in d.files if k.startswith("series_")}


def _assert_free_flight(run, s, t_max):
    """Samples with t < t_max follow the free-flight law to the step's resolution."""
    a = run.drawbar_force / run.M  # [m/s^2] backward
    dt = run.bed.contact.dt
    sel = s["t"] < t_max * run.t_scale
    assert sel.sum() >= 5
    t, V, x, z = s["t"][sel], s["V"][sel], s["x"][sel], s["z"][sel]
    # leapfrog with a constant force: V after n steps is -a n dt, and the sample's clock may sit
    # a step off; positions sum the half-step velocities, a few steps' worth of a t dt off
    np.testing.assert_allclose(V, -a * t, rtol=0, atol=2 * a * dt + 1e-12)
    lag = 4 * dt * t  # [s^2]
    np.testing.assert_array_less(abs(x - x[0] + 0.5 * a * t**2), a * lag + 1e-12)
    g = run.bed.g
    np.testing.assert_array_less(abs(z - z[0] + 0.5 * g * t**2), g * lag + 1e-12)


def test_pull_decelerates_a_wheel_in_free_flight_also_after_a_resume(tables, tmp_path):
    """SIGKILL the run after its first checkpoint and relaunch it: every free-flight sample,
    before and after the resume, follows V = -(F_d/M) t (a lost pull would freeze V)."""
    _needs_yade()
    run = _free_flight_run(tables, ratio=0.5, duration=1.2)
    scene = runner.wheel_scene(run, tmp_path, checkpoint_wall_s=2.0)
    runner.execute(runner.bed_scene(run.bed, tmp_path), log=lambda m: None)
    folder = scene.folder
    assert kill_after_first_checkpoint(scene) == -signal.SIGKILL
    result = runner.execute(scene, log=lambda m: None)
    starts = [json.loads(line) for line in (folder / "log.jsonl").read_text().splitlines()
              if '"start"' in line]
    assert starts[-1]["resumed"] is True
    resumed_at = starts[-1]["iter"] * run.bed.contact.dt  # [s]
    s = _series(result)
    assert (s["t"] > resumed_at + 2 * run.sample_interval_t_tilde * run.t_scale).sum() >= 3
    _assert_free_flight(run, s, t_max=1.2)


def test_drawbar_scene_without_pull_is_the_bar_wheel_scene(tables, tmp_path, smoke_bed):
    _needs_yade()
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    plain = runner.wheel_scene(run, tmp_path)
    smoke_bed(run, tmp_path)
    same = dataclasses.replace(plain, script="drawbar_wheel.py",
                               folder=tmp_path / "drawbar_zero",
                               yade_input={**plain.yade_input, "drawbar_force": 0.0})
    a = _series(runner.execute(plain, log=lambda m: None))
    b = _series(runner.execute(same, log=lambda m: None))
    assert sorted(a) == sorted(b)
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def test_committed_pulled_pairs_carry_their_pull(tables):
    """Each committed pulled pair holds F_d = F~ M g in both tests, and is the current spec's."""
    from pathlib import Path

    from replication.datasets import is_current, read_dataset
    from replication.dem.variants import STUDIES

    data = Path(__file__).resolve().parents[1] / "data"
    for v in STUDIES["drawbar"].at("quick"):
        ratio = v.get("drawbar_ratio")
        path = v.path(data, "quick")
        if not path.is_file():
            pytest.skip(f"{path.name} not produced (python -m replication figure drawbar_dem)")
        assert is_current(path, tiers.pair_spec(v.specs(tables, "quick"))), path.name
        ds = read_dataset(path)
        assert ds.attrs["drawbar_ratio"] == pytest.approx(ratio, rel=1e-12)
        expected = ratio * ds["M"].values * ds["g"].values
        np.testing.assert_allclose(ds["drawbar_force"].values, expected, rtol=1e-12)
