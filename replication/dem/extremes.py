"""Stiff and extreme DEM cases (issue 5): each must finish, stay finite and create no energy.

Cases, each a short run of the bar wheel on a fixed bed (no moving window, so the grains at the
end are the grains at the start less those removed):

- ``stiff_x10``: the small walking test at 10 times the paper's stiffness (f = 10), on the
  soft bed of the numerics tier stiffened to f = 10;
- ``moon_twin``: the scaled twin of the small walking test at Moon gravity, 1.62 m/s^2, with
  the same grains and bar (q = 1.62 / 9.8, r = s = 1: omega' = sqrt(q) omega,
  ``replication.scaling.scaled_twin``);
- ``heavy_trudging``: the small trudging test with 10 times its mass;
- ``fast_skipping``: the small skipping test at 3 times its omega.

The step is the spec's rule (dt = dt_factor sqrt(m_min / k_used), refused beyond the stability
limit), so a stiffer contact gets a smaller step without being told.  Grains that leave the
domain (above ``exit_height_L`` L, behind or ahead of the walls, under the floor) are removed and
counted by the scene.

Energy check (``energy_balance``): no energy may be created.  Between the first sample and the
end, the gain of the grains' potential energy (from the snapshots) plus the wheel's potential and
translational kinetic energy cannot exceed the work of the motor, the integral of P = -omega T_y
(the wheel's spin energy is constant, its omega imposed; friction and dashpots only dissipate).
The grains' kinetic energy at the end is not recorded, which only makes the left side smaller,
so the check is a necessary condition; a numerical blow-up also shows as grains thrown out of the
domain, so the removed fraction is reported with it.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from replication.scaling import scaled_twin

from .assemble import unpack_snapshot
from .specs import WheelRunSpec
from .tiers import run_specs

#: Smoke-sized fixed bed for the extreme cases [units of L].
BED_LENGTH_L = 4.0
BED_DEPTH_L = 0.3
#: The bar starts 1 L from the rear wall; a fixed bed must stop 0.75 L before the front wall.
MOON_G = 1.62  # [m/s^2]
CASES = ("stiff_x10", "moon_twin", "heavy_trudging", "fast_skipping")
#: Cases cheap enough for the test suite.
CHEAP = ("moon_twin", "heavy_trudging", "fast_skipping")
#: Cases in ``data/dem_extremes.nc``: all.  ``build_bed.py`` does not settle a bed at f = 10
#: within its budget (measured: grains still at 0.018 m/s after 1.1e6 steps, 0.16 s; the same at
#: f = 1), so ``stiff_x10`` runs on the numerics tier's soft bed stiffened to f = 10
#: (``yade_scripts/stiffen_bed.py``, x2 per stage).
DATASET_CASES = CASES
#: Stiffness factor of the stiff case [-] (k used / k paper).
STIFF_FACTOR = 10.0


def case_spec(tables, case: str, duration_t_tilde: float = 0.5,
              numerics_tier: str = "smoke") -> WheelRunSpec:
    """The run spec of one extreme case (numerics of ``numerics_tier`` unless the case sets them).

    Parameters
    ----------
    case : str
        One of ``CASES``.
    duration_t_tilde : float
        Run length in units of sqrt(L/g).
    numerics_tier : str
        Tier whose stiffness factor and step factor the case starts from.
    """
    if case not in CASES:
        raise ValueError(f"case: {case!r} is not one of {list(CASES)}")
    mode = {"stiff_x10": "walking", "moon_twin": "walking", "heavy_trudging": "trudging",
            "fast_skipping": "skipping"}[case]
    spec = run_specs(tables, mode, numerics_tier)["small"]
    bed = dataclasses.replace(spec.bed, length_L=BED_LENGTH_L, depth_L=BED_DEPTH_L)
    M, omega = spec.M, spec.omega
    if case == "stiff_x10":
        bed = dataclasses.replace(
            bed, contact=dataclasses.replace(bed.contact, stiffness_factor=STIFF_FACTOR),
            stiffened_from=bed.contact.stiffness_factor)
    elif case == "moon_twin":
        twin = scaled_twin(g=bed.g, L=bed.L, M=M, D=spec.sphere_diameter, omega=omega,
                           q=MOON_G / bed.g, r=1.0, s=1.0)
        bed = dataclasses.replace(bed, g=twin.g)
        M, omega = twin.M, twin.omega
    elif case == "heavy_trudging":
        M = 10.0 * M
    elif case == "fast_skipping":
        omega = 3.0 * omega
    d = float(duration_t_tilde)
    return dataclasses.replace(spec, bed=bed, M=M, omega=omega, window=None,
                               duration_t_tilde=d, snapshot_t_tilde=(0.0, d))


def energy_balance(spec: WheelRunSpec, result: dict) -> dict:
    """Energy gained by grains and wheel against the motor's work, first sample to end [J].

    Parameters
    ----------
    spec : WheelRunSpec
    result : dict
        ``replication.dem.assemble.load_result`` of the run.

    Returns
    -------
    dict
        ``work`` (the motor's), ``grain_potential_gain``, ``wheel_gain``, ``excess`` (the gains
        less the work: must be <= 0) and ``excess_over_work``; ``removed_fraction`` of the grains.
    """
    g, M = spec.bed.g, spec.M
    rho = spec.bed.contact.density
    keys = sorted(result["snaps"], key=float)
    first, last = (unpack_snapshot(result["snaps"][k]) for k in (keys[0], keys[-1]))
    pe = [float((rho * 4.0 / 3.0 * math.pi * s["r"]**3 * g * s["z"]).sum()) for s in (first, last)]
    t, P, z, V = (np.asarray(result[k], float) for k in ("t", "P", "z", "V"))
    t_start = first["t"]
    k0 = int(np.searchsorted(t, t_start - 1e-12))
    work = float(np.sum(P[k0 + 1:] * np.diff(t[k0:])))
    vz = np.gradient(z, t)
    wheel = M * g * (z[-1] - z[k0]) + 0.5 * M * ((V[-1] ** 2 + vz[-1] ** 2) - (V[k0] ** 2 + vz[k0] ** 2))
    grain_gain = pe[1] - pe[0]
    excess = grain_gain + wheel - work
    removed = int(result["meta"]["removed_grains"])
    return {"work": work, "grain_potential_gain": grain_gain, "wheel_gain": float(wheel),
            "excess": float(excess), "excess_over_work": float(excess / abs(work)) if work else float("nan"),
            "removed_fraction": removed / max(1, removed + len(last["z"])),
            "finite": bool(np.all(np.isfinite(P)) and np.all(np.isfinite(z))
                           and np.all(np.isfinite(last["z"])))}
