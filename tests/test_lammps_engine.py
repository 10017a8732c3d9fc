"""The LAMMPS engine: its binary collisions against the analytic restitution, and its smoke
scene through the same runner, specs and result schema as YADE's.

Analytic (linear spring-dashpot, never clipped; ``../shared/reference/dem.md``):
w0^2 = k_n / m_eff, t_c = pi / sqrt(w0^2 - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2).
"""
import dataclasses
import json
import math
import shutil

import numpy as np
import pytest

from replication.dem import collision_check, runner, tiers
from replication.dem.assemble import load_result
from replication.dem.specs import EngineOptions
from replication.tables import load_tables

pytestmark = pytest.mark.lammps
RHO, KN, GN = 2500.0, 16411.0, 184835.0  # kg/m^3, N/m, 1/s (the paper)
#: dem.md's table of the analytic restitution of the five pairs.
TABLE = {"r_min-r_min": 0.507, "r_max-r_max": 0.266, "r_min-r_max": 0.425, "r_min-bar": 0.377,
         "r_max-bar": 0.135}


def test_lammps_collisions_at_the_paper_tier_step_are_within_2_percent(lammps):
    """Every pair at three contact-start phases, at the paper tier's own step and contacts."""
    rows = collision_check.ladder("paper", [tiers.tier_of(load_tables(), "paper").dt_factor])
    assert len(rows) == len(collision_check.PAIRS) * len(collision_check.GAP_FRACTIONS)
    for r in rows:
        assert r["e_analytic"] == pytest.approx(TABLE[r["name"]], abs=1e-3)
        assert r["e_measured"] == pytest.approx(r["e_analytic"], rel=0.02), r
        assert r["t_contact_measured_s"] == pytest.approx(r["t_contact_analytic_s"], rel=0.02)


def test_a_step_beyond_the_ladders_choice_fails_the_check(lammps):
    """The check can fail: at twice the largest passing step some pair is off by more."""
    rows = collision_check.ladder("paper", [0.05])
    assert collision_check.largest_passing(rows) is None


@pytest.fixture(scope="module")
def smoke_lammps_pair(lammps, tmp_path_factory):
    """The smoke walking pair, moved to LAMMPS, run through the runner (beds included)."""
    tables = load_tables()
    version = lammps[1]
    runs = {}
    for size, r in tiers.run_specs(tables, "walking", "smoke").items():
        bed = dataclasses.replace(r.bed, engine=EngineOptions(name="lammps", version=version),
                                  rest_hold=1.0)
        runs[size] = dataclasses.replace(r, bed=bed, frame_interval_t_tilde=0.25)
    data = tmp_path_factory.mktemp("lammps_data")
    paths = runner.run_all(list(runs.values()), data, workers=2, progress=False,
                           log=lambda m: None, checkpoint_wall_s=1.0)
    return runs, dict(zip(runs, paths, strict=True)), data


def test_lammps_smoke_runs_keep_the_result_contract(smoke_lammps_pair):
    runs, paths, _ = smoke_lammps_pair
    for size, path in paths.items():
        run = runs[size]
        res = load_result(path)
        every = round(run.sample_interval_t_tilde * run.t_scale / run.bed.contact.dt)
        n = math.ceil(math.ceil(run.duration_t_tilde * run.t_scale / run.bed.contact.dt) / every)
        assert len(res["t"]) == n  # one sample per whole interval, the last at the end
        assert np.allclose(np.diff(res["t"]), every * run.bed.contact.dt)
        assert np.all(np.isfinite(res["P"])) and np.all(np.isfinite(res["x"]))
        # omega is imposed exactly (fix rigid, torque off): read back from the bar's spheres
        assert np.allclose(res["omega_y"], run.omega, rtol=1e-6)
        assert np.allclose(res["angle"], run.omega * res["t"], rtol=1e-6)
        assert res["P"] == pytest.approx(-run.omega * res["T_y"])
        meta = res["meta"]
        assert meta["engine"] == "lammps" and meta["stop_reason"] == "duration"
        assert sorted(res["snaps"]) == sorted(f"{t:g}" for t in run.snapshot_t_tilde)
        with np.load(path.parent / "frames.npz") as fr:
            assert len(fr["t"]) >= run.duration_t_tilde / run.frame_interval_t_tilde
            assert fr["grains"].dtype == np.float32


