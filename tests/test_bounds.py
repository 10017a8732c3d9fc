"""Bounds on every DEM knob and count, tables that break the scaling, files that block, errors
of the machine, writes outside what was named, and options given twice or where they do not
apply: each refused in one line before anything starts (docs/reliability.md)."""

import errno
import os
import signal
import sys
from pathlib import Path

import pytest

from replication import cli

TARGET = ["--g", "3.71", "--L", "0.125", "--M", "35.9", "--D", "0.15", "--omega", "0.2443",
          "--lab-g", "9.81", "--fix", "L=0.0625", "--fix", "D=0.15"]
TABLES = Path(__file__).resolve().parent.parent / "paper_tables.yaml"


def refused(capsys, *argv, field):
    """The command exits 2 with one line on stderr holding ``field``; returns that line."""
    status = cli.main([str(a) for a in argv])
    err = capsys.readouterr().err.strip()
    assert status == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("error: ") and field in err, err
    return err


@pytest.fixture
def no_runs(monkeypatch):
    from replication.dem import runner

    monkeypatch.setattr(runner, "run_all", lambda *a, **k: pytest.fail("started a run"))


# --- DEM knobs and counts ----------------------------------------------------------------


@pytest.mark.parametrize("argv, field", [
    (["--set", "depth=1e9"], "2.11e+12 grains"),          # the bed of --set depth=1e9
    (["--set", "duration=1e12"], "particle-steps, above 1.3e+13"),
    (["--set", "dt=1e-30"], "dt_factor 1e-30 is below 0.00025"),
    (["--set", "mass=1e30"], "rho~ = rho D L^2 / M = 4.44e-29, below 0.01"),
    (["--set", "mass=1e-3"], "below the lightest grain's"),
    (["--set", "omega=100"], "moves the bar's tips"),
    (["--set", "pull=100"], "F_d / (M g) = 100 is above rho~"),
    (["--set", "hold=1e9"], "costs"),
    (["--set", "sample=1e-9"], "shorter than a step"),
    (["--set", "seed=9007199254740993"], "seed: 9007199254740993"),
    (["--set", "settled-at=0.5"], "bed.stiffened_from: 0.5; give the softer"),
    (["--set", "seed=1", "--set", "seed=2"], "seed: given twice (1 and 2)"),
    (["--set", "stiffness=1_0"], "'1_0' is not a value of stiffness"),
    (["--ranks", "2"], "--ranks 2: applies to LAMMPS runs only"),
])
def test_launch_refuses_knobs_out_of_bounds_before_anything(capsys, tmp_path, no_runs, argv,
                                                             field):
    refused(capsys, "launch", "--tier", "smoke", "--modes", "walking", "--data-dir", tmp_path,
            *argv, field=field)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("ranks", ["0", "-3", "100000"])
def test_launch_ranks_from_one_to_the_cores(capsys, tmp_path, no_runs, ranks):
    refused(capsys, "launch", "--tier", "paper", "--data-dir", tmp_path, "--ranks", ranks,
            field=f"--ranks: {int(ranks)}; give a whole number from 1 to")
    assert list(tmp_path.iterdir()) == []


def test_bounds_hold_every_spec_the_package_makes():
    """Every tier, study, fidelity rung and extreme case lies inside the bounds, and a bound
    changes no spec (it only checks it)."""
    from replication.dem import extremes, fidelity, tiers, variants
    from replication.tables import load_tables
    from replication.vocabulary import MODES, TIERS

    tables = load_tables()
    count = 0
    for tier in TIERS:
        for mode in MODES:
            count += len(tiers.run_specs(tables, mode, tier))
        for v in variants.overview(tier):
            count += len(v.specs(tables, tier))
    count += len(list(fidelity.ladder_specs(tables)))
    count += len([extremes.case_spec(tables, name) for name in extremes.CASES])
    assert count > 100


def test_bounds_add_nothing_to_a_spec(monkeypatch):
    from replication.dem import bounds, tiers
    from replication.tables import load_tables

    tables = load_tables()
    checked = {s: r.to_json() for s, r in tiers.run_specs(tables, "walking", "quick").items()}
    monkeypatch.setattr(bounds, "check_run", lambda run: run)
    assert checked == {s: r.to_json()
                       for s, r in tiers.run_specs(tables, "walking", "quick").items()}


