"""replication.tables: the paper's numbers load exactly, in SI; malformed files fail in one line.

Every expected value below is typed in from the paper (Table I; the captions of Figs. 6-8; the DEM
paragraph of Sec. Potential Extraplanetary Applications), independently of paper_tables.yaml.
"""

import copy
import math
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from replication.resources import tables_path
from replication.tables import TablesError, load_tables

REPO = Path(__file__).resolve().parent.parent

# Table I, in the paper's units: L [cm] (big, small), D [cm], g [m/s^2], shape,
# masses [kg] (big, small) x3, omegas [deg/s] (big, small) x4.
TABLE_I = {
    "A": ((12.50, 8.08), (15, 15), 3.71, "cylinder",
          ((35.9, 14.9), (42.2, 17.6), (45.7, 19.0)),
          ((14.0, 17.4), (17.0, 21.2), (20.0, 24.9), (23.0, 28.6))),
    "B": ((11.25, 7.50), (14, 14), 1.31, "lug",
          ((30.2, 13.4), (34.9, 15.5), (39.7, 17.6)),
          ((14.0, 17.1), (17.0, 20.8), (20.0, 24.5), (23.0, 28.2))),
    "C": ((11.25, 9.00), (14, 10), 1.31, "lug",
          ((29.3, 13.4), (34.0, 15.5), (38.6, 17.6)),
          ((14.0, 15.6), (17.0, 19.0), (20.0, 22.4), (23.0, 25.7))),
}

# Figs. 6-8: (g [m/s^2], L [m], M [kg], omega [rad/s]) small, big; quoted rho~, g~.
DEM_PAIRS = {
    "walking": ((9.8, 0.0168, 12.7e-6, 6.28), (39.2, 0.0224, 22.4e-6, 10.9), 44.4, 14.8),
    "trudging": ((9.8, 0.0168, 127e-6, 6.28), (39.2, 0.0224, 224e-6, 10.9), 4.44, 14.8),
    "skipping": ((9.8, 0.0168, 42.2e-6, 62.8), (39.2, 0.0224, 75.0e-6, 109.0), 13.4, 0.148),
}


@pytest.fixture(scope="module")
def tables():
    return load_tables()


@pytest.mark.parametrize("key", sorted(TABLE_I))
def test_table1_row_matches_paper(tables, key):
    (Lb, Ls), (Db, Ds), g, shape, masses, omegas = TABLE_I[key]
    row = tables.experiments[key]
    assert row.shape == shape
    assert (row.L_big, row.L_small) == pytest.approx((Lb / 100, Ls / 100), rel=1e-15)
    assert (row.D_big, row.D_small) == pytest.approx((Db / 100, Ds / 100), rel=1e-15)
    assert row.g == g
    assert row.masses == masses
    deg = math.pi / 180
    for got, (wb, ws) in zip(row.omegas, omegas, strict=True):
        assert got == pytest.approx((wb * deg, ws * deg), rel=1e-15)


def test_table1_has_36_combinations_and_288_experiments(tables):
    combos = [c for row in tables.experiments.values() for c in row.driving_combinations()]
    assert len(combos) == 36
    # 36 driving combinations x 4 repetitions x 2 wheels (big and small) = 288
    assert len(combos) * tables.experiment_counts.repetitions * 2 == 288
    assert tables.experiment_counts.experiments == 288


@pytest.mark.parametrize("mode", sorted(DEM_PAIRS))
def test_dem_pair_matches_paper(tables, mode):
    small, big, rho_q, g_q = DEM_PAIRS[mode]
    pair = tables.dem.pairs[mode]
    assert (pair.small.g, pair.small.L, pair.small.M, pair.small.omega) == pytest.approx(small, rel=1e-15)
    assert (pair.big.g, pair.big.L, pair.big.M, pair.big.omega) == pytest.approx(big, rel=1e-15)
    assert pair.rho_tilde_quoted == rho_q
    assert pair.g_tilde_quoted == g_q


def test_dem_material_and_factors_match_paper(tables):
    m = tables.dem.material
    assert (m.density, m.k_n, m.k_t, m.gamma_n, m.mu) == (2500, 16411, 4689, 184835, 0.4)
    assert (m.r_min, m.r_max) == pytest.approx((0.254e-3, 0.381e-3), rel=1e-15)
    assert m.wheel_sphere_diameter == pytest.approx(0.8e-3, rel=1e-15)
    assert m.D == pytest.approx(0.8e-3, rel=1e-15)
    f = tables.dem.pair_factors
    assert (f.g, f.L, f.M, f.omega) == pytest.approx((4, 4 / 3, 16 / 9, 3**0.5), rel=1e-15)


def test_apparatus_claims_and_modelling(tables):
    assert tables.apparatus.spring_force == 66.7
    assert tables.claims.slope_tolerance == 0.03
    assert tables.claims.fig5_power_ratio == 2.45
    assert tables.lug_wheel.arms == 4
    assert tables.lug_wheel.elbow_angle == pytest.approx(150 * math.pi / 180)
    assert tables.modelling.lug_elbow_angle == pytest.approx(30 * math.pi / 180)
    assert tables.modelling.rft_xi == 2.02e6  # 2.02 N/cm^3, Agarwal et al. 2019
    assert set(tables.modelling.dem_tiers) == {"smoke", "quick", "paper", "paper_yade"}
    assert tables.modelling.dem_tiers["paper"].stiffness_factor == 1.0


