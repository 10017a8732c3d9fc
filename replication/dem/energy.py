"""The energy check of a DEM run: no energy may be created.

Between the first sample and the end, the gain of the grains' potential energy (from the
snapshots) plus the wheel's potential and translational kinetic energy cannot exceed the work of
the motor, the integral of P = -omega T_y (the wheel's spin energy is constant, its omega
imposed; friction and dashpots only dissipate).  The grains' kinetic energy at the end is not
recorded, which only makes the left side smaller, so the check is a necessary condition; a
numerical blow-up also shows as grains thrown out of the domain, so the removed fraction is
reported with it.  Used by the extreme cases (``replication.dem.extremes``).
"""
from __future__ import annotations

import math

import numpy as np

from .assemble import unpack_snapshot
from .specs import WheelRunSpec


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
