"""Beds held at rest (``BedSpec.rest_hold``, ``yade_scripts/rest_bed.py``).

What the definition fixes: a held bed is the same bed as built, then run undamped at the run's
step; it is accepted only after the criterion of ``build_bed.py`` (largest grain speed below
0.01 sqrt(g 2 r_min), the tier's ``settle_speed_factor``) has held at every check for the hold
time, ``rest_hold`` sqrt(2 r_min / g); a bed that moves settles again with damping first.  A bed
without a hold keeps its hash, so its runs stay reusable.
"""
import dataclasses
import json
import math
import shutil
import subprocess

import pytest

from replication.dem import engines, rest_check, runner, tiers
from replication.dem.specs import SpecError
from replication.tables import load_tables

#: Hold of the smoke checks [sqrt(2 r_min / g)].
HOLD = 2.0

#: Inside YADE: lifts grain 0 of a saved bed to a height above the surface and saves it (a bed
#: that is not at rest: the grain falls and bounces when the scene runs).
_LIFT_GRAIN = """
import sys
from yade import O, utils
O.load(sys.argv[1])
g = [b for b in O.bodies if b is not None and isinstance(b.shape, utils.Sphere) and b.dynamic][0]
g.state.pos = (g.state.pos[0], 0.0, float(sys.argv[3]))
O.save(sys.argv[2])
"""


@pytest.fixture(scope="module")
def tables():
    return load_tables()


@pytest.fixture(scope="module")
def bed_cache(tmp_path_factory):
    """One data folder for this module's YADE tests: the smoke bed is settled once."""
    return tmp_path_factory.mktemp("dem_data")


def _held(bed, hold=HOLD):
    return dataclasses.replace(bed, rest_hold=hold)


def _needs_yade():
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")


def test_a_bed_without_a_hold_keeps_its_hash_and_a_held_bed_starts_from_it(tables):
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    assert "rest_hold" not in run.bed.to_json()
    held = dataclasses.replace(run, bed=_held(run.bed))
    assert held.bed.parent == run.bed and held.bed.hash != run.bed.hash
    assert (held.bed.builder, held.bed.scene_kind, held.scene_kind) == (
        "rest_bed.py", "rest_beds", "rest_runs")
    assert "yade_scripts/rest_bed.py" in runner.SCENE_CODE[held.scene_kind]
    assert "yade_scripts/rest_bed.py" not in runner.SCENE_CODE[run.scene_kind]
    inp = held.bed.yade_input(parent_file="soft.yade.gz")
    assert (inp["bed_file"], inp["hold"], inp["dt"]) == ("soft.yade.gz", HOLD, run.bed.contact.dt)
    assert inp["fixer_period"] == run.bed.engine.fixer_period  # the runs' dynamics
    with pytest.raises(SpecError, match="bed.rest_hold"):
        held.bed.yade_input()


def test_a_held_stiffened_bed_holds_the_stiffened_bed(tables):
    bed = tiers.run_specs(tables, "walking", "paper_yade")["small"].bed
    held = _held(bed)
    assert held.parent == bed and held.parent.parent == bed.parent
    assert held.scene_kind == "rest_stiff_beds"
    assert {"yade_scripts/stiffen_bed.py", "yade_scripts/rest_bed.py"} <= set(runner.SCENE_CODE["rest_stiff_runs"])


@pytest.mark.parametrize("hold", [0.0, -1.0, float("nan")])
def test_the_hold_must_be_a_positive_time(tables, hold):
    bed = tiers.run_specs(tables, "walking", "smoke")["small"].bed
    with pytest.raises(SpecError, match="bed.rest_hold"):
        _held(bed, hold)


def test_the_quick_tier_holds_the_beds_of_the_modes_that_name_it(tables):
    quick = tables.modelling.dem_tiers["quick"]
    for mode in tiers.MODES:
        chosen = quick.modes.get(mode, {}).get("rest_hold", quick.rest_hold)
        for run in tiers.run_specs(tables, mode, "quick").values():
            assert run.bed.rest_hold == chosen
    # a variant of a held mode (another seed or stiffness) is held too
    assert tiers.run_specs(tables, "walking", "quick", seed=2)["big"].bed.rest_hold \
        == quick.modes["walking"]["rest_hold"]


def test_a_held_smoke_bed_stays_at_rest_undamped(tables, bed_cache):
    _needs_yade()
    bed = _held(tiers.run_specs(tables, "walking", "smoke")["small"].bed)
    path = runner.build_bed(bed, bed_cache, log=lambda m: None)
    info = json.loads((path.parent / "bed.json").read_text())
    assert info["settled"] is True and info["holds"][-1] == {
        "damping": 0.0, "steps": info["holds"][-1]["steps"], "held": True}
    c = bed.contact
    hold_s = HOLD * math.sqrt(2 * c.r_min / bed.g)  # [s]
    assert info["hold_checks_undamped"] == math.ceil(hold_s / (c.dt * 1000))
    assert info["holds"][-1]["steps"] >= hold_s / c.dt
    # an independent undamped check of the held bed: every grain below the criterion
    v_tol = bed.settle_speed_factor * math.sqrt(bed.g * 2 * c.r_min)  # [m/s]
    result = rest_check.run(path.parent, checks=3)
    assert result["v_tol"] == pytest.approx(v_tol, rel=1e-12)
    assert all(ch["v_max"] < v_tol and ch["max_abs_y_m"] == 0.0 for ch in result["checks"])


