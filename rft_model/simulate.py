"""Run driven wheels in RFT sand and return xarray Datasets (SI units, CF-style ``units``).

Nondimensionalisation (paper, Eq. 1): ``t_tilde = t sqrt(g/L)``, ``P_tilde = P / (M g sqrt(g L))``,
``V_tilde = V / sqrt(g L)``. The motor power is ``P = -omega T_y`` (positive when the sand
resists) and ``V`` is the hub's x velocity.

Transient. Every run starts from rest with the lowest point of the profile on the surface. The
first ``discard_periods`` periods of the shape (default half of them, 3 of 6) are dropped; the
means are over the remaining whole periods: ``<P>`` by the trapezoidal rule, ``<V>`` as the hub
displacement over the window divided by its duration. Stationarity is checked by the relative
difference of the means over the first and second halves of the window (``*_drift`` attributes).
A lug wheel's sinkage settles geometrically, each quarter turn removing about 60 % of what is
left, so with the defaults (6 periods, 3 discarded) its means sit about 0.2 % below the
periodic limit; the Table I runs use 12 quarter turns and discard 6 (0.02 %). A cylinder is
steady after its first turn.

Cost: one Table I lug run (6 periods, 100 steps each) takes about 0.3 s; the 72 runs of Table I
go through :func:`simulate_batch` in one vectorised call in about 4 s (``nox -s bench``).
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Sequence

import numpy as np
import xarray as xr

from .dynamics import BatchInputs, integrate
from .forces import Geometry
from .inputs import RunInputs
from .shapes import Wheel

__version__ = "0.1.0"
SOURCE = f"rft_model {__version__} (RFT, Li et al. 2013 generic coefficients; BDF2 + Newton)"
REFERENCES = "doi:10.1103/PhysRevE.95.052901; doi:10.1126/science.1229163"
MAX_REFINEMENTS = 3  # times a run whose implicit solve failed is redone with half the step
ENERGY_TOLERANCE = 1e-3  # allowed relative excess of mechanical energy gain over motor work [-]


class RFTValidityWarning(UserWarning):
    """A run left the regime where the RFT model's assumptions hold (results flagged)."""


def simulate(wheel: Wheel, *, mass: float, gravity: float, omega: float, xi: float,
             periods: int = 6, drawbar: float = 0.0, theta0: float = 0.0,
             discard_periods: int | None = None, steps_per_period: int | None = None,
             v_reg_fraction: float | None = None) -> xr.Dataset:
    """Drive one wheel at constant ``omega`` through RFT sand, free in x and z.

    Parameters
    ----------
    wheel : Wheel
        From :meth:`Wheel.cylinder`, :meth:`Wheel.lug` or :meth:`Wheel.bar`.
    mass : float
        Mass carried by the hub [kg].
    gravity : float
        Gravity on the wheel [m/s^2].
    omega : float
        Spin about +y [rad/s], > 0.
    xi : float
        RFT medium constant [N/m^3] (2.02e6 for the lab sand of Agarwal et al. 2019).
    periods : int
        Periods of the shape to simulate (quarter turns for four lugs).
    drawbar : float
        Constant backward force on the hub [N] (Eq. 9).
    theta0 : float
        Initial angle [rad].
    discard_periods : int, optional
        Leading periods excluded from the means (default ``periods // 2``).
    steps_per_period, v_reg_fraction : optional
        Numerical settings (defaults in :mod:`rft_model.inputs`).

    Returns
    -------
    xarray.Dataset
        Time series on dimension ``time`` [s]: ``x``, ``z``, ``V``, ``Vz``, ``Fx``, ``Fz``,
        ``T``, ``P``, ``dissipation``, ``P_tilde``, ``V_tilde``, ``t_tilde``, ``theta``; the
        inputs, dimensionless groups and steady means as attributes (``P_tilde_mean``,
        ``V_tilde_mean``, ``P_mean``, ``V_mean``, ...).
    """
    batch = simulate_batch([wheel], mass=mass, gravity=gravity, omega=omega, xi=xi,
                           periods=periods, drawbar=drawbar, theta0=theta0,
                           discard_periods=discard_periods, steps_per_period=steps_per_period,
                           v_reg_fraction=v_reg_fraction)
    return run_dataset(batch, 0)