def test_lammps_bed_is_engine_neutral_and_held_at_rest(smoke_lammps_pair):
    runs, _, data = smoke_lammps_pair
    bed = runner.bed_scene(runs["small"].bed, data)
    with np.load(bed.result_path) as d:
        meta = json.loads(str(d["meta_json"]))
        assert {"x", "z", "r", "vx", "vz", "spin"} <= set(d.files)
        # inside its walls: no grain through the floor (a resting overlap is a few % of r at
        # the smoke tier's soft contacts), none beyond the cut at z = 0
        assert np.all(d["z"] - d["r"] >= meta["walls"]["floor"] - 0.05 * d["r"])
        assert np.all(d["z"] <= d["r"].max())
        assert np.all((d["x"] > meta["walls"]["rear"]) & (d["x"] < meta["walls"]["front"]))
    info = json.loads((bed.result_path.parent / "bed.json").read_text())
    assert info["settled"] and info["hold"]["attempts"][-1]["held"] >= 1


def test_lammps_run_is_reused_and_a_result_of_another_release_is_refused(smoke_lammps_pair):
    runs, paths, data = smoke_lammps_pair
    logs = []
    again = runner.run_all(list(runs.values()), data, progress=False, log=logs.append)
    assert [str(p) for p in again] == [str(p) for p in paths.values()]
    assert all(m.startswith("reused") for m in logs)
    other = dataclasses.replace(runs["small"], bed=dataclasses.replace(
        runs["small"].bed, engine=EngineOptions(name="lammps", version="19990101")))
    with pytest.raises(runner.SceneFailed, match="engine.version"):
        runner.run_all([other], data, workers=1, progress=False, log=lambda m: None)


@pytest.mark.yade
def test_yade_on_the_lammps_bed_starts_from_the_same_state(smoke_lammps_pair):
    """A YADE run on the LAMMPS bed read from its bed.npz places its bar where LAMMPS did: the
    same grains under it, so the same hub height to the last digit."""

    if shutil.which("yade") is None:
        pytest.skip("yade not installed")
    runs, paths, data = smoke_lammps_pair
    lam = runs["small"]
    yade_bed = dataclasses.replace(lam.bed, engine=EngineOptions(), imported_from=lam.bed.engine)
    yade_run = dataclasses.replace(lam, bed=yade_bed, frame_interval_t_tilde=None)
    assert yade_run.scene_kind == "imported_runs" and yade_bed.parent == lam.bed
    logs = []
    (path,) = runner.run_all([yade_run], data, workers=1, progress=False, log=logs.append)
    assert any(m.startswith("reused bed") and "(lammps)" in m for m in logs)  # not rebuilt
    y, lm = load_result(path), load_result(paths["small"])
    assert y["meta"]["z0"] == pytest.approx(lm["meta"]["z0"], rel=1e-12)
    assert y["meta"]["n_grains_end"] + y["meta"]["removed_grains"] == \
        lm["meta"]["n_grains_end"] + lm["meta"]["removed_grains"]
    assert np.all(np.isfinite(y["P"]))


def test_cross_engine_figure_names_the_producers_datasets():
    from replication.figures import cross_engine as fig
    from replication.runs import dem_cross_engine as runs

    assert tuple(runs.DATASETS) == fig.DATASETS
    assert runs.QUANTITIES == fig.QUANTITIES


def test_an_imported_bed_is_judged_by_its_parent(tmp_path):
    """A YADE bed read from a LAMMPS bed copies the file's own verdict; the runner judges the
    LAMMPS bed (its hold), so the imported scene is never refused on the copied verdict."""
    tables = load_tables()
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    lam = EngineOptions(name="lammps", version="20210929")
    imported = dataclasses.replace(run.bed, rest_hold=1.0, imported_from=lam)
    parent, scene = runner.bed_scenes(imported, tmp_path)
    assert scene.unsettled_ok and scene.engine == "yade"
    assert not parent.unsettled_ok and parent.engine == "lammps"


