"""The exact DEM twin: a big test that is its small test with every DEM input rescaled.

With q = g_b / g_s and r = L_b / L_s, lengths scale by r, times by (r/q)^1/2 and masses by
r^3 (the same grain density).  Then every dimensionless group of the scene is the small
test's: d / L, M / m_grain, rho~, g~, k_n L / (M g), gamma_n (L / g)^1/2, dt (g / L)^1/2, the
restitution, and the bed (the small test's own, positions x r).  The twin is the small test's
dynamical system in other units, so its P~(t~), V~(t~), x/L, z/L equal the small test's up to
round-off, which the grains' chaos amplifies once the bar touches the bed.

Tolerance before the first contact: each scaled input carries one rounding (relative 1.1e-16)
and the bar then falls freely while it turns at its imposed omega, integrated by the same
velocity-Verlet steps in both scenes: the dimensionless states differ by the rounding
accumulated over the few thousand steps before contact, about 1e-12 relative.  1e-9 leaves
a margin of a thousand and still fails any input that misses its factor (a factor wrong by
one part in 1e6 moves z/L by more).
"""
import dataclasses
import math

import numpy as np
import pytest

from replication.dem import knobs, runner, tiers
from replication.dem.assemble import load_result
from replication.dem.specs import EngineOptions, SpecError
from replication.tables import load_tables

#: Relative agreement of the dimensionless state before the bar touches the bed [-].
BEFORE_CONTACT_RTOL = 1e-9
#: |P~| and |V~| below which the bar touches nothing [-]: with no contact the torque is the
#: rounding of the spheres' gravity moments about the hub (about 1e-17 M g L), while one
#: contact gives P~ of order 0.1.
NO_CONTACT = 1e-12


def groups(run) -> dict:
    """Every dimensionless group of a run, computed here from its spec's fields."""
    c, b = run.bed.contact, run.bed
    f = c.stiffness_factor
    m_min = c.density * 4.0 / 3.0 * math.pi * c.r_min**3
    k, gamma = c.k_n * f, c.gamma_n * math.sqrt(f)
    dt = c.dt_factor * math.sqrt(m_min / k)
    return {"r_min/L": c.r_min / b.L, "r_max/L": c.r_max / b.L, "d_bar/L": run.sphere_diameter / b.L,
            "M/m_min": run.M / m_min, "rho~": c.density * run.sphere_diameter * b.L**2 / run.M,
            "g~": b.g / (b.L * run.omega**2), "k_n L/(M g)": k * b.L / (run.M * b.g),
            "k_t/k_n": c.k_t / c.k_n, "gamma_n (L/g)^1/2": gamma * math.sqrt(b.L / b.g),
            "dt (g/L)^1/2": dt * math.sqrt(b.g / b.L), "mu": c.mu,
            "F_d/(M g)": run.drawbar_force / (run.M * b.g),
            "bed": (b.length_L, b.depth_L, b.seed), "hub": (run.hub_height_L, run.start_x_L),
            "times": (run.duration_t_tilde, run.sample_interval_t_tilde, *run.snapshot_t_tilde)}


@pytest.mark.parametrize("mode", ["walking", "trudging", "skipping"])
def test_the_exact_twin_keeps_every_dimensionless_group(mode):
    tier = "paper"
    pair = tiers.run_specs(load_tables(), mode, tier, twin="exact")
    small, twin = groups(pair["small"]), groups(pair["big"])
    for name, value in small.items():
        assert twin[name] == pytest.approx(value, rel=1e-12), name
    assert pair["big"].bed.parent == pair["small"].bed  # its bed is the small test's, rescaled
    paper = tiers.run_specs(load_tables(), mode, tier)["big"]
    assert (pair["big"].bed.g, pair["big"].bed.L) == (paper.bed.g, paper.bed.L)


def test_the_law_similar_twin_keeps_the_laws_groups_not_the_grains():
    """k_n / (rho_s g d^2), gamma_n (d / g)^1/2 and the restitution as the small test's; the
    grains as the paper's big test's, so d / L is 1 / r of the small test's."""
    pair = tiers.run_specs(load_tables(), "walking", "paper", twin="law-similar")
    paper = tiers.run_specs(load_tables(), "walking", "paper")["big"]
    s, b = pair["small"], pair["big"]

    def law_groups(run):
        c, g, d = run.bed.contact, run.bed.g, 2 * run.bed.contact.r_min
        m = c.density * 4.0 / 3.0 * math.pi * c.r_min**3
        return (c.k_n / (c.density * g * d**2), c.gamma_n * math.sqrt(d / g),
                c.gamma_n / math.sqrt(c.k_n / m))

    assert law_groups(b) == pytest.approx(law_groups(s), rel=1e-12)
    assert (b.M, b.sphere_diameter, b.bed.contact.r_min) == (paper.M, paper.sphere_diameter,
                                                             paper.bed.contact.r_min)
    assert b.bed.contact.r_min / b.bed.L == pytest.approx(
        s.bed.contact.r_min / s.bed.L * s.bed.L / b.bed.L, rel=1e-12)


