"""The rest check of a settled bed: the bed run undamped for many checks.

What the definition fixes: the check runs the bed at its final stiffness and step (the soft
builder's, or the last stiffening stage's), with the bed's own threshold; a bed stays 2D
(y exactly 0) whatever it does.
"""
import gzip
import json
import math

import pytest

from replication import cli
from replication.dem import rest_check, runner, tiers
from replication.tables import load_tables

MATERIAL = {"density": 2500.0, "r_min": 0.000254, "r_max": 0.000381}


def law(f):
    """The paper's law at stiffness factor ``f``, as the host sends it (ContactSpec.law)."""
    return {"k_n": 16411.0 * f, "k_t": 4689.0 * f, "gamma_n": 184835.0 * f**0.5, "mu": 0.4}


def _folder(tmp_path, built):
    (tmp_path / "input.json").write_text(json.dumps(built))
    with gzip.open(tmp_path / "bed.yade.gz", "wb") as fh:
        fh.write(b"<scene/>")
    (tmp_path / "bed.json").write_text(json.dumps({"spec": {}, "n_grains": 1, "settled": True}))
    return tmp_path


def test_a_stiffened_bed_is_checked_at_its_last_stage(tmp_path):
    built = {"material": MATERIAL, "g": 39.2, "settle_speed_factor": 0.01,
             "stages": [{"stiffness_factor": 0.2, "law": law(0.2), "dt": 2e-7, "settle_dt": 1e-6},
                        {"stiffness_factor": 0.4, "law": law(0.4), "dt": 1.4e-7,
                         "settle_dt": 7e-7}]}
    spec = rest_check.rest_input(_folder(tmp_path, built), checks=5)
    assert (spec["law"], spec["dt"]) == (law(0.4), 1.4e-7)
    assert (spec["g"], spec["settle_speed_factor"], spec["checks"]) == (39.2, 0.01, 5)
    assert spec["check_every"] == rest_check.CHECK_EVERY


def test_a_soft_bed_is_checked_at_its_own_contacts(tmp_path):
    built = {"material": MATERIAL, "g": 9.8, "settle_speed_factor": 0.01,
             "law": law(0.1), "dt": 2.6e-7, "settle_dt": 1.5e-6}
    spec = rest_check.rest_input(_folder(tmp_path, built), checks=1)
    assert (spec["law"], spec["dt"]) == (law(0.1), 2.6e-7)


@pytest.mark.parametrize("damping", [-0.1, 1.0, float("nan")])
def test_bad_damping_names_the_field(tmp_path, damping):
    with pytest.raises(ValueError, match="newton_damping"):
        rest_check.rest_input(tmp_path, checks=1, newton_damping=damping)


def test_a_smaller_step_scales_the_run_step_only(tmp_path):
    built = {"material": MATERIAL, "g": 9.8, "settle_speed_factor": 0.01,
             "law": law(0.1), "dt": 2.6e-7, "settle_dt": 1.5e-6}
    spec = rest_check.rest_input(_folder(tmp_path, built), checks=2, dt_scale=0.5)
    assert spec["dt"] == pytest.approx(1.3e-7, rel=1e-12)
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="dt_scale"):
            rest_check.rest_input(tmp_path, checks=2, dt_scale=bad)


@pytest.mark.parametrize("checks", [0, -3, 2.5])
def test_bad_check_count_names_the_field(tmp_path, checks):
    with pytest.raises(ValueError, match="checks"):
        rest_check.rest_input(tmp_path, checks=checks)


def test_a_folder_without_a_bed_is_refused(tmp_path, capsys):
    assert cli.main(["rest-check", str(tmp_path), "--checks", "2"]) == 2
    assert "bed folder" in capsys.readouterr().err
    assert not (tmp_path / "rest_check").exists()


def test_smoke_bed_rest_check_records_every_check_and_stays_2d(tmp_path):
    bed = tiers.run_specs(load_tables(), "walking", "smoke")["small"].bed
    path = runner.build_bed(bed, tmp_path)
    result = rest_check.run(path.parent, checks=3)
    assert [c["steps"] for c in result["checks"]] == [1000, 2000, 3000]
    assert all(math.isfinite(c["v_max"]) and c["v_max"] >= 0 for c in result["checks"])
    assert all(c["max_abs_y_m"] == 0.0 for c in result["checks"])
    assert result["n_grains"] == json.loads((path.parent / "bed.json").read_text())["n_grains"]
    assert "v_tol" in rest_check.summary(result)


def test_the_paper_rung_checks_a_stiffened_bed_and_the_quick_tier_its_own(tmp_path):
    stiff = rest_check.bed_folder_of(tmp_path, "walking", "small", rung="f=1 (paper)")
    soft = rest_check.bed_folder_of(tmp_path, "trudging", "small", tier="quick")
    held = rest_check.bed_folder_of(tmp_path, "walking", "small", tier="quick")
    assert (stiff.parent.name, soft.parent.name, held.parent.name) == (
        "stiff_beds", "beds", "rest_beds")
    with pytest.raises(ValueError, match="size"):
        rest_check.bed_folder_of(tmp_path, "walking", "middle", tier="quick")
    with pytest.raises(ValueError, match="--tier or --rung"):
        rest_check.bed_folder_of(tmp_path, "walking", "small")
