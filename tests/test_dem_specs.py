"""DEM specs, tiers and the time-step rule (no YADE needed)."""
import math

import pytest

from replication.dem import specs, tiers
from replication.tables import load_tables


@pytest.fixture(scope="module")
def tables():
    return load_tables()


def _contact(**kw):
    base = dict(density=2500.0, k_n=16411.0, k_t=4689.0, gamma_n=184835.0, gamma_t=0.0, mu=0.4,
                r_min=0.254e-3, r_max=0.381e-3, stiffness_factor=1.0, dt_factor=0.025)
    base.update(kw)
    return specs.ContactSpec(**base)


def test_time_unit_matches_reference():
    # dem.md: sqrt(m_min / k_n) = 3.23e-6 s for the paper's contacts
    assert _contact().time_unit == pytest.approx(3.23e-6, rel=2e-3)


def test_softening_scales_step_by_inverse_sqrt_f():
    assert _contact(stiffness_factor=0.01).dt == pytest.approx(10 * _contact().dt, rel=1e-12)


def test_too_large_step_is_refused_with_the_limit():
    m_min = 2500 * 4 / 3 * math.pi * 0.254e-3**3
    limit = 0.1 * math.sqrt(2 * m_min / 16411.0)  # STABILITY_SAFETY * sqrt(2 m_min / k)
    with pytest.raises(specs.SpecError) as err:
        _contact(dt_factor=0.5)
    msg = str(err.value)
    assert "contact.dt_factor" in msg and f"{limit:.3e}" in msg


def test_bad_field_named():
    with pytest.raises(specs.SpecError, match="contact.density"):
        _contact(density=-1.0)


def test_pair_inputs_scale_as_the_paper(tables):
    for mode in tiers.MODES:
        r = tiers.run_specs(tables, mode, "quick")
        s, b = r["small"], r["big"]
        assert b.bed.g / s.bed.g == pytest.approx(4.0)
        assert b.bed.L / s.bed.L == pytest.approx(4 / 3)
        assert b.M / s.M == pytest.approx(16 / 9, rel=0.01)
        assert b.omega / s.omega == pytest.approx(math.sqrt(3), rel=0.01)
        assert (s.n_spheres, b.n_spheres) == (21, 28)
        # the big bed is the small one scaled by r = 4/3 in units of L: same numbers of L
        assert (s.bed.length_L, s.bed.depth_L) == (b.bed.length_L, b.bed.depth_L)


def test_hash_is_stable_and_sensitive(tables):
    a = tiers.run_specs(tables, "walking", "quick")["small"]
    b = tiers.run_specs(tables, "walking", "quick")["small"]
    c = tiers.run_specs(tables, "trudging", "quick")["small"]
    assert a.hash == b.hash != c.hash
    # modes with the same g, L and tier numbers share a bed: every mode at the smoke tier; at
    # the quick tier walking's bed is trudging's or skipping's once it has their contacts, depth
    # and hold (the tier chooses these per mode)
    smoke = {m: tiers.run_specs(tables, m, "smoke")["small"].bed.hash for m in tiers.MODES}
    assert len(set(smoke.values())) == 1
    for other in ("trudging", "skipping"):
        d = tiers.run_specs(tables, other, "quick")["small"]
        like = tiers.run_specs(tables, "walking", "quick",
                               stiffness_factor=d.bed.contact.stiffness_factor,
                               bed_depth_L=d.bed.depth_L, rest_hold=d.bed.rest_hold or 0.0)
        assert like["small"].bed == d.bed
        assert like["small"].bed.hash == d.bed.hash


def test_paper_yade_tier_runs_the_papers_contacts_on_stiffened_beds(tables):
    t = tables.modelling.dem_tiers["paper_yade"]
    for mode in tiers.MODES:
        for run in tiers.run_specs(tables, mode, "paper_yade").values():
            assert run.bed.contact.stiffness_factor == 1.0
            assert run.bed.stiffened_from == t.settle_stiffness_factor < 1.0
            assert run.bed.parent.contact.stiffness_factor == t.settle_stiffness_factor
    for tier in ("smoke", "quick", "paper"):  # these settle at their own contacts
        assert tiers.run_specs(tables, "walking", tier)["small"].bed.stiffened_from is None


def test_paper_tier_is_lammps_at_the_papers_contacts(tables):
    """The paper tier runs the paper's engine and law exactly (f = 1, the paper's k and gamma)."""
    for mode in tiers.MODES:
        for run in tiers.run_specs(tables, mode, "paper").values():
            assert run.engine == "lammps" and run.scene_kind == "lammps_runs"
            assert run.bed.contact.stiffness_factor == 1.0
            assert run.bed.contact.k_n == 16411.0 and run.bed.contact.gamma_n == 184835.0
            assert run.to_json()["bed"]["engine"] == {"name": "lammps", "version": "20210929"}
            assert run.duration_t_tilde >= 30.0
    assert len(tables.modelling.dem_tiers["paper"].seeds) >= 2


def test_engine_and_release_are_hashed_and_old_specs_map_back(tables):
    """Every DEM spec names its engine and release, so another engine or release is another
    run; legacy_spec gives back the spec as it was written before (YADE's engine as its options
    alone), the rule by which committed datasets are carried across."""
    import dataclasses

    from replication.datasets import legacy_spec
    from replication.dem.specs import YADE_RELEASE, EngineOptions

    run = tiers.run_specs(tables, "walking", "quick")["small"]
    assert run.to_json()["bed"]["engine"] == {"name": "yade", "version": YADE_RELEASE,
                                              "n_size_classes": 8, "fixer_period": 5}
    assert legacy_spec(run.to_json())["bed"]["engine"] == {"n_size_classes": 8,
                                                           "fixer_period": 5}
    lam = dataclasses.replace(run, bed=dataclasses.replace(
        run.bed, engine=EngineOptions(name="lammps", version="20210929")))
    assert lam.hash != run.hash and lam.bed.hash != run.bed.hash
    newer = dataclasses.replace(lam, bed=dataclasses.replace(
        lam.bed, engine=EngineOptions(name="lammps", version="20230802")))
    assert newer.hash != lam.hash
    other_yade = dataclasses.replace(run, bed=dataclasses.replace(
        run.bed, engine=EngineOptions(version="2024.01")))
    assert other_yade.hash != run.hash
