"""Predicting a wheel in low gravity from an Earth test: the paper's scaling against reduced weight.

A common way to test a planetary wheel on Earth is the "reduced-weight" test: the target wheel,
at its own speed, loaded so that its weight on Earth equals its weight in the target gravity
(M_rw = M g_target / g_earth), and its sinkage, <P> and <V> taken as the target's. It gets the
grains wrong: in the target gravity the grains are weaker too (Eq. 7, xi = rho g xi_hat), so the
dimensionless inputs xi D L^2/(M g) and g/(L omega^2) both differ between the two tests.

The paper's scaling (Sec. Potential Extraplanetary Applications) holds every dimensionless input
instead. Holding the wheel itself (r = 1 and, from D' = s r^-2 D with the same width, s = 1), the
Earth twin has the same mass and omega' = q^1/2 omega with q = g_earth / g_target; the target's
means are then <P> = <P'> / q^3/2 and <V> = <V'> / q^1/2, and its sinkage is the twin's (r = 1).

Both predictions are compared here with the target run directly, in the RFT model, for two Table
I wheels (the big wheels of Pair A, a cylinder, and Pair B, a lug wheel, at their first mass and
speed pairs) on Mars (3.71 m/s^2) and the Moon (1.62 m/s^2). Each target carries the weight of
its Table I test, M = M_table g_table / g_target (Pair A's table gravity is Mars's, so its Mars
target is its Table I test), which keeps the loads within those of the experiments. Sinkage is
the steady mean depth of the wheel's lowest point below the free surface.

Output: ``data/gravity_transfer_rft.nc`` (dims ``wheel``, ``gravity``, ``method``).
Reproduce: ``python -m replication figure gravity``. Cost: about a minute on one core.
"""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

import rft_model
from replication.context import RunContext
from replication.datasets import code_fingerprint, ensure_dataset
from replication.runs.table1_rft import CYLINDER, LUG
from replication.scaling import Locomotor

# Parameters
EARTH_G = 9.81  # m/s^2, the lab's ambient gravity (acts on wheel and grains)
TARGET_GRAVITIES = {"Mars": 3.71, "Moon": 1.62}  # m/s^2
WHEELS = {"A": "cylinder", "B": "lug"}  # Table I pair -> shape; big wheel, first mass/speed pair
METHODS = ("target", "reduced_weight", "scaled_twin")
NUMERICS = {"cylinder": CYLINDER, "lug": LUG}  # the converged settings of Fig. 4's runs
OUTPUT = "gravity_transfer_rft.nc"


def target_locomotor(tables, pair: str, g_target: float) -> Locomotor:
    """The big wheel of ``pair`` (first mass and speed pair) in ambient gravity ``g_target``.

    Its mass gives it the weight of its Table I test, M = M_table g_table / g_target. The grains'
    RFT constant follows the ambient gravity (Eq. 7): xi = xi_earth g / g_earth, with xi_earth the
    package's default (``modelling.rft_xi``).
    """
    row = tables.experiments[pair]
    xi_earth = tables.modelling.rft_xi
    mass = row.masses[0][0] * row.g / g_target
    return Locomotor(g=g_target, L=row.L_big, M=mass, D=row.D_big,
                     omega=row.omegas[0][0], xi=xi_earth * g_target / EARTH_G)


def earth_tests(target: Locomotor) -> dict[str, Locomotor]:
    """The two Earth tests that claim to predict ``target``."""
    q = EARTH_G / target.g
    reduced = Locomotor(g=EARTH_G, L=target.L, M=target.M * target.g / EARTH_G, D=target.D,
                        omega=target.omega, xi=target.xi * q)
    return {"reduced_weight": reduced, "scaled_twin": target.twin(q, 1.0, 1.0)}


def lowest_point_depth(wheel: rft_model.Wheel, ds: xr.Dataset) -> np.ndarray:
    """Depth [m] of the wheel's lowest point below z = 0 at every step of one run.

    The wheel turns by theta about +y: a profile point (x, z) relative to the hub is at
    (x cos theta + z sin theta, -x sin theta + z cos theta).
    """
    pts = np.concatenate([wheel.a, wheel.b])
    theta = ds["theta"].values[:, None]
    z_rel = -pts[None, :, 0] * np.sin(theta) + pts[None, :, 1] * np.cos(theta)
    return -(ds["z"].values + z_rel.min(axis=1))


def _steady_mean_depth(wheel, ds) -> float:
    depth = lowest_point_depth(wheel, ds)
    steps = int(ds.attrs["steps_per_period"])
    start = int(ds.attrs["discard_periods"]) * steps
    return float(depth[start:].mean())


