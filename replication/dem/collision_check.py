"""The binary-collision check of the contact law at a tier's step, against analytic LAMMPS.

Usage::

    replication collision-check --tier quick
    replication collision-check --tier paper --ladder 0.025 0.05 0.06 0.07

Runs the tier's engine's ``collision.py`` (``yade_scripts/`` or ``lammps_scripts/``) with the
tier's stiffness factor, time step, size classes and damping-fix period, and prints, per pair, the measured restitution, the analytic value of
the unclipped linear spring-dashpot (``../shared/reference/dem.md``:
t_c = pi / sqrt(k_n / m_eff - gamma_n^2 / 4), e_n = exp(-gamma_n t_c / 2)) and the error.
"""
from __future__ import annotations

import json
import math
import subprocess
import tempfile
from pathlib import Path

from replication.dem import engines, tiers
from replication.tables import load_tables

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


#: Initial gaps (fractions of the smaller radius) of the ladder: each starts the contact at
#: another phase within a step, the source of the leapfrog / Verlet dashpot error.
GAP_FRACTIONS = (1e-3, 0.0137, 0.0391)
#: The accuracy the check asks of every pair [-].
TOLERANCE = 0.02


def _spec(tier: str, dt_factor: float | None = None, **extra) -> tuple[dict, str]:
    """The collision spec at ``tier`` (its contacts, its step or ``dt_factor``), its engine."""
    run = tiers.run_specs(load_tables(), "walking", tier)["small"]
    c = run.bed.contact
    dt = c.dt if dt_factor is None else dt_factor * c.time_unit
    spec = {"material": c.material_json(), "law": c.law, "dt": dt,
            "n_size_classes": run.bed.engine.n_size_classes,
            "fixer_period": run.bed.engine.fixer_period, "pairs": list(PAIRS)}
    spec.update(extra)
    return spec, run.engine


def command(engine: str, spec_path: Path, out_dir: Path) -> list[str]:
    """The command that runs the collision scene of ``engine``."""
    e = engines.engine(engine)
    return e.command(e.find()[0], "collision.py", spec_path, out_dir)


def run_spec(spec: dict, engine: str) -> list[dict]:
    """Per-pair results of one collision spec in ``engine``."""
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / "spec.json").write_text(json.dumps(spec))
        subprocess.run(command(engine, Path(tmp) / "spec.json", Path(tmp)), check=True,
                       capture_output=True, timeout=600)
        return json.loads((Path(tmp) / "collision.json").read_text())["results"]


def check(tier: str, engine: str | None = None, **extra) -> list[dict]:
    """Per-pair results of the collision scene at ``tier`` (``extra`` overrides spec fields),
    in ``engine`` (default: the tier's)."""
    spec, tier_engine = _spec(tier, **extra)
    return run_spec(spec, engine or tier_engine)


def ladder(tier: str, dt_factors, engine: str | None = None,
           gap_fractions=GAP_FRACTIONS) -> list[dict]:
    """The restitution error against the step: one row per (dt_factor, gap, pair).

    Each row: ``dt_factor``, ``gap_fraction``, the pair's ``name``, ``e_measured``,
    ``e_analytic``, ``e_relative_error``.
    """
    rows = []
    for f in dt_factors:
        for gap in gap_fractions:
            spec, tier_engine = _spec(tier, dt_factor=f, gap_fraction=gap)
            for r in run_spec(spec, engine or tier_engine):
                rows.append({"dt_factor": f, "gap_fraction": gap, **r})
    return rows


def largest_passing(rows, tolerance: float = TOLERANCE) -> float | None:
    """The largest dt_factor of the ladder whose every pair and phase is within
    ``tolerance`` and every smaller one too (None if the smallest fails)."""
    best = None
    for f in sorted({r["dt_factor"] for r in rows}):
        worst = max(abs(r["e_relative_error"]) for r in rows if r["dt_factor"] == f)
        if not (math.isfinite(worst) and worst <= tolerance):
            break
        best = f
    return best
