"""Scale-out: a real Dask cluster, kill-and-resume, a truncated DEM result.

A ``dask.distributed.LocalCluster`` (scheduler and two worker processes on 127.0.0.1) runs two
smoke DEM runs on one bed and an RFT batch through the executor seam; the results must equal
those of the local executor.  YADE with one thread is bit-deterministic here (measured: the same
run twice gives identical ``result.npz`` arrays, wall times aside), so the DEM comparison is
exact.  A run killed with SIGKILL after a checkpoint resumes from it; see
``test_killed_run_resumes_from_its_checkpoint`` for what "matches" means there.  YADE runs take
10-40 s each on a free core (the module takes about 2-4 min on two shared cores).
"""
import dataclasses
import io
import json
import shutil
import signal

import numpy as np
import pytest
from yade_kill import kill_after_first_checkpoint

from replication.dem import runner, tiers
from replication.executor import make_executor, map_runs
from replication.tables import load_tables

#: What differs between two runs of one spec by design: the wall time (``scalars[7]``, and
#: ``wall_time_s`` and ``resumed`` in ``meta_json``).
WALL_SCALAR = 7
#: The iteration the scene stopped at (``scalars[6]``, ``iterations`` in ``meta_json``): the
#: scene stops itself with ``O.pause()`` from a PyRunner after its last sample, and YADE may
#: finish one more step before the loop halts, so two runs with every sample equal can stop one
#: iteration apart (seen on a loaded machine); it is compared to within one step.
STOP_SCALAR = 6


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _needs_yade():
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")


def _arrays(path):
    with np.load(path) as d:
        out = {k: d[k] for k in d.files if k != "meta_json"}
        meta = json.loads(str(d["meta_json"]))
    out["stopped_at"] = out["scalars"][STOP_SCALAR]
    out["scalars"] = np.delete(out["scalars"], [STOP_SCALAR, WALL_SCALAR])
    for k in ("wall_time_s", "resumed"):
        meta.pop(k)
    return out, meta


def _assert_same_run(a, b):
    """Every sample, snapshot and state of the two runs equal; their stop within one step."""
    (xa, ma), (xb, mb) = _arrays(a), _arrays(b)
    assert sorted(xa) == sorted(xb)
    assert abs(xa.pop("stopped_at") - xb.pop("stopped_at")) <= 1
    assert abs(ma.pop("iterations") - mb.pop("iterations")) <= 1
    for k in xa:
        np.testing.assert_array_equal(xa[k], xb[k], err_msg=k)
    assert ma == mb


@pytest.fixture(scope="module")
def tables():
    return load_tables()


@pytest.fixture(scope="module")
def two_runs(tables):
    """Walking small and trudging small at the smoke tier: one bed (same g, L, seed), two runs."""
    return [tiers.run_specs(tables, mode, "smoke")["small"] for mode in ("walking", "trudging")]


@pytest.fixture(scope="module")
def local(tmp_path_factory, two_runs, smoke_bed):
    """The two runs through the default local executor (two processes), on the session's
    smoke bed."""
    _needs_yade()
    data = smoke_bed(two_runs[0], tmp_path_factory.mktemp("local"))
    messages = []
    paths = runner.run_all(two_runs, data, log=messages.append, progress=False)
    return data, paths, messages


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as c:
        yield c


@pytest.mark.yade
def test_dask_cluster_runs_equal_local_runs(cluster, local, two_runs, tmp_path):
    data_local, local_paths, _ = local
    executor = make_executor(scheduler=cluster.scheduler_address)
    bars = _Terminal()
    messages = []
    try:
        executor.client.wait_for_workers(2)
        assert len(executor.client.scheduler_info()["workers"]) == 2
        paths = runner.run_all(two_runs, tmp_path, executor=executor, log=messages.append,
                               progress=True, progress_file=bars)
    finally:
        executor.shutdown()
    assert [p.relative_to(tmp_path) for p in paths] == \
        [p.relative_to(data_local) for p in local_paths]
    for a, b in zip(local_paths, paths, strict=True):
        _assert_same_run(a, b)
    # one bed, built once on a worker, before the runs that need it
    assert sum(m.startswith("computed bed") for m in messages) == 1
    # the host drew the sweep's bar and one per run from the workers' log.jsonl
    out = bars.getvalue()
    assert "sweep" in out
    for r in two_runs:
        assert f"{r.mode} {r.size}" in out


