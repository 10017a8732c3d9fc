"""Binary head-on collisions in YADE against the analytic LAMMPS restitution (dem.md).

Analytic (linear spring-dashpot, not clipped): w0^2 = k_n / m_eff,
t_c = pi / sqrt(w0^2 - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2); the softened law keeps
k_n / m_eff and gamma_n^2 in the same ratio, so the expected e_n are the paper's.
"""
import json
import math
import shutil
import subprocess
from pathlib import Path

import pytest

from replication.dem import tiers
from replication.tables import load_tables

pytestmark = pytest.mark.yade
SCRIPT = Path(__file__).resolve().parents[1] / "yade_scripts" / "collision.py"
RHO, KN, GN = 2500.0, 16411.0, 184835.0  # kg/m^3, N/m, 1/s (the paper)


def mass(r):
    return RHO * 4 / 3 * math.pi * r**3


def e_lammps(m_eff):
    t_c = math.pi / math.sqrt(KN / m_eff - GN**2 / 4)
    return math.exp(-GN * t_c / 2)


PAIRS = [
    {"name": "rmin-rmin", "kind": "grain", "r1": 0.254e-3, "r2": 0.254e-3},
    {"name": "rmax-rmax", "kind": "grain", "r1": 0.381e-3, "r2": 0.381e-3},
    {"name": "rmin-rmax", "kind": "grain", "r1": 0.254e-3, "r2": 0.381e-3},
    {"name": "rmin-bar", "kind": "bar", "r1": 0.254e-3, "bar_mass": 12.7e-6, "bar_spheres": 21,
     "sphere_radius": 0.4e-3},
    {"name": "rmax-bar", "kind": "bar", "r1": 0.381e-3, "bar_mass": 12.7e-6, "bar_spheres": 21,
     "sphere_radius": 0.4e-3},
]
# dem.md's table: 0.507, 0.266, 0.425, 0.377, 0.135
TABLE = {"rmin-rmin": 0.507, "rmax-rmax": 0.266, "rmin-rmax": 0.425, "rmin-bar": 0.377,
         "rmax-bar": 0.135}


def m_eff(p):
    m1 = mass(p["r1"])
    m2 = p["bar_mass"] if p["kind"] == "bar" else mass(p["r2"])
    return m1 * m2 / (m1 + m2)


def run(tmp_path, tier, undamped=False):
    if shutil.which("yade") is None:
        pytest.skip("yade not installed (apt-get install yade)")
    run_spec = tiers.run_specs(load_tables(), "walking", tier)["small"]
    c = run_spec.bed.contact
    spec = {"material": c.material_json(), "law": c.law, "dt": c.dt,
            "n_size_classes": run_spec.bed.engine.n_size_classes,
            "fixer_period": run_spec.bed.engine.fixer_period, "pairs": PAIRS,
            "undamped": undamped}
    (tmp_path / "spec.json").write_text(json.dumps(spec))
    subprocess.run(["yade", "-n", "-x", str(SCRIPT), str(tmp_path / "spec.json"), str(tmp_path)],
                   check=True, capture_output=True, timeout=300)
    return {r["name"]: r for r in json.loads((tmp_path / "collision.json").read_text())["results"]}


def test_analytic_values_match_reference_table():
    for p in PAIRS:
        assert e_lammps(m_eff(p)) == pytest.approx(TABLE[p["name"]], abs=1e-3)


@pytest.mark.parametrize("tier", ["quick"])
def test_restitution_within_2_percent(tmp_path, tier):
    res = run(tmp_path, tier)
    for p in PAIRS:
        e = res[p["name"]]["e_measured"]
        assert e == pytest.approx(e_lammps(m_eff(p)), rel=0.02), p["name"]


def test_undamped_frictionless_conserves_energy(tmp_path):
    res = run(tmp_path, "quick", undamped=True)
    for name, r in res.items():
        assert abs(r["kinetic_energy_relative_change"]) < 1e-4, name