def test_collision_ladder_factors_are_bounded(capsys):
    refused(capsys, "collision-check", "--ladder", "0.025", "1e-30",
            field="each DT_FACTOR must be from 0.00025")


def test_rest_check_counts_are_bounded(capsys, tmp_path):
    refused(capsys, "rest-check", tmp_path, "--checks", "1000000000", field="--checks 1000000000")
    refused(capsys, "rest-check", tmp_path, "--mode", "skipping",
            field="--mode 'skipping': names a bed, and BED_FOLDER is given")


# --- tables that break the scaling, and YAML 1.1 numbers -----------------------------------


def _tables_with(tmp_path, old, new):
    text = TABLES.read_text(encoding="utf-8")
    assert old in text, old
    path = tmp_path / "tables.yaml"
    path.write_text(text.replace(old, new, 1), encoding="utf-8")
    return path


@pytest.mark.parametrize("old, new, field", [
    ("[[35.9, 14.9]", "[[169.0, 14.9]", "experiments.A.masses[0]: Pair A M_b/M_s [1] is 11.34"),
    ("[[14.0, 17.4], [17.0, 21.2]", "[[0.244, 17.4], [17.0, 21.2]",
     "experiments.A.omegas[0]: Pair A omega_b/omega_s [1]"),       # big omega in rad/s
    ('g: "4"', 'g: "5"', "walking g_b/g_s is 4, the scaling requires 5"),
    ("A:\n    source", "A:\n    source", None),                   # the table as committed
])
def test_check_tables_refuses_broken_scaling(capsys, tmp_path, old, new, field):
    path = _tables_with(tmp_path, old, new)
    if field is None:
        assert cli.main(["check-tables", str(path)]) == 0
        assert "+0.67 %" in capsys.readouterr().out     # its largest Table I departure
        return
    line = refused(capsys, "check-tables", path, field=field)
    assert "beyond the 1 % of the paper's three-figure rounding" in line


def test_rounding_tolerance_holds_the_committed_table():
    from replication.tables import load_tables
    from replication.tables.consistency import SCALING_RTOL, scaling_rows

    worst = max(abs(r.rel_diff) for r in scaling_rows(load_tables()))
    assert 0.0089 < worst < SCALING_RTOL                   # 0.90 %, the big walking bar's rho~


@pytest.mark.parametrize("value", ["1:30", "010", "1_000", "0b11"])
def test_yaml_11_numbers_are_errors(capsys, tmp_path, value):
    path = _tables_with(tmp_path, "arms: 4", f"arms: {value}")
    refused(capsys, "check-tables", path, field=f"'{value}' is a number in YAML 1.1")


# --- files that block, and writes interrupted -----------------------------------------------