#: [-] difference allowed between runs whose checkpoints fall on other steps, relative to the
#: series' largest magnitude: each checkpoint re-initialises LAMMPS, and the flow amplifies the
#: round-off that leaves (up to 5e-10 of the torque's scale has been seen within ten smoke
#: samples on a loaded machine).  A restore misplaced by one sample differs by that sample's
#: change, which the test checks is larger.
ROUND_OFF = 1e-6


def _same_to_round_off(actual, desired, name: str) -> None:
    """``actual`` equals ``desired`` within ``ROUND_OFF`` of the largest ``|desired|``, and a
    one-sample shift of ``desired`` would not."""
    scale = float(np.max(np.abs(desired)))
    np.testing.assert_allclose(actual, desired, rtol=0, atol=ROUND_OFF * scale, err_msg=name)
    shift = np.max(np.abs(np.diff(desired))) if len(desired) > 1 else 0.0
    assert shift > ROUND_OFF * scale, f"{name}: a one-sample shift would pass"


#: [s] wall time between two checkpoints of the runs this test kills: short against the smoke
#: run's whole wall time, so the first checkpoint exists before the run ends.
KILL_CHECKPOINT_WALL_S = 0.05


def _whole_checkpoint(folder) -> bool:
    """``folder`` holds a finished checkpoint and no replacement of it is under way."""
    ckpt = folder / "checkpoint"
    return ((ckpt / "samples.npz").exists() and (ckpt / "wheel.json").exists()
            and not (folder / "checkpoint.new").exists()
            and not (folder / "checkpoint.old").exists())


def _kill_after_checkpoint(scene, at_step: int):
    """Start ``scene``, SIGKILL it once ``checkpoint/`` holds a whole checkpoint of step
    ``at_step`` or later; the exit code.

    The scene checkpoints every ``KILL_CHECKPOINT_WALL_S``, so that checkpoints come many times
    in the smoke run even on a fast machine.  The run is frozen (SIGSTOP) before
    the folder is judged, so it cannot start the next replacement between the look and the
    kill; a replacement caught half-way is let run on (SIGCONT) and looked at again.
    """
    import os
    import signal
    import subprocess
    import time

    scene.prepare()
    exe = scene.find_engine(lambda m: None)
    with open(scene.folder / "first_attempt.txt", "w") as out:
        proc = subprocess.Popen(scene.command(exe), cwd=scene.folder, stdout=out,
                                stderr=subprocess.STDOUT, start_new_session=True)
        try:
            while True:
                if (scene.folder / "checkpoint").exists():
                    os.killpg(proc.pid, signal.SIGSTOP)
                    if (_whole_checkpoint(scene.folder) and json.loads(
                            (scene.folder / "checkpoint" / "wheel.json").read_text())["step"]
                            >= at_step):
                        break
                    os.killpg(proc.pid, signal.SIGCONT)
                if proc.poll() is not None:
                    pytest.fail(f"the run ended (exit {proc.returncode}) before a checkpoint "
                                f"at step {at_step} or later")
                time.sleep(0.01)
            os.killpg(proc.pid, signal.SIGKILL)
        finally:
            proc.wait()
    return proc.returncode


def _copy_bed(run, data, folder) -> None:
    """Put the settled bed of ``run`` from the data folder ``data`` into ``folder``'s cache,
    so that a run there starts from the same bed without building it again."""
    shutil.copytree(runner.bed_scene(run.bed, data).folder,
                    runner.bed_scene(run.bed, folder).folder)


