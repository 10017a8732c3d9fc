"""Stiffened beds: a bed settled at soft contacts, brought to stiffer ones at rest.

What physics fixes: at rest the contacts carry the bed's weight whatever their stiffness, so
raising k_n by a factor c shrinks the mean overlap by 1/c (Hooke's law at the same forces); every
contact must carry the new k_n exactly; the bed must pass the settling criterion of
``build_bed.py`` undamped and stay 2D.
"""
import dataclasses
import json
import shutil

import pytest

from replication.dem import engines, runner, tiers
from replication.dem.specs import STIFFEN_STAGE_FACTOR, SpecError
from replication.tables import load_tables

#: Soft and target stiffness factors of the smoke check (two stages of x2).
F0, F1 = 0.01, 0.04
#: Contacts are made and lost as a bed relaxes, so the mean overlap follows 1/c only up to the
#: change of the contact network (measured: 0.51 for c = 2).
OVERLAP_RTOL = 0.15


@pytest.fixture(scope="module")
def tables():
    return load_tables()


@pytest.fixture(scope="module")
def bed_cache(tmp_path_factory):
    """One data folder for the YADE tests of this module: the smoke tier's soft bed, which
    each of them starts from, is settled once and then reused by its spec hash."""
    return tmp_path_factory.mktemp("dem_data")


def _stiff(bed, f0=F0, f1=F1):
    return dataclasses.replace(bed, contact=dataclasses.replace(bed.contact, stiffness_factor=f1),
                               stiffened_from=f0)


def test_stages_double_up_to_the_target_and_follow_the_step_rule(tables):
    bed = _stiff(tiers.run_specs(tables, "walking", "smoke")["small"].bed, 0.1, 1.0)
    fs = [s["stiffness_factor"] for s in bed.stages()]
    assert fs == pytest.approx([0.2, 0.4, 0.8, 1.0])
    assert all(b / a <= STIFFEN_STAGE_FACTOR * (1 + 1e-12) for a, b in zip([0.1] + fs[:-1], fs, strict=True))
    for s in bed.stages():
        c = dataclasses.replace(bed.contact, stiffness_factor=s["stiffness_factor"])
        assert s["dt"] == c.dt and s["dt"] <= c.dt_limit


def test_soft_bed_keeps_its_hash_and_a_run_on_a_stiffened_bed_fingerprints_the_stiffener(tables):
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    assert "stiffened_from" not in run.bed.to_json()
    stiff = dataclasses.replace(run, bed=_stiff(run.bed))
    assert stiff.bed.parent == dataclasses.replace(
        run.bed, contact=dataclasses.replace(run.bed.contact, stiffness_factor=F0))
    assert (stiff.bed.builder, stiff.bed.scene_kind, stiff.scene_kind) == (
        "stiffen_bed.py", "stiff_beds", "stiff_runs")
    assert "yade_scripts/stiffen_bed.py" in runner.SCENE_CODE[stiff.scene_kind]


def test_a_smaller_settling_step_changes_only_the_stiffened_bed(tables):
    """``settle_step_factor`` sets the damped phases' step in units of sqrt(m_min / k) for every
    stage and the hold; unset it leaves the hashed spec as it was, and the soft bed the
    stiffened one starts from keeps the default step (so its hash, and its reuse)."""
    bed = _stiff(tiers.run_specs(tables, "walking", "smoke")["small"].bed, 0.1, 1.0)
    assert "settle_step_factor" not in bed.to_json()
    fine = dataclasses.replace(bed, settle_step_factor=0.07)
    assert fine.hash != bed.hash and fine.to_json()["settle_step_factor"] == 0.07
    assert fine.parent == bed.parent  # the soft bed, at the default step
    for s, coarse in zip(fine.stages(), bed.stages(), strict=True):
        c = dataclasses.replace(bed.contact, stiffness_factor=s["stiffness_factor"])
        assert s["settle_dt"] == pytest.approx(min(0.07 * c.time_unit, c.dt_limit), rel=1e-12)
        assert s["settle_dt"] < coarse["settle_dt"] and s["dt"] == coarse["dt"]
    held = dataclasses.replace(fine, rest_hold=5.0)
    assert held.parent == fine  # the hold settles again at the same, smaller step
    assert held.yade_input(parent_file="x")["settle_dt"] == fine.settle_dt
    # the same physical settling time: more steps
    assert fine.max_settle_steps > bed.max_settle_steps
    for bad in (0.0, -0.1, float("nan")):
        with pytest.raises(SpecError, match="bed.settle_step_factor"):
            dataclasses.replace(bed, settle_step_factor=bad)


@pytest.mark.parametrize("f0", [0.04, 0.1, 0.0, -0.01, float("nan")])
def test_stiffened_from_must_be_softer(tables, f0):
    bed = tiers.run_specs(tables, "walking", "smoke")["small"].bed
    with pytest.raises(SpecError, match="bed.stiffened_from"):
        _stiff(bed, f0=f0)


