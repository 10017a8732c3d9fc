"""The DEM cache by content, with a stand-in for YADE.

A small executable plays ``yade -n -j1 -x SCRIPT INPUT.json OUT_DIR``: it prints JSON progress
lines, writes ``result.npz`` (holding a value of its input, so a result can be traced to its
spec) and counts its launches, so the tests see exactly when a scene is recomputed.  The scenes
go through ``runner.run_scenes`` on a thread pool (an executor of the seam, and one that sees
the monkeypatched ``engines.yade.find_yade``).  Real YADE runs are reused, recomputed and compared in
``tests/test_scaleout.py``.
"""
import gzip
import io
import json
import os
import stat
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

from replication.datasets import spec_hash
from replication.dem import progress, runner
from replication.dem.engines import yade as yade_engine

FAKE_YADE = """#!{python}
import json, os, sys
import numpy as np
script, inp, out = sys.argv[-3:]
spec = json.load(open(inp))
with open(os.path.join(out, "launches"), "a") as fh:
    fh.write("1\\n")
for i in range(3):
    print(json.dumps({{"event": "progress", "iter": i + 1, "n_total": 3}}), flush=True)
if spec.get("fail"):
    sys.exit(5)
if os.path.exists(os.path.join(out, "checkpoint.npz")):  # as bar_wheel.py on a torn checkpoint
    print("RuntimeError: checkpoint mismatch: npz at iteration 640, scene at 320", flush=True)
    sys.exit(1)
tmp = os.path.join(out, "result.tmp.npz")
np.savez(tmp, value=np.array(spec["value"]), meta_json=np.array(json.dumps({{"ok": True}})))
os.replace(tmp, os.path.join(out, "result.npz"))
print(json.dumps({{"event": "done"}}), flush=True)
"""


@pytest.fixture
def fake_yade(tmp_path, monkeypatch):
    exe = tmp_path / "fake_yade"
    exe.write_text(FAKE_YADE.format(python=sys.executable))
    exe.chmod(exe.stat().st_mode | stat.S_IXUSR)
    monkeypatch.setattr(yade_engine, "find_yade", lambda log=None: str(exe))
    return exe


def scene(data: Path, value: float, **kw) -> runner.Scene:
    spec = {"value": value}
    folder = data / "cache" / "dem" / "runs" / spec_hash(spec)[:16]
    return runner.Scene("bar_wheel.py", spec, {"value": value, **kw.pop("extra", {})}, folder,
                        "result.npz", name=f"fake {value}", **kw)


def launches(s: runner.Scene) -> int:
    try:
        return len((Path(s.folder) / "launches").read_text().split())
    except FileNotFoundError:
        return 0


def run(scenes, messages):
    with ThreadPoolExecutor(2) as pool:
        return runner.run_scenes(scenes, executor=pool, log=messages.append, progress=False)


def value_of(path: Path) -> float:
    with np.load(path) as d:
        return float(d["value"])


def test_reused_when_current(fake_yade, tmp_path):
    s = scene(tmp_path / "data", 1.0)
    messages = []
    assert run([s], messages) == [s.result_path]
    assert launches(s) == 1
    assert any(m.startswith("computed fake 1.0") for m in messages)
    messages.clear()
    assert run([s], messages) == [s.result_path]
    assert launches(s) == 1  # not launched again
    assert messages == [f"reused fake 1.0: {s.result_path}"]


def test_force_recomputes(fake_yade, tmp_path):
    s = scene(tmp_path / "data", 1.0)
    run([s], [])
    messages = []
    forced = scene(tmp_path / "data", 1.0, force=True)
    run([forced], messages)
    assert launches(s) == 2
    assert not any(m.startswith("reused") for m in messages)


def test_changed_spec_never_reuses(fake_yade, tmp_path):
    data = tmp_path / "data"
    old, new = scene(data, 1.0), scene(data, 2.0)
    run([old], [])
    messages = []
    (path,) = run([new], messages)
    assert path != old.result_path
    assert launches(new) == 1
    assert value_of(path) == 2.0
    assert not any(m.startswith("reused") for m in messages)


def test_other_spec_in_the_same_folder_is_recomputed(fake_yade, tmp_path):
    """A folder whose ``spec.json`` is another spec's (say a hash-prefix collision) is not
    reused, and its checkpoint is not resumed."""
    s = scene(tmp_path / "data", 1.0)
    run([s], [])
    impostor = runner.Scene(s.script, {"value": 3.0}, {"value": 3.0}, s.folder, s.result,
                            name="fake 3.0")
    (Path(s.folder) / "checkpoint.npz").write_bytes(b"stale")
    messages = []
    (path,) = run([impostor], messages)
    assert value_of(path) == 3.0
    assert not (Path(s.folder) / "checkpoint.npz").exists()
    assert any("left by another spec" in m for m in messages)


