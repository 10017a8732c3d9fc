"""replication.planner and the `plan` / `predict` commands (expected values by hand)."""

import math
import subprocess
import sys
from pathlib import Path

import pytest

from replication.planner import PlanError, plan_from_json, plan_lab_test
from replication.scaling import Locomotor, check_pair

REPO = Path(__file__).resolve().parent.parent
MARS = Locomotor(g=3.71, L=0.25, M=30.0, D=0.2, omega=0.3, F_d=12.0)


def test_plan_fixed_length_and_width_by_hand():
    plan = plan_lab_test(MARS, 9.81, {"L": 0.125, "D": 0.2})
    q = 9.81 / 3.71
    assert plan.q == pytest.approx(q, rel=1e-12)
    assert plan.r == pytest.approx(0.5, rel=1e-12)
    assert plan.s == pytest.approx(0.25, rel=1e-12)            # D' = s r^-2 D with D' = D
    assert plan.lab.M == pytest.approx(7.5, rel=1e-12)
    assert plan.lab.omega == pytest.approx(0.3 * math.sqrt(q / 0.5), rel=1e-12)
    assert plan.lab.F_d == pytest.approx(12.0 * 0.25 * q, rel=1e-12)
    assert plan.power_factor == pytest.approx(1 / (q**1.5 * 0.5**0.5 * 0.25), rel=1e-12)
    assert plan.velocity_factor == pytest.approx(1 / (q**0.5 * 0.5**0.5), rel=1e-12)
    assert check_pair(MARS, plan.lab).worst_group_rel_diff < 1e-12


@pytest.mark.parametrize("fixed", [
    {"M": 5.0, "omega": 0.9},
    {"D": 0.1, "F_d": 4.0},
    {"r": 0.4, "s": 0.2},
    {"L": 0.1, "M": 3.0, "D": 0.2 * (3.0 / 30.0) / 0.4**2},  # redundant but consistent
])
def test_plans_hold_what_they_fix(fixed):
    plan = plan_lab_test(MARS, 9.81, fixed)
    for name, value in fixed.items():
        got = getattr(plan, name) if name in ("r", "s") else plan.lab[name]
        assert got == pytest.approx(value, rel=1e-9), name
    assert check_pair(MARS, plan.lab).worst_group_rel_diff < 1e-12


@pytest.mark.parametrize("fixed, g_lab, message", [
    ({"L": 0.125}, 9.81, "under-determined"),
    ({"L": 0.125, "omega": 1.0}, 9.81, "under-determined"),
    ({"L": 0.125, "M": 1.0, "D": 0.1}, 9.81, "lab D: the scaling with L and M fixed requires 0.0266667"),
    ({"L": -0.1, "M": 1.0}, 9.81, "lab L: must be > 0"),
    ({"width": 0.1, "M": 1.0}, 9.81, "fixed quantity 'width': unknown"),
    ({"L": 0.1, "M": 1.0}, 0.0, "g_lab: must be > 0"),
])
def test_impossible_plans_are_refused(fixed, g_lab, message):
    with pytest.raises(PlanError, match=message):
        plan_lab_test(MARS, g_lab, fixed)


def test_plan_json_round_trip_and_predict():
    plan = plan_lab_test(MARS, 9.81, {"L": 0.125, "M": 10.0})
    again = plan_from_json(plan.to_json())
    assert again == plan
    assert again.predict(P_lab=2.0, V_lab=0.05) == pytest.approx(
        {"P": 2.0 * plan.power_factor, "V": 0.05 * plan.velocity_factor}, rel=1e-15)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "replication", *args], cwd=REPO,
                          capture_output=True, text=True)


TARGET = ["--g", "3.71", "--L", "0.25", "--M", "30", "--D", "0.2", "--omega", "0.3",
          "--lab-g", "9.81"]


def test_cli_plan_then_predict(tmp_path):
    out = tmp_path / "plan.json"
    res = _cli("plan", *TARGET, "--fix", "L=0.125", "--fix", "D=0.2", "--out", str(out))
    assert res.returncode == 0, res.stderr
    assert "r = 0.5" in res.stdout and "s = 0.25" in res.stdout
    res = _cli("predict", "--plan", str(out), "--P", "2.0")
    assert res.returncode == 0, res.stderr
    q = 9.81 / 3.71
    expected = 2.0 / (q**1.5 * 0.5**0.5 * 0.25)
    assert f"target <P> = {expected:.6g} W" in res.stdout


@pytest.mark.parametrize("args", [
    ["plan", *TARGET, "--fix", "L=0.125"],
    ["plan", *TARGET, "--fix", "L0.125", "--fix", "M=3"],
    ["plan", *TARGET[:-2], "--lab-g", "-9.81", "--fix", "L=0.1", "--fix", "M=3"],
    ["plan", *[a if a != "30" else "-30" for a in TARGET], "--fix", "L=0.1", "--fix", "M=3"],
    ["predict", "--plan", "/nonexistent/plan.json", "--P", "1"],
])
def test_cli_bad_plans_exit_nonzero_with_one_line(args):
    res = _cli(*args)
    assert res.returncode == 2
    assert res.stderr.startswith("error: ") and res.stderr.count("\n") == 1, res.stderr
    assert "Traceback" not in res.stderr