def test_a_bed_that_moves_settles_again_before_it_is_held(tables, bed_cache, tmp_path):
    from replication.dem.yade_env import find_yade

    _needs_yade()
    bed = _held(tiers.run_specs(tables, "walking", "smoke")["small"].bed)
    soft = runner.build_bed(bed.parent, bed_cache, log=lambda m: None)
    lifted = tmp_path / "lifted.yade.gz"
    script = tmp_path / "lift.py"
    script.write_text(_LIFT_GRAIN)
    yade = find_yade(log=lambda m: None)
    subprocess.run([yade, "-n", "-x", str(script), str(soft), str(lifted), str(0.2 * bed.L)],
                   check=True, capture_output=True)
    inp = tmp_path / "input.json"
    inp.write_text(json.dumps(bed.yade_input(parent_file=str(lifted))))
    out = tmp_path / "out"
    subprocess.run([yade, "-n", "-j1", "-x", str(engines.YADE.scripts / "rest_bed.py"), str(inp),
                    str(out)], check=True, capture_output=True)
    info = json.loads((out / "bed.json").read_text())
    kinds = [(h["damping"], h["held"]) for h in info["holds"]]
    assert kinds[0] == (0.0, False)  # the falling grain fails the first undamped hold
    assert (0.5, True) in kinds and kinds[-1] == (0.0, True)
    assert info["settled"] is True
    assert info["max_speed_m_s"] < info["criterion"]["v_tol"]


def test_a_hold_that_is_not_a_positive_number_is_refused(tables, tmp_path):
    from replication.dem.yade_env import find_yade

    _needs_yade()
    inp = tmp_path / "input.json"
    inp.write_text(json.dumps({"hold": 0}))
    done = subprocess.run([find_yade(log=lambda m: None), "-n", "-x",
                           str(engines.YADE.scripts / "rest_bed.py"), str(inp), str(tmp_path / "out")],
                          capture_output=True, text=True)
    assert done.returncode != 0 and "hold = 0" in done.stdout + done.stderr
    assert not (tmp_path / "out").exists()


def _write_bed(folder, settled):
    folder.mkdir(parents=True)
    import gzip
    with gzip.open(folder / "bed.yade.gz", "wb") as fh:
        fh.write(b"a bed")
    (folder / "bed.json").write_text(json.dumps({"spec": {}, "n_grains": 1, "settled": settled}))
    return folder / "bed.yade.gz"


def test_an_unsettled_bed_is_refused_unless_a_hold_takes_it(tmp_path):
    path = _write_bed(tmp_path / "bed", settled=False)
    assert "did not settle" in runner.result_problem(path)
    assert runner.result_problem(path, unsettled_ok=True) is None
    assert runner.result_problem(_write_bed(tmp_path / "ok", settled=True)) is None


def test_only_the_parent_of_a_hold_may_be_unsettled(tables, tmp_path):
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    plain = runner.bed_scenes(run.bed, tmp_path)
    assert [s.unsettled_ok for s in plain] == [False]
    held = runner.bed_scenes(_held(run.bed), tmp_path)
    assert [s.unsettled_ok for s in held] == [True, False]
    assert held[0].folder == plain[0].folder


def test_a_bed_also_used_without_a_hold_must_settle(tables, tmp_path):
    from concurrent.futures import Future

    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    parent_for_hold = runner.bed_scenes(_held(run.bed), tmp_path)[0]
    parent_for_run = runner.bed_scenes(run.bed, tmp_path)[0]
    parent_for_hold.prepare()
    _write_bed(parent_for_hold.folder / "unsettled", settled=False)
    for name in ("bed.yade.gz", "bed.json"):
        (parent_for_hold.folder / "unsettled" / name).rename(parent_for_hold.folder / name)
    # alone, the hold's parent is reused as it is; beside a plain use it must be rebuilt
    assert runner.run_scenes([parent_for_hold], progress=False, log=lambda m: None) == [
        parent_for_hold.result_path]
    submitted = []

    class Refuse:
        def submit(self, fn, scene):
            submitted.append(scene)
            fut = Future()
            fut.set_exception(RuntimeError("not run in this test"))
            return fut

    with pytest.raises(runner.SceneFailed):
        runner.run_scenes([parent_for_hold, parent_for_run], executor=Refuse(), progress=False,
                          log=lambda m: None)
    assert [s.unsettled_ok for s in submitted] == [False]


def test_a_bed_its_builder_could_not_settle_is_settled_by_its_hold(tables, tmp_path):
    _needs_yade()
    bed = _held(tiers.run_specs(tables, "walking", "smoke")["small"].bed)
    parent, held = runner.bed_scenes(bed, tmp_path)
    # 1000 steps per settling phase: far too few, so build_bed.py writes the bed and exits 3
    parent = dataclasses.replace(parent, yade_input={**parent.yade_input,
                                                     "max_settle_steps": 1000})
    said = []
    runner.execute(parent, log=said.append)
    assert json.loads((parent.folder / "bed.json").read_text())["settled"] is False
    assert any("without meeting its settling criterion" in m for m in said)
    # the same bed for a run without a hold: discarded, rebuilt, refused
    strict = dataclasses.replace(parent, unsettled_ok=False)
    with pytest.raises(runner.SceneFailed, match=f"exited with {runner.NOT_SETTLED_EXIT}"):
        runner.execute(strict, log=lambda m: None)
    path = runner.execute(held, log=lambda m: None)
    info = json.loads((path.parent / "bed.json").read_text())
    kinds = [(h["damping"], h["held"]) for h in info["holds"]]
    assert kinds[0] == (0.0, False) and kinds[-1] == (0.0, True)
    assert info["settled"] is True
    v_tol = bed.settle_speed_factor * math.sqrt(bed.g * 2 * bed.contact.r_min)  # [m/s]
    result = rest_check.run(path.parent, checks=3)
    assert all(ch["v_max"] < v_tol for ch in result["checks"])
