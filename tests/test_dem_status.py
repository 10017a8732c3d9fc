"""``replication status``: how far each bed and run of a sweep has got, read from its folder.

Folders are made by hand here (a spec, a log line, a lock, a checkpoint, a result), so each
state's answer is known without running YADE.
"""
import dataclasses
import fcntl
import gzip
import json
import os

import numpy as np
import pytest

from replication import cli
from replication.dem import runner, tiers
from replication.tables import load_tables


@pytest.fixture
def scenes(tmp_path):
    runs = list(tiers.run_specs(load_tables(), "walking", "smoke").values())
    return runner.sweep_scenes(runs, tmp_path / "data")


def _run_scene(scenes, size="small"):
    return next(s for s in scenes if s.result == "result.npz" and s.name == f"walking {size}")


def _log(scene, **event):
    scene.prepare()
    with open(scene.folder / "log.jsonl", "a") as fh:
        fh.write(json.dumps(event) + "\n")


def test_sweep_lists_beds_before_their_runs(scenes):
    kinds = [s.result for s in scenes]
    assert kinds == ["bed.yade.gz", "bed.yade.gz", "result.npz", "result.npz"]
    assert all(runner.scene_status(s) == "not started" for s in scenes)


def test_a_stopped_run_says_how_far_it_got_and_whether_it_can_resume(scenes):
    run = _run_scene(scenes)
    _log(run, event="progress", iter=50, n_total=200, t_tilde=0.125, duration_t_tilde=0.5)
    status = runner.scene_status(run)
    assert status.startswith("stopped: 25% of 200 steps, t~ 0.12 of 0.5 (logged 0 min ago")
    (run.folder / "checkpoint.yade.gz").write_bytes(b"")
    assert ", a checkpoint to resume from" in runner.scene_status(run)


def test_a_running_scene_is_told_by_its_lock(scenes):
    bed = scenes[0]
    _log(bed, event="settle", damping=0.5, steps=3000)
    fd = os.open(bed.folder / ".lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        status = runner.scene_status(bed)
    finally:
        os.close(fd)
    budget = bed.yade_input["max_settle_steps"]
    assert status.startswith(f"running: settle phase (damping 0.5), step 3000 of at most "
                             f"{budget} per phase")
    assert runner.scene_status(bed).startswith("stopped:")


def test_a_rest_hold_says_how_many_checks_it_has_held(tmp_path):
    tables = load_tables()
    runs = list(tiers.run_specs(tables, "walking", "quick").values())  # beds held at rest
    hold = next(s for s in runner.sweep_scenes(runs, tmp_path / "data")
                if s.script == "rest_bed.py")
    _log(hold, event="hold", damping=0.0, steps=22000, held=22, need=71)
    assert ", 22 of 71 checks at rest in a row (logged" in runner.scene_status(hold)


def test_a_log_of_another_spec_is_not_progress(scenes):
    run = _run_scene(scenes)
    _log(run, event="progress", iter=50, n_total=200)
    (run.folder / "spec.json").write_text(json.dumps({"scene": "another", "code": "x"}))
    assert runner.scene_status(run) == "not started"


def test_done_and_an_accepted_unsettled_parent(scenes):
    run = _run_scene(scenes)
    run.prepare()
    np.savez(run.folder / "result.npz", meta_json=np.array(json.dumps({"ok": True})))
    assert runner.scene_status(run) == "done"
    bed = scenes[0]
    bed.prepare()
    with gzip.open(bed.folder / "bed.yade.gz", "wb") as fh:
        fh.write(b"a bed")
    (bed.folder / "bed.json").write_text(json.dumps({"spec": {}, "n_grains": 1, "settled": False}))
    # a bed used without a hold must have settled; the parent of a hold need not
    assert runner.scene_status(bed) == "not started"
    held_parent = dataclasses.replace(bed, unsettled_ok=True)
    assert runner.scene_status(held_parent) == "done, not settled (a hold's parent: accepted)"


def test_launch_status_runs_nothing(tmp_path, capsys):
    data = tmp_path / "data"
    assert cli.main(["status", "--tier", "smoke", "--modes", "walking",
                     "--data-dir", str(data)]) == 0
    out = capsys.readouterr().out
    assert out.count(": not started  [") == 4
    assert not list(data.rglob("*.npz")) and not list(data.rglob("*.gz"))