def _broadcast(name: str, value, n: int) -> list:
    """``value`` once per wheel: a scalar (a 0-d array too) repeated, or a sequence of ``n``."""
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value.item()
    if isinstance(value, str | bytes) or not isinstance(value, Sequence | np.ndarray):
        return [value] * n
    values = list(np.asarray(value).tolist()) if isinstance(value, np.ndarray) else list(value)
    if len(values) != n:
        raise ValueError(f"{name} has {len(values)} values for {n} wheels; give one value or "
                         f"one per wheel")
    return values


def simulate_batch(wheels: Sequence[Wheel], *, mass, gravity, omega, xi, periods=6,
                   drawbar=0.0, theta0=0.0, discard_periods=None, steps_per_period=None,
                   v_reg_fraction: float | None = None) -> xr.Dataset:
    """Integrate many runs at once, vectorised over runs (numpy).

    Runs that share an element count, a step count per period and a number of periods advance
    together in one vectorised integration; there is one such group per wheel shape in Table I.
    A run in which some implicit step did not converge is redone with half the step (up to
    ``MAX_REFINEMENTS`` times, recorded in ``step_refinements``); if it still fails, a
    :class:`RFTValidityWarning` says so and ``valid`` is 0.

    Parameters
    ----------
    wheels : sequence of Wheel
        One wheel per run.
    mass, gravity, omega, xi, drawbar, theta0 : float or sequence of float
        As in :func:`simulate`; a scalar applies to every run.
    periods, discard_periods, steps_per_period : int or sequence of int
        As in :func:`simulate`, per run or shared.
    v_reg_fraction : float, optional
        Regularisation velocity as a fraction of ``omega L`` (shared).

    Returns
    -------
    xarray.Dataset
        Dimensions ``(run, step)``; ``time`` is a ``(run, step)`` variable [s] because each run
        has its own step (runs shorter than the longest are padded with NaN). Per-run inputs,
        settings, groups and means are ``(run,)`` variables. :func:`run_dataset` extracts one
        run on a ``time`` dimension.
    """
    wheels = list(wheels)
    if not wheels:
        raise ValueError("wheels is empty; give at least one Wheel")
    n = len(wheels)
    cols = {k: _broadcast(k, v, n) for k, v in dict(
        mass=mass, gravity=gravity, omega=omega, xi=xi, drawbar=drawbar, theta0=theta0,
        periods=periods, discard_periods=discard_periods,
        steps_per_period=steps_per_period).items()}
    runs = []
    for i, w in enumerate(wheels):
        kw = {k: cols[k][i] for k in cols}
        if kw["steps_per_period"] is None:
            del kw["steps_per_period"]
        if v_reg_fraction is not None:
            kw["v_reg_fraction"] = v_reg_fraction
        runs.append(RunInputs(wheel=w, **kw))
    groups: dict[tuple, list[int]] = {}
    for i, r in enumerate(runs):
        groups.setdefault((r.wheel.n_elements, r.steps_needed(), r.periods), []).append(i)
    started = time.perf_counter()
    parts, order = [], []
    queue = [(steps, n_periods, idx, 0) for (_, steps, n_periods), idx in groups.items()]
    while queue:
        steps, n_periods, idx, refinements = queue.pop(0)
        sub = [runs[i] for i in idx]
        traj = _integrate_group(sub, steps, steps * n_periods)
        failed = traj["newton_failures"] > 0
        if failed.any() and refinements < MAX_REFINEMENTS:
            # steps whose implicit solve did not converge: redo those runs with half the step
            queue.append((2 * steps, n_periods, [i for i, f in zip(idx, failed, strict=True)
                                                  if f], refinements + 1))
            keep = ~failed
            if not keep.any():
                continue
            traj = {k: v[keep] for k, v in traj.items()}
            sub = [r for r, k in zip(sub, keep, strict=True) if k]
            idx = [i for i, k in zip(idx, keep, strict=True) if k]
        part = _batch_dataset(sub, traj, steps)
        part["step_refinements"] = xr.Variable(
            ("run",), np.full(len(sub), refinements, np.int64),
            {"units": "1", "long_name": "times the step was halved after a failed solve"})
        parts.append(part)
        order.extend(idx)
    wall = time.perf_counter() - started
    if len(parts) == 1:
        ds = parts[0]
    else:
        ds = xr.concat(parts, dim="run", join="outer", fill_value=np.nan,
                       data_vars="all", coords="minimal", combine_attrs="drop_conflicts")
    ds = ds.isel(run=np.argsort(order))
    ds = ds.assign_coords(run=("run", np.arange(n), {"units": "1"}))
    ds.attrs["wall_time_s"] = wall
    _check(ds)
    return ds


