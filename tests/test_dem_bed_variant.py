"""A DEM pair on beds other than its tier's: another depth, or held at rest for another time.

What the spec rules fix: ``bed_depth_L`` replaces the settled bed's depth (in units of L, so the
big test's bed scales with its L) and nothing else; ``rest_hold`` replaces the time the beds are
held at rest, 0 meaning the builder's bed as it is (no hold in the spec at all, so such a bed
keeps the hash of a tier that never held its beds).  Each field tags the dataset's name.
"""
import dataclasses

import pytest

from replication.dem import tiers
from replication.tables import load_tables


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _without_bed_field(spec, **bed_fields):
    """The run's spec as JSON with the named bed fields set to the given values."""
    return dataclasses.replace(spec, bed=dataclasses.replace(spec.bed, **bed_fields)).to_json()


def test_depth_changes_the_bed_depth_only(tables):
    base = tiers.run_specs(tables, "trudging", "quick")
    deep = tiers.run_specs(tables, "trudging", "quick", bed_depth_L=1.3)
    for size in tiers.SIZES:
        assert deep[size].bed.depth_L == 1.3
        assert base[size].bed.depth_L != 1.3
        assert _without_bed_field(deep[size], depth_L=base[size].bed.depth_L) == \
            base[size].to_json()


@pytest.mark.parametrize("hold, expected", [(0.0, None), (2.5, 2.5)])
def test_hold_sets_or_removes_the_rest_hold_only(tables, hold, expected):
    base = tiers.run_specs(tables, "walking", "quick")
    held = tiers.run_specs(tables, "walking", "quick", rest_hold=hold)
    for size in tiers.SIZES:
        assert held[size].bed.rest_hold == expected
        assert _without_bed_field(held[size], rest_hold=base[size].bed.rest_hold) == \
            base[size].to_json()


def test_beds_as_built_are_the_builders_beds_of_the_tier(tables):
    """rest_hold 0 on a tier that holds its beds gives the bed its hold starts from (the
    hold's parent): the same hash as the builder's bed."""
    held = tiers.run_specs(tables, "walking", "quick")
    built = tiers.run_specs(tables, "walking", "quick", rest_hold=0.0)
    for size in tiers.SIZES:
        assert held[size].bed.rest_hold is not None  # the quick tier holds walking's beds
        assert "rest_hold" not in built[size].bed.to_json()
        assert built[size].bed.to_json() == held[size].bed.parent.to_json()