def test_fifo_plan_tables_and_dataset_are_refused(capsys, tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    refused(capsys, "predict", "--plan", fifo, "--P", "2", field="a named pipe, not a regular file")
    refused(capsys, "check-tables", fifo, field="a named pipe, not a regular file")
    data = tmp_path / "data"
    data.mkdir()
    os.mkfifo(data / "x.nc")
    refused(capsys, "provenance", "--data-dir", data, field="x.nc (a named pipe)")

    from replication.datasets import DatasetError, read_dataset

    with pytest.raises(DatasetError, match="is a named pipe, not a dataset file"):
        read_dataset(data / "x.nc")


def test_ctrl_c_during_a_write_keeps_the_old_file(tmp_path):
    from replication.datasets import write_atomic

    path = tmp_path / "x.nc"
    path.write_text("old")

    def write(tmp):
        os.kill(os.getpid(), signal.SIGINT)    # arrives in the middle of the write
        Path(tmp).write_text("new")

    with pytest.raises(KeyboardInterrupt):
        write_atomic(path, write)
    assert path.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["x.nc"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


# --- errors of the machine: one line, 130 on Ctrl-C, quiet on a broken pipe ----------------


def test_name_too_long_is_one_line(capsys, tmp_path):
    refused(capsys, "plan", *TARGET, "--out", tmp_path / ("x" * 300), field="File name too long")


def test_full_filesystem_is_one_line(capsys, tmp_path, monkeypatch):
    def full(self, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(Path, "write_bytes", full)
    refused(capsys, "plan", *TARGET, "--out", tmp_path / "plan.json", field="no room left")
    assert list(tmp_path.iterdir()) == []


def test_symlink_loop_as_data_dir(capsys, tmp_path, no_runs):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    refused(capsys, "launch", "--tier", "smoke", "--data-dir", tmp_path / "a",
            field="does not exist (or loops)")


class _Failing:
    def __init__(self, exc):
        self.exc = exc

    def write(self, text):
        raise self.exc

    def flush(self):
        raise self.exc


def test_stdout_on_a_full_device_is_one_line(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdout", _Failing(OSError(errno.ENOSPC, "No space left on device")))
    assert cli.main(["plan", *TARGET]) == 2
    err = capsys.readouterr().err.strip()
    assert err == ("error: writing the output: No space left on device; send it to a file or "
                   "terminal that takes it")


def test_broken_pipe_is_quiet(capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdout", _Failing(BrokenPipeError(errno.EPIPE, "Broken pipe")))
    assert cli.main(["check-tables"]) == 141
    assert capsys.readouterr().err == ""


def test_ctrl_c_exits_130(capsys, monkeypatch):
    def interrupt(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_cmd_plan", interrupt)
    assert cli.main(["plan", *TARGET]) == 130
    assert capsys.readouterr().err.startswith("interrupted")


# --- never a folder the user did not name -------------------------------------------------


def test_dangling_symlink_out_and_data_dir_create_nothing(capsys, tmp_path, no_runs):
    target = tmp_path / "gone" / "deeper"
    (tmp_path / "out.json").symlink_to(target / "plan.json")
    refused(capsys, "plan", *TARGET, "--out", tmp_path / "out.json", field="is a symlink to")
    (tmp_path / "data").symlink_to(target)
    refused(capsys, "launch", "--tier", "smoke", "--data-dir", tmp_path / "data",
            field="is a symlink to")
    assert not (tmp_path / "gone").exists()


def test_plan_out_in_a_missing_folder_creates_none(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    refused(capsys, "plan", *TARGET, "--out", "nodir/x.json", field="its folder nodir does not exist")
    assert list(tmp_path.iterdir()) == []


# --- options given twice, numbers with underscores, options that do not apply -------------


@pytest.mark.parametrize("argv, field", [
    (["plan", *TARGET, "--g", "9.81"], "--g: given twice (3.71 and 9.81)"),
    (["plan", *TARGET[:-5], "9_81", *TARGET[-4:]], "'9_81' is not a decimal number"),
    (["plan", *TARGET[:-2], "--fix", "D=0_15"], "--fix 'D=0_15': write NAME=VALUE"),
    (["launch", "--tier", "smoke", "--tier", "quick"], "--tier: given twice"),
    (["launch", "--workers", "1_0"], "'1_0' is not a whole number"),
    (["status", "--xi-ladder", "--set", "seed=2"], "the xi ladder's beds and plates have no"),
])
def test_options_twice_underscores_and_misplaced(capsys, tmp_path, no_runs, argv, field):
    refused(capsys, *argv, field=field)


def test_rft_bend_for_a_cylinder_is_refused(capsys, tmp_path, monkeypatch):
    from rft_model import __main__ as rft_cli

    monkeypatch.setattr(rft_cli, "simulate", lambda *a, **k: pytest.fail("ran"))
    status = rft_cli.main(["simulate", "--shape", "cylinder", "--L", "0.1", "--D", "0.1",
                           "--mass", "10", "--gravity", "9.81", "--omega", "1", "--bend",
                           "trailing", "--out", str(tmp_path / "run.nc")])
    err = capsys.readouterr().err.strip()
    assert status == 2 and err == ("error: --bend 'trailing': applies to a lug wheel only, and "
                                   "--shape is cylinder; drop --bend"), err


def test_cli_engine_choices_are_the_vocabulary():
    from replication.vocabulary import ENGINES

    action = next(a for a in cli._parser()._subparsers._group_actions[0].choices[
        "collision-check"]._actions if a.dest == "engine")
    assert tuple(action.choices) == ENGINES