@pytest.mark.parametrize("damage", ["truncate", "flip_byte", "empty"])
def test_damaged_result_is_recomputed_not_read(fake_yade, tmp_path, damage):
    s = scene(tmp_path / "data", 1.0)
    run([s], [])
    raw = s.result_path.read_bytes()
    if damage == "truncate":
        s.result_path.write_bytes(raw[: len(raw) // 2])
    elif damage == "flip_byte":  # inside the first array's data: only its CRC-32 sees it
        i = raw.index(b"\x93NUMPY") + 130
        s.result_path.write_bytes(raw[:i] + bytes([raw[i] ^ 0xFF]) + raw[i + 1:])
    else:
        s.result_path.write_bytes(b"")
    assert runner.result_problem(s.result_path) is not None
    messages = []
    (path,) = run([s], messages)
    assert launches(s) == 2
    assert any(m.startswith(f"discarding {s.result_path}") for m in messages)
    assert runner.result_problem(path) is None
    assert value_of(path) == 1.0


def test_failed_scene_skips_what_needs_it_and_names_it(fake_yade, tmp_path):
    data = tmp_path / "data"
    bad = scene(data, 1.0, extra={"fail": True})
    child = scene(data, 2.0, needs=(bad.folder,))
    other = scene(data, 3.0)
    with pytest.raises(runner.SceneFailed) as info:
        run([bad, child, other], [])
    text = str(info.value)
    assert "fake 1.0: yade exited with 5" in text
    assert "fake 2.0: not run" in text
    assert launches(child) == 0
    assert value_of(other.result_path) == 3.0  # the independent scene still ran


def test_needs_run_first(fake_yade, tmp_path):
    data = tmp_path / "data"
    bed = scene(data, 1.0)
    runs = [scene(data, v, needs=(bed.folder,)) for v in (2.0, 3.0)]
    order = []

    class Recording(ThreadPoolExecutor):
        def submit(self, fn, *args, **kwargs):
            order.append((args[0].name, tuple(sorted(
                str(s.name) for s in [bed, *runs] if s.result_path.exists()))))
            return super().submit(fn, *args, **kwargs)

    with Recording(2) as pool:
        paths = runner.run_scenes([bed, runs[0], bed, runs[1]], executor=pool, log=print,
                                  progress=False)
    assert paths == [bed.result_path, runs[0].result_path, bed.result_path, runs[1].result_path]
    assert launches(bed) == 1  # listed twice, run once
    assert order[0] == ("fake 1.0", ())
    assert all("fake 1.0" in done for _, done in order[1:])  # submitted after the bed finished


def test_on_done_hears_every_scene_reused_first_then_as_each_finishes(fake_yade, tmp_path):
    """``on_done`` gets each result once: the reused one before anything is submitted, the
    bed before the run that needs it."""
    data = tmp_path / "data"
    reused = scene(data, 1.0)
    run([reused], [])
    bed = scene(data, 2.0)
    after = scene(data, 3.0, needs=(bed.folder,))
    heard = []
    with ThreadPoolExecutor(2) as pool:
        paths = runner.run_scenes([reused, bed, after], executor=pool, log=lambda m: None,
                                  progress=False,
                                  on_done=lambda s, p: heard.append((s.name, value_of(p))))
    assert heard == [("fake 1.0", 1.0), ("fake 2.0", 2.0), ("fake 3.0", 3.0)]
    assert paths == [s.result_path for s in (reused, bed, after)]


def test_result_problem_on_gz_and_companion(tmp_path):
    bed = tmp_path / "bed.yade.gz"
    with gzip.open(bed, "wb") as fh:
        fh.write(os.urandom(1 << 16))
    info = {"spec": {"g": 9.8}, "n_grains": 1024, "settled": True}
    (tmp_path / "bed.json").write_text(json.dumps(info))
    assert runner.result_problem(bed) is None
    (tmp_path / "bed.json").unlink()
    assert "bed.json" in runner.result_problem(bed)
    (tmp_path / "bed.json").write_text(json.dumps(info))
    raw = bed.read_bytes()
    bed.write_bytes(raw[:-100])
    assert runner.result_problem(bed).startswith("unreadable")
    assert runner.result_problem(tmp_path / "absent.npz") == "missing"


@pytest.mark.parametrize("info, why", [
    ("{}", "lacks ['spec', 'n_grains', 'settled']"),
    ('{"spec": {}, "settled": true}', "lacks ['n_grains']"),
    ("[1, 2]", "is not a JSON object"),
    ('"settled"', "is not a JSON object"),
])
def test_a_bed_info_without_the_keys_of_every_bed_script_is_refused(tmp_path, info, why):
    """A ``bed.json`` of ``{}`` passed the check before, and a bed with it was reused."""
    bed = tmp_path / "bed.yade.gz"
    with gzip.open(bed, "wb") as fh:
        fh.write(b"a bed")
    (tmp_path / "bed.json").write_text(info)
    assert runner.result_problem(bed) == f"its companion bed.json {why}"


def test_result_problem_needs_meta_json(tmp_path):
    path = tmp_path / "result.npz"
    np.savez(path, series_t=np.arange(3.0))
    assert "meta_json" in runner.result_problem(path)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def _write_log(folder: Path, *events):
    with open(folder / "log.jsonl", "a") as fh:
        for ev in events:
            fh.write(json.dumps(ev) + "\n")


def test_progress_bars_follow_the_logs_and_stay_quiet_off_a_terminal(tmp_path):
    s = scene(tmp_path / "data", 1.0)
    Path(s.folder).mkdir(parents=True)
    _write_log(Path(s.folder), {"event": "done"})  # an earlier attempt: not this job's progress
    for stream, shown in ((io.StringIO(), False), (_Terminal(), True)):
        watch = runner.SweepProgress(2, enabled=True, file=stream)
        watch.start("a", s)
        watch.update()
        assert not watch.bars  # queued, not started: no bar yet
        _write_log(Path(s.folder), {"event": "start", "resumed": True},
                   {"event": "progress", "iter": 30, "n_total": 120})
        watch.update()
        if shown:
            assert watch.sweep.n == pytest.approx(0.25)
            assert list(watch.bars) == ["a"]
        watch.finish("a")
        watch.close()
        out = stream.getvalue()
        if shown:
            assert "sweep" in out and "fake 1.0 (resumed)" in out and "25%" in out
        else:
            assert out == ""


def test_off_a_terminal_the_sweep_logs_plain_progress_lines(tmp_path):
    s = scene(tmp_path / "data", 1.0)
    Path(s.folder).mkdir(parents=True)
    lines, stream = [], io.StringIO()
    watch = runner.SweepProgress(4, enabled=True, file=stream, log=lines.append)
    watch.line_s = 0.0  # a line at every update
    watch.start("a", s)
    watch.started -= 3600.0  # the sweep has run an hour
    _write_log(Path(s.folder), {"event": "start", "resumed": False},
               {"event": "progress", "iter": 60, "n_total": 120, "t_tilde": 8.0,
                "duration_t_tilde": 16.0},
               {"event": "warning", "message": "bed saved with another dt"})
    watch.update()
    watch.close()
    assert stream.getvalue() == ""  # nothing drawn off a terminal
    assert lines[0] == "fake 1.0: warning: bed saved with another dt"
    assert lines[1] == ("sweep: 0.50/4 jobs (12 %), 0.5 jobs/h, ETA 7 h 00 min; "
                        "fake 1.0 50 % t~ 8.00/16")


def test_a_resumed_runs_checkpoint_does_not_count_toward_the_rate(tmp_path):
    """A run resumed at 40 % that runs to 50 % in an hour goes at 0.1 jobs/h: the other 3.5
    of the 4 jobs take 35 h (not the 7 h that counting its checkpoint would give)."""
    s = scene(tmp_path / "data", 1.0)
    Path(s.folder).mkdir(parents=True)
    lines = []
    watch = runner.SweepProgress(4, enabled=True, file=io.StringIO(), log=lines.append)
    watch.line_s = 0.0
    watch.start("a", s)
    watch.started -= 3600.0
    _write_log(Path(s.folder), {"event": "start", "resumed": True, "iter": 48, "n_total": 120},
               {"event": "progress", "iter": 60, "n_total": 120})
    watch.update()
    assert lines[-1] == "sweep: 0.50/4 jobs (12 %), 0.1 jobs/h, ETA 35 h 00 min; fake 1.0 50 %"
    watch.finish("a")  # the rest of it then counts too: 0.6 of a job in the hour
    assert watch.line(watch.started + 3600.0).startswith("sweep: 1.00/4 jobs (25 %), 0.6 jobs/h")
    watch.close()


def test_once_every_job_runs_the_sweep_ends_with_its_slowest(tmp_path):
    """Two beds done in minutes and two runs of hours: jobs per hour would give the runs' ETA as
    minutes; with nothing left to start the sweep ends when the slower run says it will."""
    lines = []
    watch = runner.SweepProgress(4, enabled=True, file=io.StringIO(), log=lines.append)
    watch.line_s = 0.0
    watch.finished, watch.gained_finished = 2, 2.0  # the beds, in the sweep's first minutes
    watch.started -= 600.0
    for key, eta in (("a", 3600.0), ("b", 5400.0)):
        s = scene(tmp_path / key, 1.0)
        Path(s.folder).mkdir(parents=True)
        watch.start(key, s)
        _write_log(Path(s.folder), {"event": "start", "resumed": False},
                   {"event": "progress", "iter": 5, "n_total": 100, "eta_s": eta})
    watch.update()
    assert lines[-1].startswith(
        "sweep: 2.10/4 jobs (52 %), ETA 1 h 30 min (the slowest running job's); ")
    watch.close()


def test_a_scene_progress_line_names_fraction_t_tilde_rate_and_eta():
    ev = {"iter": 300, "n_total": 1200, "t_tilde": 4.0, "duration_t_tilde": 16.0,
          "steps_per_s": 10.0, "eta_s": 90.0}
    assert progress._scene_line("walking small", ev) == (
        "walking small: 25 % (300/1200 steps), t~ 4.00/16, 10 steps/s, ETA 2 min")


def test_a_second_launch_waits_for_the_running_one_then_reuses(fake_yade, tmp_path):
    """While another process holds the scene's lock (a run in progress, maybe one whose
    launcher died), a launch waits, then reuses what that run wrote, and never starts YADE."""
    import fcntl
    import threading
    import time

    first = scene(tmp_path / "data", 1.0)
    run([first], [])  # a finished result to stand for the other process's
    raw = first.result_path.read_bytes()
    first.result_path.unlink()
    folder = Path(first.folder)
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)  # "the other process"
    messages = []
    out = []
    worker = threading.Thread(target=lambda: out.append(runner.execute(first, log=messages.append)))
    worker.start()
    while not messages:
        time.sleep(0.05)
    assert messages[0].startswith("waiting for fake 1.0")
    assert worker.is_alive()
    first.result_path.write_bytes(raw)  # the other process finishes...
    os.close(fd)  # ... and releases the lock
    worker.join()
    assert out == [first.result_path]
    assert messages[-1].startswith("reused fake 1.0")
    assert launches(first) == 1  # only the launch that made the result


def test_torn_checkpoint_restarts_the_run_once(fake_yade, tmp_path):
    """A run killed between writing its two checkpoint files leaves them disagreeing; the
    relaunch says so, drops them and starts over instead of failing for ever."""
    s = scene(tmp_path / "data", 1.0)
    s.prepare()  # the run's own spec.json: its checkpoints are resumed
    (Path(s.folder) / "checkpoint.npz").write_bytes(b"from a later step")
    (Path(s.folder) / "checkpoint.yade.gz").write_bytes(b"from an earlier step")
    messages = []
    (path,) = run([s], messages)
    assert launches(s) == 2
    assert any("checkpoint files disagree" in m for m in messages)
    assert value_of(path) == 1.0


def test_the_cache_is_never_committed():
    """``data/cache`` and ``data/runs`` are regenerated and must stay out of git, a symlink to a
    cache elsewhere too: a tracked ``data/cache`` replaces the real cache folder of every
    checkout it reaches (git treats ignored files as expendable)."""
    import shutil
    import subprocess

    repo = Path(__file__).resolve().parents[1]
    if shutil.which("git") is None or not (repo / ".git").exists():
        pytest.skip("not a git checkout")
    tracked = subprocess.run(["git", "ls-files", "data/cache", "data/runs"], cwd=repo,
                             capture_output=True, text=True, check=True).stdout.split()
    assert tracked == []
    ignored = subprocess.run(["git", "check-ignore", "data/cache", "data/runs"], cwd=repo,
                             capture_output=True, text=True).stdout.split()
    assert ignored == ["data/cache", "data/runs"]


def test_ranks_split_the_runs_and_never_the_beds(tmp_path):
    """A bed is one rank's, whatever ``--ranks``: N ranks would settle another bed under the
    same key, and an exact twin's big test must start from its small test's very bed."""
    from replication.dem.variants import Variant
    from replication.tables import load_tables

    runs = Variant.of("walking", twin="exact").specs(load_tables(), "paper")
    scenes = runner.sweep_scenes(list(runs.values()), tmp_path, ranks=2)
    beds = [s for s in scenes if s.result != "result.npz"]
    wheels = [s for s in scenes if s.result == "result.npz"]
    assert beds and all(s.ranks == 1 for s in beds)
    assert len(wheels) == 2 and all(s.ranks == 2 for s in wheels)