def test_a_killed_lammps_run_resumes_and_a_torn_checkpoint_restarts(smoke_lammps_pair, tmp_path):
    """SIGKILL the smoke walking run after a checkpoint half-way through it, twice.

    First, as if the kill had come between the two renames that replace a checkpoint (the old
    folder set aside, a half-written new one): the relaunch resumes from the old one, keeps the
    sampling clock, the frame clock and every sample taken before the checkpoint (the
    uninterrupted run is the reference; after the resume LAMMPS rebuilds its neighbour lists,
    so later samples are another realization of the flow).  Second, with a checkpoint file
    stamped with another step: the relaunch says so and starts from zero, and one rank from the
    same bed gives the reference's series.

    Both to round-off (``ROUND_OFF``), not to the bit: writing a checkpoint re-initialises
    LAMMPS (``write_restart``'s system init), and the runs checkpoint on wall-clock schedules,
    so on a loaded machine their checkpoints fall on other steps and their series part in the
    last digits, the more the later the sample.  A torn or misplaced restore shifts samples by
    a sample's change, far more.
    """
    import signal

    runs, paths, data = smoke_lammps_pair
    run = runs["small"]
    reference = load_result(paths["small"])
    halfway = reference["meta"]["iterations"] // 2
    with np.load(paths["small"].parent / "frames.npz") as fr:
        ref_frames = fr["t"]
    _copy_bed(run, data, tmp_path)

    scene = runner.wheel_scene(run, tmp_path, checkpoint_wall_s=KILL_CHECKPOINT_WALL_S)
    ckpt = scene.folder / "checkpoint"
    assert _kill_after_checkpoint(scene, halfway) == -signal.SIGKILL
    ckpt.rename(scene.folder / "checkpoint.old")
    (scene.folder / "checkpoint.new").mkdir()
    (scene.folder / "checkpoint.new" / "samples.npz").write_bytes(b"half")
    logs = []
    (resumed_path,) = runner.run_all([run], tmp_path, checkpoint_wall_s=0.5, progress=False,
                                     log=logs.append)
    starts = [json.loads(line) for line in (scene.folder / "log.jsonl").read_text().splitlines()
              if '"start"' in line]
    assert starts[-1]["resumed"] is True and starts[-1]["iter"] > 0
    resumed = load_result(resumed_path)
    assert resumed["meta"]["resumed"] is True
    np.testing.assert_array_equal(resumed["t"], reference["t"])
    n_before = starts[-1]["iter"] // starts[-1]["sample_every"]
    assert 1 <= n_before < len(reference["t"])
    for k in ("x", "z", "T_y", "P", "V_mean", "angle"):
        _same_to_round_off(resumed[k][:n_before], reference[k][:n_before], k)
    with np.load(resumed_path.parent / "frames.npz") as fr:
        np.testing.assert_array_equal(fr["t"], ref_frames)
    assert not any((scene.folder / f).exists() for f in runner.CHECKPOINTS)

    resumed_path.unlink()
    assert _kill_after_checkpoint(scene, halfway) == -signal.SIGKILL
    info = json.loads((ckpt / "wheel.json").read_text())
    (ckpt / "wheel.json").write_text(json.dumps({**info, "step": info["step"] + 1}))
    logs = []
    (again,) = runner.run_all([run], tmp_path, checkpoint_wall_s=1e9, progress=False,
                              log=logs.append)
    assert any("checkpoint files disagree" in m for m in logs)
    restarted = load_result(again)
    assert restarted["meta"]["resumed"] is False
    for k in ("t", "x", "z", "T_y", "P"):
        _same_to_round_off(restarted[k], reference[k], k)


def test_a_segment_fed_ahead_of_the_bar_lands_at_rest(smoke_lammps_pair, tmp_path):
    """The window feeds a copy of the bed's first segment ahead of the front wall as soon as
    the bar moves (2 L ahead of a bar started 1 L into a 3 L bed).  A block copied whole and
    at rest lands without a contact force beyond its weight, so no grain is thrown: a grain
    struck by the bar's tip rises at most (omega L / 2)^2 / (2 g), about 0.01 L in the smoke
    pair, against the 0.5 L bound here.  A grain straddling the moved front wall would
    overlap it by up to its radius and fly off."""
    from replication.dem.specs import BedWindow

    runs, _, data = smoke_lammps_pair
    run = dataclasses.replace(runs["small"], window=BedWindow(behind_L=1.0, ahead_L=2.0,
                                                              segment_L=0.5))
    _copy_bed(run, data, tmp_path)
    (path,) = runner.run_all([run], tmp_path, progress=False, log=lambda m: None)
    res = load_result(path)
    L = run.bed.L
    with np.load(path.parent / "frames.npz") as fr:
        grains = fr["grains"]
    counts = np.isfinite(grains[:, 0, :]).sum(axis=1)
    assert counts.max() > counts[0]  # a segment was fed
    assert res["meta"]["removed_grains"] == 0
    assert np.nanmax(grains[:, 1, :]) / L < 0.5