def test_stiffened_smoke_bed_is_at_rest_with_the_new_contacts(tables, bed_cache):
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    bed = _stiff(tiers.run_specs(tables, "walking", "smoke")["small"].bed)
    path = runner.build_bed(bed, bed_cache, log=lambda m: None)
    info = json.loads((path.parent / "bed.json").read_text())
    assert info["settled"] is True
    assert info["max_speed_m_s"] < info["criterion"]["v_tol"]
    assert info["max_abs_y_m"] == 0.0 and info["max_abs_vy_m_s"] == 0.0
    assert info["max_abs_omega_x_z_rad_s"] == 0.0
    # a bed at rest loses no grain to stiffer contacts, and the collider misses no overlap
    assert info["escaped_grains"] == 0
    assert info["missed_contacts_final"] == 0
    assert [st["missed_contacts"] for st in info["stages"]] == [0] * len(info["stages"])
    previous = info["mean_overlap_soft_m"]
    f_prev = F0
    for stage in info["stages"]:
        k_n = bed.contact.k_n * stage["stiffness_factor"]
        assert stage["kn_min"] == pytest.approx(k_n, rel=1e-12)
        assert stage["kn_max"] == pytest.approx(k_n, rel=1e-12)
        expected = previous * f_prev / stage["stiffness_factor"]
        assert stage["mean_overlap_m"] == pytest.approx(expected, rel=OVERLAP_RTOL)
        previous, f_prev = stage["mean_overlap_m"], stage["stiffness_factor"]


#: Moves grain 0 of a saved bed below its floor (a grain that escaped), inside YADE.
_DROP_GRAIN = """
import sys
from yade import O, utils
O.load(sys.argv[1])
g = [b for b in O.bodies if b is not None and isinstance(b.shape, utils.Sphere) and b.dynamic][0]
g.state.pos = (g.state.pos[0], 0.0, float(sys.argv[3]))
O.save(sys.argv[2])
"""


def test_a_grain_below_the_floor_is_erased_and_counted(tables, bed_cache, tmp_path):
    import subprocess

    from replication.dem.yade_env import find_yade

    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    bed = _stiff(tiers.run_specs(tables, "walking", "smoke")["small"].bed)
    soft = runner.build_bed(bed.parent, bed_cache, log=lambda m: None)
    n_soft = json.loads((soft.parent / "bed.json").read_text())["n_grains"]
    dropped = tmp_path / "dropped.yade.gz"
    script = tmp_path / "drop.py"
    script.write_text(_DROP_GRAIN)
    floor = -bed.depth_L * bed.L  # [m]
    subprocess.run([find_yade(log=lambda m: None), "-n", "-x", str(script), str(soft),
                    str(dropped), str(floor - 0.1 * bed.L)], check=True, capture_output=True)
    inp = tmp_path / "input.json"
    inp.write_text(json.dumps(bed.yade_input(parent_file=str(dropped))))
    out = tmp_path / "out"
    subprocess.run([find_yade(log=lambda m: None), "-n", "-j1", "-x",
                    str(engines.YADE.scripts / "stiffen_bed.py"), str(inp), str(out)],
                   check=True, capture_output=True)
    info = json.loads((out / "bed.json").read_text())
    assert info["escaped_grains"] == 1
    movers = sum(st["settle"]["movers_removed"] for st in info["stages"]) \
        + info["settle_final_undamped"]["movers_removed"]
    assert info["n_grains"] == n_soft - 1 - movers
    assert info["settled"] is True


#: Inside YADE: counts the missed contacts of a settled bed; makes one of its contacts potential
#: (``erase`` keeps a pair whose bounds overlap as a potential interaction: the one-step lag of a
#: new contact, not a miss); then adds a small grain inside a bed grain without a step, so that no
#: interaction exists for the pair: that one is a miss.
_MISS_ONE = """
import sys
sys.path.insert(0, sys.argv[2])
from yade import O, utils
import stiffen_bed
O.load(sys.argv[1])
before = stiffen_bed.missed_contacts()
i = [i for i in O.interactions if i.isReal and isinstance(O.bodies[i.id1].shape, utils.Sphere)
     and isinstance(O.bodies[i.id2].shape, utils.Sphere)][0]
O.interactions.erase(i.id1, i.id2)
potential = stiffen_bed.missed_contacts()
host = O.bodies[i.id1]
O.bodies.append(utils.sphere(host.state.pos, 0.1 * host.shape.radius))
print("MISSED", before, potential, stiffen_bed.missed_contacts())
"""


def test_missed_contacts_finds_an_overlap_without_a_contact(tables, bed_cache, tmp_path):
    import subprocess

    from replication.dem.yade_env import find_yade

    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    bed = tiers.run_specs(tables, "walking", "smoke")["small"].bed
    soft = runner.build_bed(bed, bed_cache, log=lambda m: None)
    script = tmp_path / "miss.py"
    script.write_text(_MISS_ONE)
    out = subprocess.run([find_yade(log=lambda m: None), "-n", "-x", str(script), str(soft),
                          str(engines.YADE.scripts)], check=True, capture_output=True, text=True).stdout
    line = [ln for ln in out.splitlines() if ln.startswith("MISSED")][0]
    assert line.split()[1:] == ["0", "0", "1"]
