"""Hostile but realistic input to the command lines: one line on stderr naming the field, exit 2,
and nothing at the output path destroyed.

Expected plans are worked by hand: the Mars target of the README (g = 3.71, L = 0.125,
M = 35.9, D = 0.15, omega = 0.2443) tested under g = 9.81 at L' = L/2 and D' = D has
r = 1/2, s = D'/D r^2 = 1/4, q = 9.81/3.71.
"""

import json
import os
import stat
import sys
from pathlib import Path

import pytest

from replication import cli

TARGET = ["--g", "3.71", "--L", "0.125", "--M", "35.9", "--D", "0.15", "--omega", "0.2443",
          "--lab-g", "9.81"]
FIX = ["--fix", "L=0.0625", "--fix", "D=0.15"]


def run(capsys, *argv):
    """(exit status, stdout, stderr) of ``python -m replication ARGV`` run in this process."""
    status = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


def refused(capsys, *argv, field):
    """Assert the command is refused in one line naming ``field``; return that line."""
    status, out, err = run(capsys, *argv)
    assert status == 2, (out, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("error: ") and field in lines[0], lines[0]
    assert len(lines[0]) < 400, len(lines[0])
    return lines[0]


@pytest.fixture
def plan_file(tmp_path, capsys):
    path = tmp_path / "plan.json"
    status, _, err = run(capsys, "plan", *TARGET, *FIX, "--out", path)
    assert status == 0, err
    return path


# --- item 1: a conflicting duplicate --fix -----------------------------------------------------


def test_plan_refuses_a_quantity_fixed_twice(capsys, tmp_path):
    out = tmp_path / "plan.json"
    line = refused(capsys, "plan", *TARGET, "--fix", "L=0.0625", "--fix", "L=0.5",
                   "--fix", "M=8.975", "--out", out, field="lab L: fixed twice (0.0625 and 0.5)")
    assert "give each quantity once" in line
    assert not out.exists()


# --- item 2: predict --plan checks the file -----------------------------------------------------


@pytest.mark.parametrize("edit, field", [
    (lambda d: d.update(r=-1), "r: must be > 0"),
    (lambda d: d.update(q=float("nan")), "q: must be a finite number"),
    (lambda d: d.update(q=3.0), "q: 3 contradicts the gravities, lab g / target g = 9.81 / 3.71"),
    (lambda d: d.update(q="2.64"), "q: must be a finite number"),
    (lambda d: d.update(q=1e308), "q: 1e+308 contradicts the gravities"),
    (lambda d: d["lab"].update(L=0.5), "lab L: 0.5 does not follow from the target"),
    (lambda d: d.update(power_factor=2.0), "power_factor: 2.0 is not the"),
    (lambda d: d["target"].update(g="x" * 20_000), "target: Locomotor.g: must be a number"),
    (lambda d: d.update(pad="x" * 10**6), "larger than 65536 bytes"),
    (lambda d: d.pop("s"), "missing ['s']"),
])
def test_predict_refuses_an_edited_plan(capsys, plan_file, edit, field):
    plan = json.loads(plan_file.read_text())
    edit(plan)
    plan_file.write_text(json.dumps(plan))
    line = refused(capsys, "predict", "--plan", plan_file, "--P", "2.0", field=field)
    assert line.startswith(f"error: --plan {plan_file}: ")


def test_predict_with_a_good_plan_by_hand(capsys, plan_file):
    status, out, _ = run(capsys, "predict", "--plan", plan_file, "--P", "2.0")
    q = 9.81 / 3.71
    assert status == 0
    assert f"target <P> = {2.0 / (q**1.5 * 0.5**0.5 * 0.25):.6g} W" in out


def test_predict_refuses_options_it_would_ignore(capsys, plan_file):
    refused(capsys, "predict", "--plan", plan_file, "--P", "2.0", "--g", "1.62",
            field="given with --g, which it would ignore")


def test_plan_and_predict_out_of_range_are_one_line(capsys, plan_file):
    refused(capsys, "plan", "--g", "1e-300", "--L", "0.125", "--M", "35.9", "--D", "0.15",
            "--omega", "0.2443", "--lab-g", "1e300", "--fix", "r=1", "--fix", "s=1",
            field="g_lab: 1e+300 m/s^2 over the target's 1e-300 is out of floating-point range")
    refused(capsys, "plan", *TARGET, "--fix", "r=1e300", "--fix", "s=1",
            field="the lab twin is out of floating-point range")
    refused(capsys, "predict", "--plan", plan_file, "--P", "1.7e308",
            field="P_lab: 1.7e+308 W gives a target <P> out of floating-point range")


# --- item 3, 6: plan --out to what is not a regular file ---------------------------------------


def test_plan_out_to_a_device_a_pipe_or_a_folder(capsys, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    refused(capsys, "plan", *TARGET, *FIX, "--out", fifo, field="is a named pipe")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    refused(capsys, "plan", *TARGET, *FIX, "--out", tmp_path, field="is a folder")
    (tmp_path / "file").write_text("keep")
    refused(capsys, "plan", *TARGET, *FIX, "--out", tmp_path / "file" / "plan.json",
            field="a file is in the way")
    assert (tmp_path / "file").read_text() == "keep"
    dev = tmp_path / "full"
    try:
        os.mknod(dev, stat.S_IFCHR | 0o600, os.makedev(1, 7))
    except PermissionError:
        return
    refused(capsys, "plan", *TARGET, *FIX, "--out", dev, field="is a character device")
    assert stat.S_ISCHR(dev.lstat().st_mode)


# --- items 5, 6, 10, 11, 12: hostile tables for check-tables ----------------------------------

TABLES = Path(__file__).resolve().parent.parent / "paper_tables.yaml"


def _tables_with(tmp_path, old, new, count=1):
    text = TABLES.read_text(encoding="utf-8")
    assert text.count(old) >= 1, old
    path = tmp_path / "tables.yaml"
    path.write_text(text.replace(old, new, count), encoding="utf-8")
    return path


ALIAS_BOMB = "\n".join(
    ["a: &a [x, x, x, x, x, x, x, x, x]"]
    + [f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]" for i in range(8)]
)


@pytest.mark.parametrize("text, field", [
    (ALIAS_BOMB, "aliases expand to more than 100000 values"),
    ("a: " + "[" * 5000 + "]" * 5000, "nested deeper than 32 levels"),
    ("a:\n" + "".join(" " * i + "-\n" for i in range(1, 100)), "nested deeper than 32 levels"),
    ("a: " + "x" * 10**7, "larger than 1048576 bytes"),
    ("a: " + "x" * 10**5, "line 1: a value of 100000 characters"),
    ("a: " + "1" * 5000, "line 1: a value of 5000 characters"),
], ids=["alias bomb", "5000-deep flow", "100-deep block", "10 MB", "100 kB string", "5000 digits"])
def test_hostile_yaml_is_refused_fast_in_one_line(capsys, tmp_path, text, field):
    import time

    path = tmp_path / "bad.yaml"
    path.write_text(text)
    start = time.perf_counter()
    refused(capsys, "check-tables", path, field=field)
    assert time.perf_counter() - start < 5


@pytest.mark.parametrize("old, new, field", [
    ('L: "4/3"', 'L: "4/0"', 'dem.pair_factors.L: \'4/0\' divides by zero'),
    ('L: "4/3"', 'L: "1' + "0" * 400 + '"', "dem.pair_factors.L: must be a finite number"),
    ('L: "4/3"', "L: 1" + "0" * 400, "dem.pair_factors.L: must be a number, 'a/b' or 'sqrt(a)', got an integer of 401 digits"),
    ("k_n: 16411", "k_n: 1" + "0" * 400, "dem.material.k_n: must be a finite number in N/m, got an integer of 401 digits"),
    ("k_n: 16411", "k_n: 1e+13", "dem.material.k_n: 1e+13 N/m is outside 1e-12 to 1e+12"),
    ("k_n: 16411", 'k_n: "1.6411e+4"', "(quoted? write it unquoted"),
    ("k_n: 16411", "[k_n]: 16411", "a key must be a plain name, got a list"),
    ("k_n: 16411", "k_n: " + "x" * 3000, "dem.material.k_n: must be a number in N/m, got 'xxxx"),
    ("dt_factor: 0.1", "dt_factor: 0.5", "modelling.dem_tiers.smoke.dt_factor: must be <= 0.2"),
    ("seeds: [1, 2, 3, 4]", "seeds: [1, 2, 2, 4]", "seeds: [2] given more than once"),
    ('      engine_version: "20210929"\n', "", "modelling.dem_tiers.paper.engine_version: "
     'missing; name the LAMMPS release its runs are made with, e.g. "20210929"'),
])
def test_malformed_table_values_are_one_line(capsys, tmp_path, old, new, field):
    refused(capsys, "check-tables", _tables_with(tmp_path, old, new), field=field)


def test_factor_path_name(tmp_path):
    """The pair factors are under dem.pair_factors (so the messages above name the right path)."""
    from replication.tables import load_tables

    with pytest.raises(ValueError, match=r"^dem\.pair_factors\.L: "):
        load_tables(_tables_with(tmp_path, 'L: "4/3"', 'L: "x"'))


def test_yaml_exponent_without_dot_or_sign_is_a_number(capsys, tmp_path):
    from replication.tables import load_tables

    tables = load_tables(_tables_with(tmp_path, "k_n: 16411", "k_n: 1.6411e4"))
    assert tables.dem.material.k_n == 16411.0
    assert load_tables(_tables_with(tmp_path, "k_n: 16411", "k_n: 16411e0")).dem.material.k_n == 16411.0


def test_non_utf8_tables_name_the_line(capsys, tmp_path):
    path = tmp_path / "latin1.yaml"
    path.write_bytes(b"units:\n  a: 1\n  b: caf\xe9\n")
    refused(capsys, "check-tables", path, field="line 3: byte 0xe9 is not UTF-8")


# --- items 6, 7, 14, 16: output folders, workers, checkpoints, before any compute ------------


def _no_compute(monkeypatch):
    """Make any attempt to produce a dataset fail the test: the refusal must come first."""
    from replication import pipeline

    def boom(self, ctx):
        raise AssertionError("computed before checking the output folders")

    monkeypatch.setattr(pipeline.Step, "run_produce", boom)


@pytest.mark.parametrize("flag", ["--data-dir", "--fig-dir"])
def test_figure_output_folder_that_is_a_file(capsys, tmp_path, monkeypatch, flag):
    _no_compute(monkeypatch)
    (tmp_path / "file").write_text("keep")
    refused(capsys, "figure", "4", flag, tmp_path / "file",
            field=f"{flag} {tmp_path / 'file'}: a file is in the way")
    assert (tmp_path / "file").read_text() == "keep"


def test_figure_read_only_data_dir_with_force(capsys, tmp_path, monkeypatch):
    from replication.datasets import atomic

    _no_compute(monkeypatch)

    def read_only(*args, **kwargs):
        raise OSError(30, "Read-only file system")

    monkeypatch.setattr(atomic.tempfile, "mkstemp", read_only)
    refused(capsys, "figure", "4", "--force", "--data-dir", tmp_path, "--fig-dir", tmp_path,
            field="--data-dir")


@pytest.mark.parametrize("workers", ["0", "100000"])
def test_figure_workers_outside_one_to_the_cpus(capsys, tmp_path, monkeypatch, workers):
    _no_compute(monkeypatch)
    refused(capsys, "figure", "4", "--workers", workers, "--data-dir", tmp_path / "d",
            "--fig-dir", tmp_path / "f", field="workers: must be a whole number from 1 to the")


@pytest.mark.parametrize("argv, field", [
    (["--checkpoint", "nan"], "--checkpoint: must be 1 to 86400 wall seconds, got nan"),
    (["--checkpoint", "0"], "--checkpoint: must be 1 to 86400 wall seconds, got 0.0"),
    (["--checkpoint", "-5"], "--checkpoint: must be 1 to 86400 wall seconds, got -5.0"),
    (["--checkpoint", "inf"], "--checkpoint: must be 1 to 86400 wall seconds, got inf"),
    (["--workers", "0"], "workers: must be a whole number from 1 to the"),
    (["--workers", "100000"], "workers: must be a whole number from 1 to the"),
])
def test_launch_refuses_before_running(capsys, tmp_path, monkeypatch, argv, field):
    from replication import cli
    from replication.dem import runner

    monkeypatch.setattr(runner, "run_all", lambda *a, **k: pytest.fail("ran"))
    status = cli.main(["launch", "--tier", "smoke", "--data-dir", str(tmp_path), *argv])
    err = capsys.readouterr().err.strip()
    assert status == 2 and len(err.splitlines()) == 1 and field in err, err
    assert list(tmp_path.iterdir()) == []        # nothing written: no input.json, no folders


def test_launch_data_dir_that_is_a_file(capsys, tmp_path):
    from replication import cli

    (tmp_path / "file").write_text("keep")
    assert cli.main(["launch", "--tier", "smoke", "--data-dir", str(tmp_path / "file")]) == 2
    assert "a file is in the way" in capsys.readouterr().err
    assert (tmp_path / "file").read_text() == "keep"


def test_launch_assemble_only_with_nothing_finished_exits_3(capsys, tmp_path):
    from replication import cli

    status = cli.main(["launch", "--tier", "smoke", "--modes", "walking", "--assemble-only",
                       "--data-dir", str(tmp_path)])
    assert status == 3
    assert "nothing was written" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.nc"))


@pytest.mark.parametrize("argv, field", [
    (["plan", "--rungs", "nope"], "--rungs: 'nope' is not one of"),
    (["run", "--workers", "0"], "workers: must be a whole number from 1 to the"),
])
def test_fidelity_refuses_bad_options(capsys, tmp_path, argv, field):
    from replication import cli

    assert cli.main(["fidelity", *argv, "--data-dir", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and field in err, err


@pytest.mark.parametrize("out, field", [
    (".", "is not a regular file"),
    ("missing/run.nc", "does not exist; create it first"),
])
def test_rft_simulate_out_is_checked_before_the_run(capsys, tmp_path, monkeypatch, out, field):
    from rft_model import __main__ as rft_cli

    monkeypatch.setattr(rft_cli, "simulate", lambda *a, **k: pytest.fail("ran"))
    status = rft_cli.main(["simulate", "--shape", "cylinder", "--L", "0.1", "--D", "0.1",
                           "--mass", "10", "--gravity", "9.81", "--omega", "1",
                           "--out", str(tmp_path / out)])
    err = capsys.readouterr().err.strip()
    assert status == 2 and len(err.splitlines()) == 1 and field in err, err


def test_rft_simulate_keeps_the_old_file_when_the_write_fails(capsys, tmp_path, monkeypatch):
    import xarray as xr

    from rft_model import __main__ as rft_cli

    out = tmp_path / "run.nc"
    out.write_bytes(b"an earlier run")

    def refuse(self, *a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", refuse)
    with pytest.raises(OSError, match="disk full"):
        rft_cli.main(["simulate", "--shape", "cylinder", "--L", "0.1", "--D", "0.1",
                      "--mass", "10", "--gravity", "9.81", "--omega", "1", "--periods", "2",
                      "--out", str(out)])
    assert out.read_bytes() == b"an earlier run"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.nc"]


def test_rft_simulate_takes_a_0d_array():
    """A 0-d array is one value (it was "'float' object is not iterable")."""
    import numpy as np

    from rft_model.simulate import _broadcast

    assert _broadcast("mass", np.array(10.0), 3) == [10.0, 10.0, 10.0]


#: A cylinder of L = D = 0.1 m, 10 kg at 9.81 m/s^2 in xi = 2.02e6 N/m^3: rho_tilde =
#: xi D L^2 / (M g) = 20.59.  Each absurd input used to run for minutes and return a flagged or
#: meaningless mean (docs/reliability.md).
@pytest.mark.parametrize("change, field", [
    ({"mass": 1e-30}, "rho_tilde = xi D L^2 / (M g) = 2.06e+32"),    # 20.59 x 1e31
    ({"gravity": 1e12}, "rho_tilde = xi D L^2 / (M g) = 2.02e-10"),  # 20.59 x 9.81e-12
    ({"drawbar": 1e9}, "F_tilde = F_d / (M g) = 1.02e+07"),          # 1e9 / 98.1
])
def test_rft_absurd_groups_are_refused_before_the_run(capsys, monkeypatch, tmp_path, change,
                                                      field):
    from rft_model import __main__ as rft_cli

    # the module, not the function of the same name that rft_model exports
    monkeypatch.setattr(sys.modules["rft_model.simulate"], "integrate",
                        lambda *a, **k: pytest.fail("ran"))
    argv = {"--shape": "cylinder", "--L": "0.1", "--D": "0.1", "--mass": "10",
            "--gravity": "9.81", "--omega": "1", "--out": str(tmp_path / "run.nc")}
    argv.update({f"--{k}": str(v) for k, v in change.items()})
    status = rft_cli.main(["simulate", *[a for kv in argv.items() for a in kv]])
    err = capsys.readouterr().err.strip()
    assert status == 2 and len(err.splitlines()) == 1 and field in err, err
    assert not (tmp_path / "run.nc").exists()


def test_rft_regime_bounds_hold_every_committed_rft_run():
    """The bounds refuse absurd inputs, not the studies: the committed Table I runs and the
    stability sweep (rho_tilde 1 to 1e4) lie inside them."""
    import xarray as xr

    from rft_model.dynamics import NEWTON_RTOL
    from rft_model.inputs import RHO_TILDE_MAX, RHO_TILDE_MIN

    for name in ("fig4_table1_rft.nc", "rft_stability.nc"):
        with xr.open_dataset(TABLES.parent / "data" / name) as ds:
            rho = ds["rho_tilde"].values
        assert RHO_TILDE_MIN < rho.min() and rho.max() < RHO_TILDE_MAX, name
    # the precision bound of its comment: 2.2e-16 rho_tilde M g below the 1e-6 M g tolerance
    assert RHO_TILDE_MAX * sys.float_info.epsilon < NEWTON_RTOL


# --- item 8: a report over a damaged dataset does not pass ----------------------------------


def test_report_with_an_unreadable_dem_dataset_is_refused(capsys, tmp_path):
    """Every committed dataset but one DEM dataset, truncated: the report was exit 0, then a
    report listing it (exit 3); now nothing is written (``replication.current``)."""
    import shutil

    data, figs = tmp_path / "data", tmp_path / "figs"
    shutil.copytree(TABLES.parent / "data", data, ignore=shutil.ignore_patterns("cache"))
    damaged = data / "dem_walking_quick.nc"
    damaged.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)   # a truncated netCDF-4 file
    status, _, err = run(capsys, "report", "--tier", "quick", "--data-dir", data,
                         "--fig-dir", figs)
    assert status == 2 and len(err.strip().splitlines()) == 1, err
    assert err.startswith(f"error: {damaged}: unreadable") and "git checkout --" in err
    assert len(err.strip()) <= len("error: ") + cli.MAX_ERROR_CHARS
    assert not (figs / "REPORT.md").exists()
    assert damaged.read_bytes().startswith(b"\x89HDF")          # left for the user to see


def test_report_reads_a_read_only_data_dir(capsys, tmp_path, monkeypatch):
    """report writes nothing into --data-dir, so it need not be writable (fig-dir must)."""
    from replication import datasets

    real = datasets.check_output_dir
    monkeypatch.setattr("replication.cli.check_output_dir",
                        lambda folder, what, **k: pytest.fail("probed --data-dir")
                        if what == "--data-dir" else real(folder, what, **k))
    status, _, err = run(capsys, "report", "--tier", "quick", "--data-dir", tmp_path,
                         "--fig-dir", tmp_path / "figs")
    assert status == 3 and "Traceback" not in err


# --- item 14: a damaged DEM dataset is not rebuilt unasked -----------------------------------


def test_a_corrupted_dem_dataset_is_refused_not_silently_rerun(tmp_path, monkeypatch):
    """On a fresh clone (no raw cache) a rebuild reruns DEM for hours: say so, start nothing."""
    import netCDF4
    import numpy as np
    import xarray as xr

    from replication.context import RunContext
    from replication.datasets import DatasetError, write_dataset
    from replication.dem import runner
    from replication.runs import dem_pairs
    from replication.tables import load_tables

    tables = load_tables()
    ctx = RunContext(tier="smoke", force=False, data_dir=tmp_path, fig_dir=tmp_path,
                     tables=tables, log=lambda m: None)
    path = dem_pairs.dataset_path(tmp_path, "walking", "smoke")
    ds = xr.Dataset({"slope": ("time", np.ones(4), {"units": "1"})},
                    coords={"time": ("time", np.arange(4.0), {"units": "s"})})
    write_dataset(ds, path, title="t", source="s", spec={"k": 1}, wall_time_s=0.0)
    with netCDF4.Dataset(path, "r+") as nc:                   # contents changed after writing
        nc.variables["slope"][0] = 123.456
    monkeypatch.setattr(runner, "run_all", lambda *a, **k: pytest.fail("started a DEM rerun"))
    with pytest.raises(DatasetError, match="corrupted.*not rebuilt unasked.*git checkout --"):
        dem_pairs.produce(ctx, "walking")
    assert path.exists()


# --- item 9: a resumed DEM run says so in its dataset ---------------------------------------


@pytest.mark.parametrize("events, meta, expected", [
    ([{"event": "start", "resumed": False}, {"event": "done"}], {"resumed": False}, (0, 1)),
    ([{"event": "start", "resumed": False}, {"event": "progress"},
      {"event": "start", "resumed": True}, {"event": "start", "resumed": True}],
     {"resumed": True}, (1, 3)),
    # a rerun from scratch in the same folder starts the count again
    ([{"event": "start", "resumed": False}, {"event": "start", "resumed": True},
      {"event": "start", "resumed": False}], {"resumed": False}, (0, 1)),
    (None, {"resumed": True}, (1, 0)),           # the log was not kept: the result still tells
])
def test_run_trace_counts_segments(tmp_path, events, meta, expected):
    from replication.dem.assemble import run_trace

    if events is not None:
        lines = [json.dumps(e) for e in events] + ['{"event": "sta']   # a line cut by a kill
        (tmp_path / "log.jsonl").write_text("\n".join(lines))
    assert run_trace(tmp_path / "result.npz", meta) == expected