def test_the_movie_shows_both_tests_at_common_t_in_units_of_L(smoke_lammps_pair, tmp_path):
    """Frames of both runs at the same t~ (to a sample interval: a frame is taken at the first
    sample past each multiple of the frame interval), grains in units of L about the hub, and a
    GIF with one image per drawn frame."""
    from PIL import Image

    from replication.figures import movie

    runs, _, data = smoke_lammps_pair
    frames = {s: movie.load_frames(r, data, "smoke") for s, r in runs.items()}
    n = min(len(f["t_tilde"]) for f in frames.values())
    assert n >= runs["small"].duration_t_tilde / runs["small"].frame_interval_t_tilde
    dt = runs["small"].sample_interval_t_tilde
    assert np.all(np.abs(frames["small"]["t_tilde"][:n] - frames["big"]["t_tilde"][:n]) <= dt)
    for size, run in runs.items():
        gx, gz, gd = frames[size]["grains"][0]
        bx, bz = frames[size]["bar"][0]
        # the bar horizontal at t = 0: n touching spheres span L - d, centred on the hub
        assert abs(bx.mean()) < 1e-6
        assert np.ptp(bx) == pytest.approx(1 - run.sphere_diameter / run.bed.L, rel=1e-3)
        assert np.all(gz <= 0.5 * gd.max() + 1e-9) and np.all(gd > 0)  # the bed's top: z = 0
    out = movie.render(frames, runs, tmp_path / "movie_walking", "walking")
    with Image.open(out[0]) as gif:
        assert gif.n_frames == math.ceil(n / movie.STRIDE)


def test_a_tier_without_frames_says_which_field_records_them(tmp_path):
    from replication.figures import movie

    run = tiers.run_specs(load_tables(), "walking", "quick")["small"]
    with pytest.raises(movie.FramesMissing, match="frame_interval_t_tilde"):
        movie.load_frames(run, tmp_path, "quick")


def _rerun(run, data, folder, checkpoint_wall_s: float) -> dict:
    """The smoke run ``run`` again in ``folder`` on the same bed, checkpointed every
    ``checkpoint_wall_s`` wall seconds."""
    _copy_bed(run, data, folder)
    (path,) = runner.run_all([run], folder, checkpoint_wall_s=checkpoint_wall_s,
                             progress=False, log=lambda m: None)
    return load_result(path)


SERIES = ("x", "z", "angle", "T_y", "P", "V_mean")


def test_an_uncheckpointed_lammps_run_repeats_to_the_bit(smoke_lammps_pair, tmp_path):
    """One rank, one bed, no checkpoint: LAMMPS's arithmetic is deterministic, so two runs of
    one spec give the same series to the bit (the control of the test below)."""
    runs, _, data = smoke_lammps_pair
    first = _rerun(runs["small"], data, tmp_path / "first", 1e9)
    second = _rerun(runs["small"], data, tmp_path / "second", 1e9)
    for k in SERIES:
        np.testing.assert_array_equal(first[k], second[k], err_msg=k)


@pytest.mark.xfail(strict=True, raises=AssertionError, reason="a checkpoint is written by the write_restart command, "
                   "which re-initialises LAMMPS and re-exchanges the atoms (its system init), "
                   "so the force sums' order changes at that step and the series part at "
                   "round-off (docs/known_problems.md); checkpoints at steps fixed in advance "
                   "by LAMMPS's in-run restart output would not")
def test_a_checkpoint_leaves_a_lammps_run_unchanged(smoke_lammps_pair, tmp_path):
    runs, _, data = smoke_lammps_pair
    plain = _rerun(runs["small"], data, tmp_path / "plain", 1e9)
    checkpointed = _rerun(runs["small"], data, tmp_path / "checkpointed",
                          KILL_CHECKPOINT_WALL_S)
    for k in SERIES:
        np.testing.assert_array_equal(plain[k], checkpointed[k], err_msg=k)