# ------------------------------------------------------------------------------------------
# Malformed files: one line naming the YAML path, the value and what was expected
# ------------------------------------------------------------------------------------------

RAW = yaml.safe_load(tables_path().read_text())


def _set(doc, path, value):
    node = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _delete(doc, path):
    node = doc
    for key in path[:-1]:
        node = node[key]
    del node[path[-1]]


MALFORMED = [
    # (mutation, expected start of message)
    (lambda d: _set(d, ["experiments", "B", "masses", 1, 0], -3),
     "experiments.B.masses[1][0]: must be > 0 kg, got -3"),
    (lambda d: _set(d, ["experiments", "A", "L", 0], 0), "experiments.A.L[0]: must be > 0 cm, got 0"),
    (lambda d: _set(d, ["experiments", "C", "g"], ".nan"), "experiments.C.g: must be a number in m/s^2"),
    (lambda d: _set(d, ["experiments", "C", "g"], float("inf")), "experiments.C.g: must be a finite number"),
    (lambda d: _set(d, ["experiments", "A", "shape"], "square"), "experiments.A.shape: must be one of"),
    (lambda d: _set(d, ["experiments", "A", "omegas"], [[14.0, 17.4]]), "experiments.A.omegas: must have 4 entries"),
    (lambda d: _set(d, ["experiments", "B", "colour"], "red"), "experiments.B.colour: unknown key"),
    (lambda d: _delete(d, ["experiments", "B", "D"]), "experiments.B.D: missing"),
    (lambda d: _set(d, ["dem", "material", "k_n"], True), "dem.material.k_n: must be a number in N/m, got True"),
    (lambda d: _set(d, ["dem", "pairs", "walking", "big", "M"], "22.4e-6"), "dem.pairs.walking.big.M: must be a number in kg"),
    (lambda d: _set(d, ["dem", "material", "r_max"], 0.2), "dem.material.r_max: must be >= r_min"),
    (lambda d: _set(d, ["dem", "pair_factors", "L"], "four thirds"), "dem.pair_factors.L: must be a number"),
    (lambda d: _set(d, ["units", "experiments", "L"], "mm"), "units.experiments.L: the loader converts from 'cm'"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "quick", "seeds"], [1.5]), "modelling.dem_tiers.quick.seeds[0]: must be an integer"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "quick", "modes", "crawling"], {}),
     "modelling.dem_tiers.quick.modes.crawling: unknown key"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "quick", "modes", "trudging", "seed"], 2),
     "modelling.dem_tiers.quick.modes.trudging.seed: unknown key"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "quick", "modes", "trudging", "stiffness_factor"], -0.02),
     "modelling.dem_tiers.quick.modes.trudging.stiffness_factor: must be > 0"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "quick", "modes", "walking", "rest_hold"], 0),
     "modelling.dem_tiers.quick.modes.walking.rest_hold: must be > 0 sqrt(2 r_min / g), got 0"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "smoke", "rest_hold"], "long"),
     "modelling.dem_tiers.smoke.rest_hold: must be a number in sqrt(2 r_min / g)"),
    (lambda d: _set(d, ["modelling", "dem_tiers", "paper", "settle_stiffness_factor"], 1.0),
     "modelling.dem_tiers.paper.settle_stiffness_factor: must be below stiffness_factor"),
    (lambda d: _delete(d, ["modelling", "rft_xi"]), "modelling.rft_xi: missing"),
    (lambda d: _set(d, ["claims"], [1, 2]), "claims: must be a mapping"),
]


@pytest.mark.parametrize("mutate, expected", MALFORMED, ids=[m[1].split(":")[0] for m in MALFORMED])
def test_malformed_yaml_gives_one_line_error(tmp_path, mutate, expected):
    doc = copy.deepcopy(RAW)
    mutate(doc)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    with pytest.raises(TablesError) as info:
        load_tables(path)
    message = str(info.value)
    assert message.startswith(expected), message
    assert "\n" not in message


@pytest.mark.parametrize("text, expected", [
    ("units: [1, 2\n", "not valid YAML at line"),
    ("a: 1\na: 2\n", "line 2: duplicate key 'a'"),
    ("- just\n- a list\n", "<top level>: must be a mapping"),
])
def test_syntax_errors_are_one_line(tmp_path, text, expected):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(TablesError) as info:
        load_tables(path)
    assert expected in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_file_names_path(tmp_path):
    with pytest.raises(TablesError, match="cannot be read"):
        load_tables(tmp_path / "absent.yaml")


def test_cli_check_tables_valid_and_invalid(tmp_path):
    ok = subprocess.run([sys.executable, "-m", "replication", "check-tables"], cwd=REPO,
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    assert "valid" in ok.stdout and "Pair A M_b/M_s [1] | 2.4094 | 2.3933" in ok.stdout
    doc = copy.deepcopy(RAW)
    doc["experiments"]["B"]["masses"][1][0] = -3
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(doc, sort_keys=False))
    res = subprocess.run([sys.executable, "-m", "replication", "check-tables", str(bad)],
                         cwd=REPO, capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.strip() == "error: experiments.B.masses[1][0]: must be > 0 kg, got -3"
    assert "Traceback" not in res.stderr and res.stdout == ""