def test_an_exact_twin_on_a_yade_tier_is_refused():
    """Only LAMMPS beds are engine-neutral files that can be rescaled."""
    with pytest.raises(SpecError, match="bed.scaled_from: an engine-neutral LAMMPS bed"):
        tiers.run_specs(load_tables(), "walking", "quick", twin="exact")


def test_a_scaled_bed_with_contacts_off_its_factor_is_refused():
    bed = tiers.run_specs(load_tables(), "walking", "paper", twin="exact")["big"].bed
    wrong = dataclasses.replace(bed.contact, k_n=bed.contact.k_n * (1 + 1e-6))
    with pytest.raises(SpecError, match="scaled_from"):
        dataclasses.replace(bed, contact=wrong)


def test_twin_knobs_name_their_datasets():
    assert knobs.dataset_path("d", "walking", "paper", twin="exact").name == \
        "dem_walking_twin_paper.nc"
    assert knobs.dataset_path("d", "trudging", "paper", seed=2, twin="law-similar").name == \
        "dem_trudging_seed2_lawsim_paper.nc"
    with pytest.raises(ValueError, match="twin"):
        knobs.set_knobs({"twin": "approximate"})


@pytest.fixture(scope="module")
def smoke_twin(lammps, tmp_path_factory):
    """The smoke walking pair in LAMMPS with its big test the exact twin, run (beds too)."""
    version = lammps[1]
    base = {}
    for size, r in tiers.run_specs(load_tables(), "walking", "smoke").items():
        bed = dataclasses.replace(r.bed, engine=EngineOptions(name="lammps", version=version),
                                  rest_hold=1.0)
        base[size] = dataclasses.replace(r, bed=bed)
    pair = knobs.apply(base, {"twin": "exact"})
    data = tmp_path_factory.mktemp("twin_data")
    paths = runner.run_all([pair["small"], pair["big"]], data, workers=2, progress=False,
                           log=lambda m: None)
    return pair, [load_result(p) for p in paths]


def dimensionless(run, res) -> dict:
    L, g, M = run.bed.L, run.bed.g, run.M
    return {"t~": res["t"] / math.sqrt(L / g), "x/L": res["x"] / L, "z/L": res["z"] / L,
            "V~": res["V_mean"] / math.sqrt(L * g), "P~": res["P"] / (M * g * math.sqrt(L * g))}


@pytest.mark.lammps
def test_the_exact_twin_equals_its_small_test_until_the_grains_part_them(smoke_twin,
                                                                      record_property):
    (pair, (res_s, res_b)) = smoke_twin
    s, b = dimensionless(pair["small"], res_s), dimensionless(pair["big"], res_b)
    assert len(s["t~"]) == len(b["t~"])
    np.testing.assert_allclose(b["t~"], s["t~"], rtol=1e-12)
    touch = np.flatnonzero(np.abs(s["P~"]) > NO_CONTACT)
    assert touch.size, "the bar never touched the bed"
    first = int(touch[0])
    assert first >= 1, "the bar touched the bed before its first sample"
    assert np.all(np.abs(b["P~"][:first]) <= NO_CONTACT)  # no contact in the twin either
    assert abs(b["P~"][first]) > NO_CONTACT  # and it touches at the same sample
    for name in ("x/L", "z/L"):
        np.testing.assert_allclose(b[name][:first], s[name][:first], rtol=BEFORE_CONTACT_RTOL,
                                   err_msg=name)
    np.testing.assert_allclose(b["V~"][:first], s["V~"][:first], rtol=0, atol=NO_CONTACT,
                               err_msg="V~")
    scale = np.max(np.abs(s["P~"]))
    apart = np.flatnonzero(np.abs(b["P~"] - s["P~"]) > 1e-3 * scale)
    parted = float(s["t~"][apart[0]]) if apart.size else math.inf
    record_property("first_contact_t_tilde", float(s["t~"][first]))
    record_property("parted_t_tilde", parted)
    print(f"first contact at t~ = {s['t~'][first]:.4g}; P~ parts by 1e-3 of its peak at "
          f"t~ = {parted:.4g}")
    assert parted >= s["t~"][first]
