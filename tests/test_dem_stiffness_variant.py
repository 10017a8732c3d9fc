"""A DEM pair at a stiffness other than its tier's (issue 4: do softer contacts cause the miss?).

What physics and the spec rules fix: only the contacts change (k_n, k_t by the factor, the
damping by its square root, so every restitution is kept), the time step follows the tier's
rule dt = dt_factor sqrt(m_min / k_n used), so it scales as 1 / sqrt(f); bed size, duration,
masses and speeds stay those of the tier.
"""
import dataclasses
import math

import pytest

from replication.dem import launch, tiers
from replication.runs import dem_pairs
from replication.tables import load_tables

#: The variant of the test: ten times the quick walking tier's f = 0.002 (paper_tables.yaml).
F_VARIANT = 0.02


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def test_only_the_contacts_and_the_step_change(tables):
    base = tiers.run_specs(tables, "walking", "quick")
    stiff = tiers.run_specs(tables, "walking", "quick", stiffness_factor=F_VARIANT)
    for size in tiers.SIZES:
        b, s = base[size], stiff[size]
        assert s.bed.contact.stiffness_factor == F_VARIANT
        f0 = b.bed.contact.stiffness_factor
        assert s.bed.contact.dt == pytest.approx(b.bed.contact.dt * math.sqrt(f0 / F_VARIANT),
                                                 rel=1e-12)
        same = dataclasses.replace(s, bed=dataclasses.replace(s.bed, contact=b.bed.contact))
        assert same.to_json() == b.to_json()
        assert s.to_json() != b.to_json()


def test_dataset_name_carries_the_factor():
    assert dem_pairs.dataset_path("d", "walking", "quick", stiffness_factor=0.02).name == \
        "dem_walking_f0.02_quick.nc"
    assert dem_pairs.dataset_path("d", "walking", "quick", seed=2, stiffness_factor=0.02).name \
        == "dem_walking_seed2_f0.02_quick.nc"


@pytest.mark.parametrize("bad", [0.0, -0.02, float("nan"), float("inf")])
def test_bad_factor_names_the_field(tables, bad):
    with pytest.raises(ValueError, match="stiffness_factor"):
        tiers.run_specs(tables, "walking", "quick", stiffness_factor=bad)


def test_launch_refuses_a_bad_factor_before_running_anything(tmp_path, capsys):
    assert launch.main(["--tier", "smoke", "--stiffness", "-1", "--data-dir", str(tmp_path)]) == 2
    assert "--stiffness" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