def run_one(loco: Locomotor, shape: str) -> dict[str, float]:
    """<P> [W], <V> [m/s] and sinkage [m] of one RFT run."""
    wheel = getattr(rft_model.Wheel, shape)(L=loco.L, D=loco.D)
    with warnings.catch_warnings():  # recorded in the dataset's `valid` instead
        warnings.simplefilter("ignore", rft_model.RFTValidityWarning)
        ds = rft_model.simulate(wheel, mass=loco.M, gravity=loco.g, omega=loco.omega,
                                xi=loco.xi, **NUMERICS[shape])
    return {"P": ds.attrs["P_mean"], "V": ds.attrs["V_mean"],
            "sinkage": _steady_mean_depth(wheel, ds), "valid": float(ds.attrs["valid"])}


def compute(tables) -> tuple[xr.Dataset, str, str]:
    """Run every target and both Earth tests; convert each Earth test into its prediction."""
    pairs, places = list(WHEELS), list(TARGET_GRAVITIES)
    shape3 = (len(pairs), len(places), len(METHODS))
    out = {k: np.zeros(shape3) for k in ("P", "V", "sinkage", "valid")}
    lab = {k: np.zeros(shape3) for k in ("g", "M", "omega", "xi")}
    for i, pair in enumerate(pairs):
        for j, place in enumerate(places):
            target = target_locomotor(tables, pair, TARGET_GRAVITIES[place])
            tests = {"target": target, **earth_tests(target)}
            q = EARTH_G / target.g
            for k, method in enumerate(METHODS):
                loco = tests[method]
                res = run_one(loco, WHEELS[pair])
                if method == "scaled_twin":  # back to the target: <P> = <P'>/q^3/2, <V> = <V'>/q^1/2
                    res = {**res, "P": res["P"] / q**1.5, "V": res["V"] / q**0.5}
                for name in out:
                    out[name][i, j, k] = res[name]
                for name in lab:
                    lab[name][i, j, k] = loco[name]
    dims = ("wheel", "gravity", "method")
    data = {
        "P": (dims, out["P"], {"units": "W", "long_name": "predicted steady mean power of the target"}),
        "V": (dims, out["V"], {"units": "m s-1", "long_name": "predicted steady mean velocity of the target"}),
        "sinkage": (dims, out["sinkage"], {"units": "m", "long_name": "predicted steady mean depth of the lowest point"}),
        "valid": (dims, out["valid"].astype(np.int8), {
            "units": "1", "long_name": "1 if the RFT run raised no validity warning"}),
        "test_g": (dims, lab["g"], {"units": "m s-2", "long_name": "gravity of the test run"}),
        "test_M": (dims, lab["M"], {"units": "kg", "long_name": "mass of the test run"}),
        "test_omega": (dims, lab["omega"], {"units": "rad s-1", "long_name": "spin of the test run"}),
        "test_xi": (dims, lab["xi"], {"units": "N m-3", "long_name": "RFT constant of the test's grains"}),
    }
    for name in ("P", "V", "sinkage"):
        truth = out[name][:, :, :1]
        data[f"{name}_error"] = (dims, out[name] / truth - 1.0,
                                 {"units": "1", "long_name": f"prediction / target - 1 of {name}"})
        data[f"{name}_underestimate"] = (dims, truth / out[name] - 1.0, {
            "units": "1", "long_name": f"target / prediction - 1 of {name} (how much the "
                                        "prediction falls short)"})
    ds = xr.Dataset(data, coords={
        "wheel": ("wheel", [f"Pair {p} big ({WHEELS[p]})" for p in pairs], {"units": "1"}),
        "gravity": ("gravity", places, {"units": "1"}),
        "g_target": ("gravity", [TARGET_GRAVITIES[p] for p in places], {"units": "m s-2"}),
        "method": ("method", list(METHODS), {"units": "1"}),
    })
    ds.attrs["earth_gravity"] = EARTH_G
    return ds, "Low-gravity prediction from Earth tests: reduced weight against the paper's scaling (RFT)", (
        f"rft_model {rft_model.__version__}")


def spec(tables) -> dict:
    """Everything the dataset depends on, and the code that produces it."""
    targets = {f"{p}/{place}": {k: target_locomotor(tables, p, g)[k]
                                for k in ("g", "L", "M", "D", "omega", "xi")}
               for p in WHEELS for place, g in TARGET_GRAVITIES.items()}
    return {"kind": "gravity_transfer_rft", "earth_g": EARTH_G, "targets": targets,
            "wheels": WHEELS, "numerics": NUMERICS,
            "code": code_fingerprint("rft_model", __file__)}


def produce(ctx: RunContext) -> list:
    """Produce (or reuse) ``data/gravity_transfer_rft.nc``."""
    return [ensure_dataset(ctx.data_dir / OUTPUT, spec(ctx.tables), lambda: compute(ctx.tables),
                           force=ctx.force, log=ctx.log)]