def _integrate_group(runs: list[RunInputs], steps: int, n_steps: int) -> dict:
    """Integrate runs that share element count and step count in one vectorised call."""
    geom = Geometry.from_wheels([r.wheel for r in runs])
    inp = BatchInputs(
        mass=np.array([r.mass for r in runs]),
        gravity=np.array([r.gravity for r in runs]),
        omega=np.array([r.omega for r in runs]),
        xi_D=np.array([r.xi * r.wheel.D for r in runs]),
        drawbar=np.array([r.drawbar for r in runs]),
        dt=np.array([r.period_time / steps for r in runs]),
        theta0=np.array([r.theta0 for r in runs]),
        z0=np.array([r.initial_hub_height() for r in runs]),
        v_reg=np.array([r.v_reg_fraction * r.omega * r.wheel.L for r in runs]),
    )
    tr = integrate(geom, inp, n_steps, np.array([r.wheel.L for r in runs]))
    return vars(tr)


def _window_means(t, x, P, i0, i1):
    """Time mean of P (trapezoid) and mean x velocity over samples i0..i1 (inclusive)."""
    span = t[:, i1] - t[:, i0]
    seg = slice(i0, i1 + 1)
    p = np.trapezoid(P[:, seg], t[:, seg], axis=1) / span
    v = (x[:, i1] - x[:, i0]) / span
    return p, v