@pytest.mark.yade
def test_rft_batch_on_dask_equals_local(cluster, tables):
    from replication.runs.table1_rft import run_batch, table1_inputs

    runs = table1_inputs(tables)[:2]
    xi = [tables.modelling.rft_xi, 2 * tables.modelling.rft_xi]
    here = map_runs(None, run_batch, [runs, runs], xi)
    executor = make_executor(scheduler=cluster.scheduler_address)
    try:
        there = map_runs(executor, run_batch, [runs, runs], xi)
    finally:
        executor.shutdown()
    for a, b in zip(here, there, strict=True):
        assert sorted(a.data_vars) == sorted(b.data_vars)
        for name in a.data_vars:
            np.testing.assert_array_equal(a[name].values, b[name].values, err_msg=name)
    assert not np.array_equal(here[0]["P_mean"].values, here[1]["P_mean"].values)


@pytest.mark.yade
def test_local_executor_reuses_then_recomputes_a_truncated_result(local, two_runs):
    data, paths, first = local
    assert sum(m.startswith("computed") for m in first) == 2  # two runs on the session's bed
    assert any(m.startswith("reused bed") for m in first)
    messages = []
    assert runner.run_all(two_runs, data, log=messages.append, progress=False) == paths
    assert sum(m.startswith("reused") for m in messages) == 3  # the bed (listed twice), two runs
    assert not any(m.startswith("comput") for m in messages)
    keep = paths[0].with_name("kept.npz")
    shutil.copy(paths[0], keep)
    raw = paths[0].read_bytes()
    paths[0].write_bytes(raw[: len(raw) * 2 // 3])
    messages = []
    assert runner.run_all(two_runs, data, log=messages.append, progress=False) == paths
    assert [m.split(":")[0] for m in messages if m.startswith("computed")] == \
        [f"computed {two_runs[0].mode} {two_runs[0].size}"]
    _assert_same_run(keep, paths[0])  # recomputed from scratch, bit for bit


#: Resume tolerance (see the test's docstring): the difference of a run's steady means between
#: its resumed and its uninterrupted version, as a fraction of the seed-to-seed spread.
RESUME_TOL_SEED_SIGMAS = 3.0


@pytest.mark.yade
def test_killed_run_resumes_from_its_checkpoint(tables, tmp_path, smoke_bed):
    """SIGKILL a smoke run after it checkpointed, relaunch it, compare with an uninterrupted run.

    The run: walking small at the smoke tier, 2.0 t_tilde long (four times the tier's, so that
    it outlasts a 2 s checkpoint interval), about 15 s of wall time.

    What must hold exactly: the sampling clock (``series_t``, the same samples), the imposed
    omega, and every sample taken up to the checkpoint (restored from ``checkpoint.npz``).

    What cannot: YADE with one thread is bit-deterministic run to run, and a resume from a
    given checkpoint is too (two runs killed after the same checkpoint gave identical results),
    but a resumed run is not bit-identical to the uninterrupted one (measured 2026-12-13 on this
    machine, YADE 2023.02a: the first sample after the resume already differs, hub x by 3e-6
    relative, torque by 6e-4, and the difference then grows as a granular flow amplifies any
    perturbation).  So after the resume the run is another realization of the same flow, and
    its means may differ from the uninterrupted run's by up to what two realizations differ by.
    The tolerance: the run means of x, z, T_y, P and V_mean must agree within
    ``RESUME_TOL_SEED_SIGMAS`` = 3 times the seed-to-seed standard deviation of those means
    (``SEED_SIGMA``, measured over the beds of seeds 1-5 with this spec).  Measured at three
    kill points (resumed at step 3840, twice, and 11520 of 26240): resumed minus uninterrupted
    was 0.58 sigma at most (T_y and P), 0.41 (V_mean), 0.08 (x, z).
    """
    _needs_yade()
    run = tiers.run_specs(tables, "walking", "smoke")["small"]
    run = dataclasses.replace(run, duration_t_tilde=2.0, snapshot_t_tilde=(1.0, 2.0))
    ref_dir, kill_dir = tmp_path / "reference", tmp_path / "killed"
    ref_scene = runner.wheel_scene(run, ref_dir, checkpoint_wall_s=1e9)
    smoke_bed(run, ref_dir)
    smoke_bed(run, kill_dir)  # the same bed
    reference = runner.execute(ref_scene, log=lambda m: None)

    scene = runner.wheel_scene(run, kill_dir, checkpoint_wall_s=2.0)
    folder = scene.folder
    assert kill_after_first_checkpoint(scene) == -signal.SIGKILL
    assert not scene.result_path.exists()

    messages = []
    (resumed,) = runner.run_all([run], kill_dir, checkpoint_wall_s=2.0, log=messages.append,
                                progress=False)
    assert any(m.startswith("computed walking small") for m in messages)
    starts = [json.loads(line) for line in (folder / "log.jsonl").read_text().splitlines()
              if '"start"' in line]
    assert starts and starts[-1]["resumed"] is True
    with np.load(resumed) as d:
        assert json.loads(str(d["meta_json"]))["resumed"] is True
    (a, _), (b, _) = _arrays(reference), _arrays(resumed)
    np.testing.assert_array_equal(a["series_t"], b["series_t"])
    np.testing.assert_array_equal(a["series_omega_y"], b["series_omega_y"])
    # samples at steps 0, k, 2k, ... up to the checkpointed step, where the resumed run starts
    n_before = starts[-1]["iter"] // starts[-1]["sample_every"] + 1
    assert 1 < n_before < len(a["series_t"])
    for k in ("series_x", "series_z", "series_T_y", "series_P", "series_V_mean"):
        np.testing.assert_array_equal(a[k][:n_before], b[k][:n_before], err_msg=k)
        assert len(a[k]) == len(b[k])
    for k, sigma in SEED_SIGMA.items():
        diff = abs(a[k].mean() - b[k].mean())
        assert diff <= RESUME_TOL_SEED_SIGMAS * sigma, (k, diff, sigma)


#: Seed-to-seed standard deviation of the mean over the run of each series, walking small at
#: the smoke tier, 2.0 t_tilde, beds of seeds 1-5 (measured 2026-12-13, see
#: ``test_killed_run_resumes_from_its_checkpoint``) [m, m, N m, W, m/s].
SEED_SIGMA = {"series_x": 1.5e-4, "series_z": 1.3e-4, "series_T_y": 2.1e-8, "series_P": 1.3e-7,
              "series_V_mean": 3.6e-3}


@pytest.mark.parametrize("argv, field", [
    (["--scheduler", "my-cluster"], "scheduler: 'my-cluster' is not an address"),
    (["--workers", "0"], "workers: must be a whole number from 1 to the"),
])
def test_bad_executor_options_stop_with_one_clear_line(argv, field, tmp_path, capsys):
    from replication.cli import main

    status = main(["figure", "4", "--data-dir", str(tmp_path), "--fig-dir", str(tmp_path), *argv])
    assert status == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {err[0][7:]}"] and field in err[0]


def test_launch_passes_the_scheduler_through(monkeypatch, tmp_path):
    """``replication launch --scheduler`` hands the address to the seam and the seam's
    executor to ``run_all``."""
    from replication import cli, executor

    seen = {}

    class Stop(Exception):
        pass

    class FakeExecutor:
        def shutdown(self, *a, **k):
            seen["shutdown"] = True

    def fake_make_executor(workers=None, scheduler=None):
        seen["scheduler"] = scheduler
        return FakeExecutor()

    def fake_run_all(runs, data_dir, **kw):
        seen["executor"] = kw["executor"]
        raise Stop

    monkeypatch.setattr(executor, "make_executor", fake_make_executor)
    monkeypatch.setattr(runner, "run_all", fake_run_all)
    with pytest.raises(Stop):
        cli.main(["launch", "--tier", "smoke", "--modes", "walking", "--data-dir", str(tmp_path),
                     "--scheduler", "tcp://10.1.2.3:8786"])
    assert seen["scheduler"] == "tcp://10.1.2.3:8786"
    assert isinstance(seen["executor"], FakeExecutor) and seen["shutdown"]
