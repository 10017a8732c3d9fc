"""A DEM pair at a stiffness other than its tier's (do softer contacts cause the miss?).

What physics and the spec rules fix: only the contacts change (k_n, k_t by the factor, the
damping by its square root, so every restitution is kept), the time step follows the tier's
rule dt = dt_factor sqrt(m_min / k_n used), so it scales as 1 / sqrt(f); bed size, duration,
masses and speeds stay those of the tier.
"""
import dataclasses
import math
from pathlib import Path

import pytest

from replication.dem import tiers
from replication.dem.variants import STUDIES
from replication.tables import load_tables

DATA = Path(__file__).resolve().parents[1] / "data"
#: The variant of the test: the quick walking pair's first other stiffness (f = 0.002, below
#: the tier's in paper_tables.yaml).
STUDY = STUDIES["stiffness"]
F_VARIANT = STUDY.values("quick", "walking")[0]


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def test_only_the_contacts_and_the_step_change(tables):
    assert F_VARIANT != tiers.tier_of(tables, "quick", "walking").stiffness_factor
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


@pytest.mark.parametrize("mode", STUDY.modes("quick"))
def test_committed_variant_differs_from_its_pair_only_by_the_contacts(tables, mode,
                                                                     committed_variant_beds):
    """... and by the bed fields its entry names (depth, hold), set to the entry's values."""
    bed_field = {"bed_depth_L": "depth_L", "rest_hold": "rest_hold"}
    for kw in (v.kw for v in STUDY.by_mode("quick")[mode]):
        f = kw["stiffness_factor"]
        beds = committed_variant_beds(tables, mode, "dem_stiffness", **kw)
        for bed_a, bed_b in beds.values():
            c_a, c_b = dict(bed_a.pop("contact")), dict(bed_b.pop("contact"))
            assert c_b.pop("stiffness_factor") == f and c_a.pop("stiffness_factor") != f
            assert c_a == c_b
            for name, value in kw.items():
                if name in bed_field:
                    field = bed_field[name]
                    assert bed_b.pop(field, None) == (value or None) != bed_a.pop(field, None)
            assert bed_a == bed_b
