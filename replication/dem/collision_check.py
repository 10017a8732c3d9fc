"""The binary-collision check of the contact law at a tier's step, against analytic LAMMPS.

Usage::

    python -m replication.dem.collision_check --tier quick

Runs ``yade_scripts/collision.py`` with the tier's stiffness factor, time step, size classes
and damping-fix period, and prints, per pair, the measured restitution, the analytic value of
the unclipped linear spring-dashpot (``../shared/reference/dem.md``:
t_c = pi / sqrt(k_n / m_eff - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2)) and the error.
"""
from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

from replication.dem import runner, tiers
from replication.dem.yade_env import find_yade
from replication.tables import DEM_TIERS, load_tables

#: The pairs of the check: radii [m]; the bar is the walking test's small wheel (12.7e-6 kg).
PAIRS = (
    {"name": "r_min-r_min", "kind": "grain", "r1": 0.254e-3, "r2": 0.254e-3},
    {"name": "r_max-r_max", "kind": "grain", "r1": 0.381e-3, "r2": 0.381e-3},
    {"name": "r_min-r_max", "kind": "grain", "r1": 0.254e-3, "r2": 0.381e-3},
    {"name": "r_min-bar", "kind": "bar", "r1": 0.254e-3, "bar_mass": 12.7e-6, "bar_spheres": 21,
     "sphere_radius": 0.4e-3},
    {"name": "r_max-bar", "kind": "bar", "r1": 0.381e-3, "bar_mass": 12.7e-6, "bar_spheres": 21,
     "sphere_radius": 0.4e-3},
)


def check(tier: str, **extra) -> list[dict]:
    """Per-pair results of ``collision.py`` at ``tier`` (``extra`` overrides spec fields)."""
    run = tiers.run_specs(load_tables(), "walking", tier)["small"]
    c = run.bed.contact
    spec = {"material": c.material_json(), "stiffness_factor": c.stiffness_factor, "dt": c.dt,
            "n_size_classes": run.bed.engine.n_size_classes,
            "fixer_period": run.bed.engine.fixer_period, "pairs": list(PAIRS)}
    spec.update(extra)
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "spec.json").write_text(json.dumps(spec))
        subprocess.run([find_yade(), "-n", "-x", str(runner.SCRIPTS / "collision.py"),
                        str(Path(tmp) / "spec.json"), tmp], check=True, capture_output=True,
                       timeout=600)
        return json.loads((Path(tmp) / "collision.json").read_text())["results"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tier", default="quick", choices=DEM_TIERS)
    args = ap.parse_args(argv)
    res = check(args.tier)
    print(f"tier {args.tier}: dt = {res[0]['dt_s']:.3e} s")
    print("| pair | m_eff [kg] | e measured | e analytic | error | steps per contact |")
    print("|---|---|---|---|---|---|")
    worst = 0.0
    for r in res:
        worst = max(worst, abs(r["e_relative_error"]))
        print(f"| {r['name']} | {r['m_eff_kg']:.4g} | {r['e_measured']:.4f} | "
              f"{r['e_analytic']:.4f} | {100 * r['e_relative_error']:+.2f} % | "
              f"{r['steps_per_contact']:.0f} |")
    print(f"worst |error| = {100 * worst:.2f} % (criterion: 2 %)")
    return 0 if worst <= 0.02 and all(math.isfinite(r["e_measured"]) for r in res) else 1


if __name__ == "__main__":
    sys.exit(main())
