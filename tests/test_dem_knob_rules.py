"""What each knob of a DEM pair changes in its specs, and nothing else.

What the spec rules fix, knob by knob:

- ``bed_depth_L`` replaces the settled bed's depth (in units of L, so the big test's bed scales
  with its L);
- ``rest_hold`` replaces the time the beds are held at rest, 0 meaning the builder's bed as it is
  (no hold in the spec at all, so such a bed keeps the hash of a tier that never held its beds);
- ``stiffness_factor`` changes the contacts only (k_n, k_t by the factor, the damping by its
  square root, so every restitution is kept), and the time step follows the tier's rule
  dt = dt_factor sqrt(m_min / k_n used), so it scales as 1 / sqrt(f);
- ``duration_t_tilde`` changes the run length, and with it the snapshots (at the quarters of
  the run) and the step count; the longer run's steady window holds whole half turns
  T_half = pi sqrt(g_tilde) after the transient, so its length fixes how many.

Beds, contacts, step, masses and speeds stay those of the tier unless the knob is theirs.
"""
import dataclasses
import math

import pytest

from replication.dem import tiers
from replication.dem.agreement import TRANSIENT_T_TILDE
from replication.dem.variants import STUDIES
from replication.tables import load_tables

#: The stiffness of the test: the quick walking pair's first other f (0.002, below the tier's).
F_VARIANT = STUDIES["stiffness"].values("quick", "walking")[0]
#: The run length of the test: the quick walking pair's longer run.
D_VARIANT = STUDIES["duration"].values("quick", "walking")[0]


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _bed(**fields):
    return lambda run, base: dataclasses.replace(
        run, bed=dataclasses.replace(run.bed, **{k: getattr(base.bed, k) for k in fields}))


#: (knob, value, mode, the spec with the knob's fields put back to the base's).
RULES = [
    ("bed_depth_L", 1.3, "trudging", _bed(depth_L=None)),
    ("rest_hold", 0.0, "walking", _bed(rest_hold=None)),
    ("rest_hold", 2.5, "walking", _bed(rest_hold=None)),
    ("stiffness_factor", F_VARIANT, "walking", _bed(contact=None)),
    ("duration_t_tilde", D_VARIANT, "walking", lambda run, base: dataclasses.replace(
        run, duration_t_tilde=base.duration_t_tilde, snapshot_t_tilde=base.snapshot_t_tilde)),
]


@pytest.mark.parametrize("knob, value, mode, restore", RULES,
                         ids=[f"{k}={v:g}" for k, v, *_ in RULES])
def test_a_knob_changes_its_own_fields_only(tables, knob, value, mode, restore):
    base = tiers.run_specs(tables, mode, "quick")
    varied = tiers.run_specs(tables, mode, "quick", **{knob: value})
    for size in tiers.SIZES:
        assert varied[size].to_json() != base[size].to_json()
        assert restore(varied[size], base[size]).to_json() == base[size].to_json()


def test_depth_sets_the_bed_depth(tables):
    base = tiers.run_specs(tables, "trudging", "quick")
    deep = tiers.run_specs(tables, "trudging", "quick", bed_depth_L=1.3)
    for size in tiers.SIZES:
        assert deep[size].bed.depth_L == 1.3 != base[size].bed.depth_L


@pytest.mark.parametrize("hold, expected", [(0.0, None), (2.5, 2.5)])
def test_hold_sets_or_removes_the_rest_hold(tables, hold, expected):
    held = tiers.run_specs(tables, "walking", "quick", rest_hold=hold)
    for size in tiers.SIZES:
        assert held[size].bed.rest_hold == expected


def test_beds_as_built_are_the_builders_beds_of_the_tier(tables):
    """rest_hold 0 on a tier that holds its beds gives the bed its hold starts from (the
    hold's parent): the same hash as the builder's bed."""
    held = tiers.run_specs(tables, "walking", "quick")
    built = tiers.run_specs(tables, "walking", "quick", rest_hold=0.0)
    for size in tiers.SIZES:
        assert held[size].bed.rest_hold is not None  # the quick tier holds walking's beds
        assert "rest_hold" not in built[size].bed.to_json()
        assert built[size].bed.to_json() == held[size].bed.parent.to_json()


def test_stiffness_scales_the_step_as_one_over_its_root(tables):
    assert F_VARIANT != tiers.tier_of(tables, "quick", "walking").stiffness_factor
    base = tiers.run_specs(tables, "walking", "quick")
    stiff = tiers.run_specs(tables, "walking", "quick", stiffness_factor=F_VARIANT)
    for size in tiers.SIZES:
        b, s = base[size], stiff[size]
        assert s.bed.contact.stiffness_factor == F_VARIANT
        f0 = b.bed.contact.stiffness_factor
        assert s.bed.contact.dt == pytest.approx(b.bed.contact.dt * math.sqrt(f0 / F_VARIANT),
                                                 rel=1e-12)


def test_duration_sets_the_snapshots_and_the_step_count(tables):
    own = tiers.tier_of(tables, "quick", "walking").duration_t_tilde
    assert D_VARIANT > own
    base = tiers.run_specs(tables, "walking", "quick")
    long = tiers.run_specs(tables, "walking", "quick", duration_t_tilde=D_VARIANT)
    for size in tiers.SIZES:
        b, s = base[size], long[size]
        assert s.duration_t_tilde == D_VARIANT
        assert s.snapshot_t_tilde == tuple(q * D_VARIANT for q in (0.25, 0.5, 0.75, 1.0))
        assert s.n_steps == pytest.approx(b.n_steps * D_VARIANT / own, rel=1e-3)


@pytest.mark.parametrize(("mode", "long_k"), [("walking", 2), ("skipping", 12)])
def test_the_longer_window_holds_more_half_turns(tables, mode, long_k):
    pair = tables.dem.pairs[mode]
    # t~ = t sqrt(g / L) and g~ = g / (L omega^2): a half turn, pi / omega, is pi sqrt(g~) in t~
    g_tilde = pair.small.g / (pair.small.L * pair.small.omega**2)
    T_half = math.pi * math.sqrt(g_tilde)
    own = tiers.tier_of(tables, "quick", mode).duration_t_tilde
    (d,) = STUDIES["duration"].values("quick", mode)
    # the window: the last k = max(1, floor((t_end - t_transient) / T_half)) half turns; at the
    # tier's length not one whole half turn follows the transient, so its one reaches back into it
    assert (own - TRANSIENT_T_TILDE[mode]) / T_half < 1
    assert math.floor((d - TRANSIENT_T_TILDE[mode]) / T_half) == long_k
