"""Hostile but realistic input to the command lines: one line on stderr naming the field, exit 2,
and nothing at the output path destroyed.

Expected plans are worked by hand: the Mars target of the README (g = 3.71, L = 0.125,
M = 35.9, D = 0.15, omega = 0.2443) tested under g = 9.81 at L' = L/2 and D' = D has
r = 1/2, s = D'/D r^2 = 1/4, q = 9.81/3.71.
"""

import json
import os
import stat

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
