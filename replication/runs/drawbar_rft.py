"""Drawbar-pull scaling (Eq. 9) in the RFT model: a Pair B lug wheel and its (1/6, 2, 3) twin.

The paper proposes, and leaves to future work, the scaling with a constant backward drawbar force
F_d (Eq. 9): the twin (q g, r L, s M, s r^-2 D, q^1/2 r^-1/2 omega, s q F_d) of a test shares
every dimensionless input, F_d/(M g) included, so <P~> and <V~> against F_d/(M g) should be one
curve. Here the base test is the small wheel of Table I Pair B (second mass and speed pair) and
the twin has (q, r, s) = (1/6, 2, 3): a sixth of the gravity (the Moon's over the Earth's), a
wheel twice as long and three times as heavy, in the same grains, so its RFT constant is q xi
(Eq. 7).

The pull runs from 0 to just below the stall pull, found by bisection on the base wheel as the
largest F_d/(M g) at which <V~> stays positive: past it a rate-independent medium cannot hold the
wheel and it is dragged backward without bound, which no steady mean describes.

Output: ``data/drawbar_scaling.nc`` (dims ``size`` = base, twin and ``pull``), with <P~>, <V~>,
their dimensional means and the twin-against-base discrepancy.

Reproduce: ``python -m replication figure drawbar``. Cost: about half a minute on one core.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

import rft_model
from replication.context import RunContext
from replication.datasets import code_fingerprint, ensure_dataset
from replication.runs.table1_rft import LUG
from replication.scaling import Locomotor

# Parameters
PAIR, MASS_PAIR, OMEGA_PAIR = "B", 1, 1  # Table I Pair B, second mass and speed pairs (0-based)
TWIN_FACTORS = (1 / 6, 2.0, 3.0)  # (q, r, s); q = 1/6 is the Moon's gravity over the Earth's
PULL_POINTS = 11  # F_d/(M g) values from 0 to PULL_MARGIN x stall
PULL_MARGIN = 0.95  # stay below the stall pull, where <V> -> 0 and relative errors diverge
STALL_BRACKET = (0.0, 16.0)  # F_d/(M g) bracket searched for the stall pull
STALL_RTOL = 0.01  # bisection tolerance on the stall pull
NUMERICS = LUG  # the converged settings of Fig. 4's lug runs
OUTPUT = "drawbar_scaling.nc"


def base_locomotor(tables) -> Locomotor:
    """The small Pair B wheel of the chosen driving combination, with the default xi."""
    row = tables.experiments[PAIR]
    return Locomotor(g=row.g, L=row.L_small, M=row.masses[MASS_PAIR][1], D=row.D_small,
                     omega=row.omegas[OMEGA_PAIR][1], xi=tables.modelling.rft_xi)


def run_pulls(loco: Locomotor, pulls: np.ndarray) -> xr.Dataset:
    """One RFT batch of ``loco`` at each F_d/(M g) in ``pulls``."""
    pulls = np.asarray(pulls, float)
    wheels = [rft_model.Wheel.lug(L=loco.L, D=loco.D) for _ in pulls]
    return rft_model.simulate_batch(
        wheels, mass=loco.M, gravity=loco.g, omega=loco.omega, xi=loco.xi,
        drawbar=list(pulls * loco.M * loco.g), **NUMERICS)


def stall_pull(loco: Locomotor) -> float:
    """The largest F_d/(M g) at which the steady <V~> is still positive (bisection)."""
    lo, hi = STALL_BRACKET
    if run_pulls(loco, [hi])["V_tilde_mean"].item() > 0:
        raise RuntimeError(f"the wheel still moves forward at F_d/(M g) = {hi}; widen STALL_BRACKET")
    while hi - lo > STALL_RTOL * max(hi, 1e-12):
        mids = np.linspace(lo, hi, 4)[1:-1]  # two trial pulls per batch
        v = run_pulls(loco, mids)["V_tilde_mean"].values
        forward = mids[v > 0]
        backward = mids[v <= 0]
        lo = forward.max() if forward.size else lo
        hi = backward.min() if backward.size else hi
    return lo


def compute(tables) -> tuple[xr.Dataset, str, str]:
    """Run base and twin over the pull range and assemble the dataset."""
    base = base_locomotor(tables)
    twin = base.twin(*TWIN_FACTORS)
    stall = stall_pull(base)
    pulls = np.linspace(0.0, PULL_MARGIN * stall, PULL_POINTS)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", rft_model.RFTValidityWarning)
        runs = [run_pulls(loco, pulls) for loco in (base, twin)]
    sizes = ("base", "twin")

    def stack(name):
        return np.stack([r[name].values for r in runs])

    data = {}
    for name, units, long_name in (
        ("P_tilde_mean", "1", "steady mean P / (M g sqrt(L g))"),
        ("V_tilde_mean", "1", "steady mean V / sqrt(L g)"),
        ("P_mean", "W", "steady mean motor power"),
        ("V_mean", "m s-1", "steady mean forward velocity"),
        ("valid", "1", "1 if the RFT run raised no validity warning"),
    ):
        data[name] = (("size", "pull"), stack(name), {"units": units, "long_name": long_name})
    inputs = {"g": "m s-2", "L": "m", "M": "kg", "D": "m", "omega": "rad s-1", "xi": "N m-3"}
    for name, units in inputs.items():
        data[name] = (("size",), [base[name], twin[name]], {"units": units})
    data["drawbar"] = (("size", "pull"), np.stack([pulls * loco.M * loco.g for loco in (base, twin)]),
                       {"units": "N", "long_name": "backward drawbar force F_d"})
    P, V = data["P_tilde_mean"][1], data["V_tilde_mean"][1]
    data["P_tilde_rel_diff"] = (("pull",), P[1] / P[0] - 1.0,
                                {"units": "1", "long_name": "twin / base - 1 of <P~>"})
    data["V_tilde_rel_diff"] = (("pull",), V[1] / V[0] - 1.0,
                                {"units": "1", "long_name": "twin / base - 1 of <V~>"})
    ds = xr.Dataset(data, coords={
        "size": ("size", list(sizes), {"units": "1"}),
        "pull": ("pull", pulls, {"units": "1", "long_name": "F_d / (M g)"}),
    })
    ds.attrs.update({
        "stall_pull": stall,
        "twin_q": TWIN_FACTORS[0], "twin_r": TWIN_FACTORS[1], "twin_s": TWIN_FACTORS[2],
        "validity_warnings": len(caught),
        "base_test": f"Table I Pair {PAIR}, small wheel, mass pair {MASS_PAIR + 1}, "
                     f"speed pair {OMEGA_PAIR + 1}",
    })
    return ds, "Drawbar-pull scaling (Eq. 9) in RFT: Pair B lug wheel and its (1/6, 2, 3) twin", (
        f"rft_model {rft_model.__version__}")


def spec(tables) -> dict:
    """Everything the dataset depends on, and the code that produces it."""
    base = base_locomotor(tables)
    return {
        "kind": "drawbar_scaling_rft",
        "base": {k: base[k] for k in ("g", "L", "M", "D", "omega", "xi")},
        "twin_factors": TWIN_FACTORS,
        "pull_points": PULL_POINTS, "pull_margin": PULL_MARGIN, "stall_bracket": STALL_BRACKET,
        "stall_rtol": STALL_RTOL, "numerics": NUMERICS,
        "code": code_fingerprint("rft_model", __file__),
    }


def produce(ctx: RunContext) -> list:
    """Produce (or reuse) ``data/drawbar_scaling.nc``."""
    path = ctx.data_dir / OUTPUT
    return [ensure_dataset(path, spec(ctx.tables), lambda: compute(ctx.tables),
                           force=ctx.force, log=ctx.log)]