def _batch_dataset(runs: list[RunInputs], tr: dict, steps: int) -> xr.Dataset:
    L = np.array([r.wheel.L for r in runs])
    M = np.array([r.mass for r in runs])
    g = np.array([r.gravity for r in runs])
    om = np.array([r.omega for r in runs])
    P = -om[:, None] * tr["torque"]
    t = tr["t"]
    periods = runs[0].periods
    discard = runs[0].discard_periods
    i0, i1 = discard * steps, periods * steps
    P_mean, V_mean = _window_means(t, tr["x"], P, i0, i1)
    n_win = periods - discard
    if n_win >= 2:
        im = i0 + (n_win // 2) * steps
        p_a, v_a = _window_means(t, tr["x"], P, i0, im)
        p_b, v_b = _window_means(t, tr["x"], P, im, i1)
        p_drift = np.abs(p_b - p_a) / np.maximum(np.abs(P_mean), 1e-300)
        v_drift = np.abs(v_b - v_a) / np.maximum(np.abs(V_mean), 1e-300)
    else:
        p_drift = v_drift = np.full(len(runs), np.nan)
    sqrt_gL = np.sqrt(g * L)
    Fd = np.array([r.drawbar for r in runs])
    # energy: motor work = sand dissipation + gain of kinetic + potential + drawbar energy
    work = np.trapezoid(P, t, axis=1)
    diss = np.trapezoid(tr["dissipation"], t, axis=1)
    v2 = tr["vx"] ** 2 + tr["vz"] ** 2
    d_mech = (0.5 * M * (v2[:, -1] - v2[:, 0]) + M * g * (tr["z"][:, -1] - tr["z"][:, 0])
              + Fd * (tr["x"][:, -1] - tr["x"][:, 0]))
    e_scale = np.maximum(np.abs(work), M * g * L)
    reach = np.array([np.sqrt(np.concatenate([(r.wheel.a**2).sum(1), (r.wheel.b**2).sum(1)]))
                      .max() for r in runs])
    win = slice(i0, i1 + 1)
    dims2 = ("run", "step")

    def var(data, units, long_name, dims=dims2):
        return xr.Variable(dims, data, {"units": units, "long_name": long_name})

    data = {
        "time": var(t, "s", "time since release"),
        "theta": var(tr["theta"], "rad", "rotation angle about +y"),
        "x": var(tr["x"], "m", "hub x position (forward)"),
        "z": var(tr["z"], "m", "hub height above the free surface"),
        "V": var(tr["vx"], "m s-1", "hub x velocity"),
        "Vz": var(tr["vz"], "m s-1", "hub z velocity"),
        "Fx": var(tr["Fx"], "N", "x force of the sand on the wheel"),
        "Fz": var(tr["Fz"], "N", "z force of the sand on the wheel"),
        "T": var(tr["torque"], "N m", "y torque of the sand about the hub"),
        "P": var(P, "W", "motor power P = -omega T_y"),
        "dissipation": var(tr["dissipation"], "W", "power dissipated in the sand"),
        "submerged_area": var(tr["submerged"], "m2", "integral of depth ds over the profile"),
        "P_tilde": var(P / (M * g * sqrt_gL)[:, None], "1", "P / (M g sqrt(g L))"),
        "V_tilde": var(tr["vx"] / sqrt_gL[:, None], "1", "V / sqrt(g L)"),
        "t_tilde": var(t * np.sqrt(g / L)[:, None], "1", "t sqrt(g / L)"),
    }
    r1 = ("run",)
    per_run = {
        "shape": (np.array([r.wheel.kind for r in runs]), "1", "wheel shape"),
        "L": (L, "m", "characteristic length"),
        "D": (np.array([r.wheel.D for r in runs]), "m", "width"),
        "M": (M, "kg", "mass on the hub"),
        "g": (g, "m s-2", "gravity on the wheel"),
        "omega": (om, "rad s-1", "spin rate about +y"),
        "xi": (np.array([r.xi for r in runs]), "N m-3", "RFT medium constant"),
        "drawbar": (Fd, "N", "backward drawbar force F_d"),
        "rho_tilde": (np.array([r.rho_tilde for r in runs]), "1", "xi D L^2 / (M g)"),
        "g_tilde": (np.array([r.g_tilde for r in runs]), "1", "g / (L omega^2)"),
        "F_tilde": (np.array([r.F_tilde for r in runs]), "1", "F_d / (M g)"),
        "P_mean": (P_mean, "W", "steady mean power"),
        "V_mean": (V_mean, "m s-1", "steady mean x velocity"),
        "P_tilde_mean": (P_mean / (M * g * sqrt_gL), "1", "steady mean P_tilde"),
        "V_tilde_mean": (V_mean / sqrt_gL, "1", "steady mean V_tilde"),
        "P_tilde_drift": (p_drift, "1", "relative change of <P> between window halves"),
        "V_tilde_drift": (v_drift, "1", "relative change of <V> between window halves"),
        "z_min": (tr["z"][:, win].min(axis=1), "m", "lowest hub height in the window"),
        "sinkage_max": (reach - tr["z"][:, win].min(axis=1), "m",
                        "deepest reach below the surface in the window (upper bound)"),
        "motor_work": (work, "J", "motor work over the run"),
        "sand_dissipation": (diss, "J", "energy dissipated in the sand over the run"),
        "mechanical_energy_gain": (d_mech, "J", "gain of kinetic + potential + drawbar energy"),
        "energy_balance_error": (np.abs(work - diss - d_mech) / e_scale, "1",
                                 "|W_motor - W_sand - dE| / max(|W_motor|, M g L)"),
        "newton_failures": (tr["newton_failures"], "1", "steps whose Newton solve missed 1e-4 M g"),
        "newton_max_residual": (tr["max_residual"], "1", "largest final residual / (M g)"),
    }
    for k, (value, units, ln) in per_run.items():
        data[k] = var(value, units, ln, r1)
    n_runs = len(runs)
    for k, value, ln in (
            ("steps_per_period", steps, "BDF2 steps per period of the shape"),
            ("periods", periods, "periods of the shape simulated"),
            ("discard_periods", discard, "leading periods excluded from the means"),
            ("n_steps", periods * steps, "steps integrated"),
            ("n_elements", max(r.wheel.n_elements for r in runs), "surface elements")):
        data[k] = var(np.full(n_runs, value, dtype=np.int64), "1", ln, r1)
    data["v_reg_fraction"] = var(np.array([r.v_reg_fraction for r in runs]), "1",
                                 "regularisation velocity / (omega L)", r1)
    ds = xr.Dataset(data, coords={"run": ("run", np.arange(n_runs), {"units": "1"}),
                                  "step": ("step", np.arange(periods * steps + 1),
                                           {"units": "1"})})
    ds.attrs.update({
        "source": SOURCE,
        "references": REFERENCES,
        "scheme": "BDF2 (first step backward Euler), Newton with line search, analytic Jacobian",
        "averaging": "whole periods discard_periods..periods of the shape",
    })
    return ds


def _check(ds: xr.Dataset) -> None:
    """Refuse non-finite results; warn (and flag) where the model's assumptions fail."""
    inside = ds["step"].values[None, :] <= ds["n_steps"].values[:, None]
    for name in ("x", "z", "V", "Vz", "P"):
        finite = np.isfinite(ds[name].values) | ~inside
        if not finite.all():
            bad = np.flatnonzero(~finite.all(axis=1))
            raise FloatingPointError(f"run(s) {bad.tolist()}: {name} is not finite; the inputs "
                                     f"are outside what the integrator handles")
    hub_below = ds["z_min"].values < 0.0
    if hub_below.any():
        runs = np.flatnonzero(hub_below).tolist()
        warnings.warn(f"run(s) {runs}: the hub sank below the free surface (rho_tilde = "
                      f"{ds['rho_tilde'].values[hub_below].round(3).tolist()}); a flat, "
                      "memoryless surface is then a poor model and the means are flagged",
                      RFTValidityWarning, stacklevel=3)
    created = ds["mechanical_energy_gain"].values > (
        ds["motor_work"].values + ENERGY_TOLERANCE * np.maximum(
            np.abs(ds["motor_work"].values),
            (ds["M"] * ds["g"] * ds["L"]).values))
    if created.any():
        warnings.warn(f"run(s) {np.flatnonzero(created).tolist()}: mechanical energy grew by more "
                      "than the motor supplied; reduce the time step", RFTValidityWarning,
                      stacklevel=3)
    failed = ds["newton_failures"].values > 0
    if failed.any():
        warnings.warn(f"run(s) {np.flatnonzero(failed).tolist()}: "
                      f"{ds['newton_failures'].values[failed].tolist()} steps did not converge "
                      "(residual > 1e-4 M g); raise steps_per_period", RFTValidityWarning,
                      stacklevel=3)
    ds["valid"] = xr.Variable(("run",), (~hub_below & ~created & ~failed).astype(np.int8),
                              {"units": "1", "long_name": "1 if no validity warning was raised"})


def run_dataset(batch: xr.Dataset, run: int) -> xr.Dataset:
    """One run of a :func:`simulate_batch` result on a ``time`` dimension, means as attributes."""
    one = batch.isel(run=run)
    n_steps = int(one["n_steps"].values)
    one = one.isel(step=slice(0, n_steps + 1))
    series = [k for k, v in one.data_vars.items() if v.dims == ("step",)]
    scalars = [k for k, v in one.data_vars.items() if v.dims == ()]
    time_values = one["time"].values
    ds = xr.Dataset({k: ("time", one[k].values, dict(one[k].attrs))
                     for k in series if k != "time"},
                    coords={"time": ("time", time_values, dict(one["time"].attrs))})
    ds.attrs.update(batch.attrs)
    for k in scalars:
        value = one[k].values.item()
        ds.attrs[k] = value
        if k != "shape":
            ds.attrs[f"{k}_units"] = one[k].attrs.get("units", "1")
    return ds
