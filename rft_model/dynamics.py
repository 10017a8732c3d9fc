"""Implicit time integration of driven wheels, free in x and z, vectorised over runs.

Equations (paper, Sec. III and Eq. 9): the rotation is prescribed, ``theta = theta0 + omega t``;
the hub obeys::

    M dV/dt = F_RFT(z, theta, V) + (-F_d, -M g),      dx/dt = V_x,  dz/dt = V_z

Why implicit. In Table I, ``g_tilde = g/(L omega^2)`` is several hundred and ``rho_tilde`` about
a hundred: the hub's velocity relaxes in ``M/(dF/dV) ~ 1/(omega rho_tilde g_tilde)`` seconds,
about 1e-4 of a turn, so an explicit step must be tiny or it chatters. The scheme here is the
second-order backward differentiation formula (BDF2; first step backward Euler)::

    M (3 V' - 4 V + V_old) / (2 dt) = F(z', theta', V') + G,   z' = (4 z - z_old)/3 + (2/3) dt V'_z

solved for the new velocity ``V'`` by Newton's method with the analytic Jacobian of
:func:`rft_model.forces.wheel_load`. BDF2 is A-stable and damps stiff modes, so in the
quasi-static limit it reduces to the force balance ``F + G = 0`` (rate independence makes the
slaved velocity proportional to omega), while a fast, skipping wheel keeps its inertia; the step
is chosen to resolve the rotation (and, for an underdamped wheel, the bobbing), never the stiff
relaxation.

Cost. Each step evaluates the forces at the predicted velocity and once per Newton iteration
(about four evaluations per step at a tolerance of 1e-6 M g); elements more than
``CONTACT_MARGIN * L`` above the surface at the start of a step are left out of that step's
evaluations (and the step is redone with every element if one of them reaches the sand).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .forces import Geometry, element_frame, wheel_load

# Parameters
NEWTON_MAX_ITER = 30  # Newton iterations per step before giving up [-]
NEWTON_RTOL = 1e-6  # residual tolerance relative to M g [-]
NEWTON_FAIL = 1e-4  # a step whose final residual exceeds this (relative to M g) is counted [-]
LINE_SEARCH_HALVINGS = 10  # step halvings tried before accepting the shortest step [-]
CONTACT_MARGIN = 0.1  # elements higher than this times L above the surface are skipped [-]


@dataclass(frozen=True)
class BatchInputs:
    """Per-run arrays (length R) in SI units, all float64."""

    mass: np.ndarray  # [kg]
    gravity: np.ndarray  # [m/s^2]
    omega: np.ndarray  # [rad/s]
    xi_D: np.ndarray  # [N/m^2]
    drawbar: np.ndarray  # [N]
    dt: np.ndarray  # [s]
    theta0: np.ndarray  # [rad]
    z0: np.ndarray  # [m]
    v_reg: np.ndarray  # [m/s]


@dataclass(frozen=True)
class Trajectory:
    """Time series of a batch, arrays of shape (R, n_steps + 1)."""

    t: np.ndarray
    theta: np.ndarray
    x: np.ndarray
    z: np.ndarray
    vx: np.ndarray
    vz: np.ndarray
    Fx: np.ndarray
    Fz: np.ndarray
    torque: np.ndarray
    dissipation: np.ndarray
    submerged: np.ndarray
    newton_failures: np.ndarray  # (R,) steps whose Newton solve missed the tolerance
    max_residual: np.ndarray  # (R,) largest final residual / (M g)


def _solve2(J: np.ndarray, R: np.ndarray) -> np.ndarray:
    """Solve J d = R for a stack of 2x2 systems."""
    det = J[:, 0, 0] * J[:, 1, 1] - J[:, 0, 1] * J[:, 1, 0]
    det = np.where(np.abs(det) > 0.0, det, np.finfo(float).tiny)
    d0 = (J[:, 1, 1] * R[:, 0] - J[:, 0, 1] * R[:, 1]) / det
    d1 = (-J[:, 1, 0] * R[:, 0] + J[:, 0, 0] * R[:, 1]) / det
    return np.stack([d0, d1], axis=1)


def integrate(geom: Geometry, inp: BatchInputs, n_steps: int, L_scale: np.ndarray) -> Trajectory:
    """Integrate a batch of wheels for ``n_steps`` BDF2 steps from rest.

    Each step solves the implicit equations by Newton's method with a backtracking line search
    on the residual norm (the quasi-static force balance is strongly nonlinear, so plain Newton
    can stall far from the root). Runs that have converged drop out of the iteration.

    Parameters
    ----------
    geom : Geometry
        Element arrays, shape (R, N, ...).
    inp : BatchInputs
        Per-run inputs.
    n_steps : int
        Number of steps (the same for every run; each run has its own ``dt``).
    L_scale : (R,) [m]
        Wheel length, used to cap Newton steps at ``omega L + |V|``.

    Returns
    -------
    Trajectory
    """
    R = inp.mass.shape[0]
    shape = (R, n_steps + 1)
    out = {k: np.zeros(shape) for k in ("x", "z", "vx", "vz", "Fx", "Fz", "torque",
                                         "dissipation", "submerged")}
    weight = inp.mass * inp.gravity
    G = np.stack([-inp.drawbar, -weight], axis=1)
    dt = inp.dt
    step_t = np.arange(n_steps + 1)[None, :] * dt[:, None]
    theta = inp.theta0[:, None] + inp.omega[:, None] * step_t
    cap = inp.omega * L_scale
    failures = np.zeros(R, int)
    max_res = np.zeros(R)

    V = np.zeros((R, 2))
    V_old = V.copy()
    V_older = V.copy()
    x = np.zeros(R)
    x_old = x.copy()
    z = inp.z0.copy()
    z_old = z.copy()
    load = wheel_load(geom, theta[:, 0], z, V, inp.omega, inp.xi_D, inp.v_reg, jacobian=False)
    _store(out, 0, x, z, V, load.force, load.torque, load.dissipation, load.submerged)
    for k in range(1, n_steps + 1):
        if k == 1:
            c0, b = 1.0, 1.0
            h = V.copy()
            x_pred, z_pred = x.copy(), z.copy()
            guess = V.copy()
        else:
            c0, b = 1.5, 2.0 / 3.0
            h = 2.0 * V - 0.5 * V_old
            x_pred = (4.0 * x - x_old) / 3.0
            z_pred = (4.0 * z - z_old) / 3.0
            # quadratic extrapolation of the last three velocities (linear on step 2)
            guess = 3.0 * V - 3.0 * V_old + V_older if k > 2 else 2.0 * V - V_old
        step = _ImplicitStep(geom, inp, theta[:, k], h, z_pred, c0, b, G, weight, L_scale)
        Vn, res_rel, loadvals = step.solve(guess, cap)
        if step.skipped_contact(z_pred + b * dt * Vn[:, 1]):
            step = _ImplicitStep(geom, inp, theta[:, k], h, z_pred, c0, b, G, weight, L_scale,
                                 cols=np.arange(geom.ax.shape[1]))
            Vn, res_rel, loadvals = step.solve(guess, cap)
        failures += res_rel > NEWTON_FAIL
        max_res = np.maximum(max_res, res_rel)
        x_old, z_old, V_older, V_old = x, z, V_old, V
        x = x_pred + b * dt * Vn[:, 0]
        z = z_pred + b * dt * Vn[:, 1]
        V = Vn
        _store(out, k, x, z, V, *loadvals)
    return Trajectory(t=step_t, theta=theta, newton_failures=failures, max_residual=max_res,
                      **out)


class _ImplicitStep:
    """The nonlinear system of one BDF step for every run of a batch."""

    def __init__(self, geom, inp, theta, h, z_pred, c0, b, G, weight, L_scale, cols=None):
        self.h, self.z_pred, self.c0, self.b, self.G, self.weight = h, z_pred, c0, b, G, weight
        self.inp, self.theta, self.full_geom = inp, theta, geom
        self.frame = None if geom.axisymmetric.all() else element_frame(geom, theta)
        self.cols = None
        if self.frame is not None and cols is None:
            # only elements within CONTACT_MARGIN * L of the surface can carry load this step
            top = z_pred[:, None] + np.minimum(self.frame.zrel_a, self.frame.zrel_b)
            near = (top < CONTACT_MARGIN * L_scale[:, None]).any(axis=0)
            if near.sum() < 0.8 * near.size:
                cols = np.flatnonzero(near)
        if cols is not None:
            self.cols = cols
            self.far_top = np.minimum(self.frame.zrel_a, self.frame.zrel_b)
            self.far_top[:, cols] = np.inf
            self.frame = self.frame.take_cols(cols)
            geom = geom.take_cols(cols)
        self.geom = geom

    def skipped_contact(self, z) -> bool:
        """True if an element left out of this step reached the surface at hub height ``z``."""
        return self.cols is not None and bool(((z[:, None] + self.far_top) < 0.0).any())

    def evaluate(self, idx, V):
        """Residual [N], relative residual and load for runs ``idx`` at velocities ``V``."""
        inp = self.inp
        dt = inp.dt[idx]
        z = self.z_pred[idx] + self.b * dt * V[:, 1]
        frame = None if self.frame is None else self.frame.take(idx)
        load = wheel_load(self.geom.take(idx), self.theta[idx], z, V, inp.omega[idx],
                          inp.xi_D[idx], inp.v_reg[idx], frame=frame)
        res = (inp.mass[idx, None] * (self.c0 * V - self.h[idx]) / dt[:, None]
               - load.force - self.G[idx])
        rel = np.sqrt((res**2).sum(axis=1)) / self.weight[idx]
        return res, rel, load

    def jacobian(self, idx, load):
        dt = self.inp.dt[idx]
        J = (self.inp.mass[idx] * self.c0 / dt)[:, None, None] * np.eye(2) - load.dF_dV
        J[:, :, 1] -= load.dF_dz * (self.b * dt)[:, None]
        return J

    def solve(self, guess, cap):
        R = guess.shape[0]
        V = guess.copy()
        every = np.arange(R)
        res, rel, load = self.evaluate(every, V)
        vals = [load.force.copy(), load.torque.copy(), load.dissipation.copy(),
                load.submerged.copy()]
        J = self.jacobian(every, load)
        active = rel > NEWTON_RTOL
        J_act, res_act = J[active], res[active]
        for _ in range(NEWTON_MAX_ITER):
            idx = np.flatnonzero(active)
            if idx.size == 0:
                break
            dV = -_solve2(J_act, res_act)
            norm = np.sqrt((dV**2).sum(axis=1))
            limit = cap[idx] + np.sqrt((V[idx] ** 2).sum(axis=1))
            dV *= np.minimum(1.0, limit / np.maximum(norm, 1e-300))[:, None]
            lam = np.ones(idx.size)
            pending = np.ones(idx.size, bool)
            new_V = V[idx].copy()
            new_res = res_act.copy()
            new_rel = rel[idx].copy()
            new_J = J_act.copy()
            new_vals = [v[idx].copy() for v in vals]
            for attempt in range(LINE_SEARCH_HALVINGS + 1):
                sub = np.flatnonzero(pending)
                trial = V[idx[sub]] + lam[sub, None] * dV[sub]
                r_t, rel_t, load_t = self.evaluate(idx[sub], trial)
                ok = rel_t < (1.0 - 1e-4 * lam[sub]) * rel[idx[sub]]
                if attempt == LINE_SEARCH_HALVINGS:
                    ok = np.ones_like(ok)  # accept the shortest step rather than stall
                acc = sub[ok]
                new_V[acc] = trial[ok]
                new_res[acc] = r_t[ok]
                new_rel[acc] = rel_t[ok]
                new_J[acc] = self.jacobian(idx[acc], _Sub(load_t, ok))
                for nv, lv in zip(new_vals, (load_t.force, load_t.torque,
                                             load_t.dissipation, load_t.submerged), strict=True):
                    nv[acc] = lv[ok]
                pending[acc] = False
                lam[pending] *= 0.5
                if not pending.any():
                    break
            V[idx] = new_V
            rel[idx] = new_rel
            for v, nv in zip(vals, new_vals, strict=True):
                v[idx] = nv
            still = new_rel > NEWTON_RTOL
            active[idx] = still
            J_act, res_act = new_J[still], new_res[still]
        return V, rel, vals


class _Sub:
    """The rows ``ok`` of a load's derivatives (for the Jacobian of accepted trials)."""

    def __init__(self, load, ok):
        self.dF_dV = load.dF_dV[ok]
        self.dF_dz = load.dF_dz[ok]


def _store(out, k, x, z, V, force, torque, dissipation, submerged) -> None:
    out["x"][:, k] = x
    out["z"][:, k] = z
    out["vx"][:, k] = V[:, 0]
    out["vz"][:, k] = V[:, 1]
    out["Fx"][:, k] = force[:, 0]
    out["Fz"][:, k] = force[:, 1]
    out["torque"][:, k] = torque
    out["dissipation"][:, k] = dissipation
    out["submerged"][:, k] = submerged
