"""RFT force, torque and their derivatives on wheels, vectorised over runs and elements.

For element ``i`` (paper, Sec. II; Li et al. 2013)::

    F_i = xi * D * alpha(beta_i, gamma_i) * integral(|z| ds over the submerged part)

with the flat free surface ``z = 0`` and no memory of ruts. The depth is linear along a straight
element, so the submerged part is clipped at ``z = 0`` and integrated exactly (no staircase as an
element crosses the surface); the element's velocity and moment arm are taken at the
depth-weighted centroid of its submerged part.

Regularisation (documented velocity scale ``v_reg``). The rate-independent law jumps where an
element's velocity passes through zero and, for a closed body, where the leading-edge indicator
``n . v > 0`` switches. Both are smoothed over ``v_reg`` (a small fraction of ``omega L``)::

    alpha = a0 + C @ u,  u = -v/|v|  ->  u = -v/q,   q = sqrt(|v|^2 + v_reg^2)
    H(n . v) -> (1 + tanh(n . v / (q spread/2 + v_reg))) / 2      (closed bodies only)

where ``spread`` is the angle through which the true (curved) surface's normal turns across
the element: the leading fraction of each facet of the polygonal cylinder then follows the
velocity direction smoothly, as the leading arc of the true circle does. The force is smooth in
the hub velocity and an implicit step can be solved by Newton's
method. Both smoothings are symmetric about the jump they replace (at ``v = 0`` the coefficient
is ``a0``, the mean of its values on either side), so the smoothing error is second order in
``v_reg``: the means move by < 0.01 % when ``v_reg`` is divided by ten (measured in
``data/rft_convergence.nc``). The generic fit satisfies ``alpha . (-v/|v|) >= 0.054``
everywhere, so outside the band ``|v| < v_reg`` every element dissipates, ``-F_i . v_i > 0``.
Two-sided plate elements need no indicator: one face always leads, with the same coefficients.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import coefficients as co


@dataclass(frozen=True)
class Geometry:
    """Element arrays for a batch of wheels, each (R, N), in the body frame [m].

    ``ax, az, bx, bz``: segment endpoints; ``mx, mz``: midpoints; ``length``: segment length;
    ``c2, s2``: cos 2 beta and sin 2 beta of the normal at theta = 0; ``nx, nz``: the normal;
    ``one_sided``: True for a closed body's surface (leading-edge rule applies);
    ``spread``: angle through which the true surface normal turns across the element [rad];
    ``axisymmetric`` (R,): profiles that look the same at every angle (evaluated at theta = 0).
    """

    ax: np.ndarray
    az: np.ndarray
    bx: np.ndarray
    bz: np.ndarray
    nx: np.ndarray
    nz: np.ndarray
    one_sided: np.ndarray
    spread: np.ndarray
    axisymmetric: np.ndarray
    radius: np.ndarray

    @classmethod
    def from_wheels(cls, wheels) -> Geometry:
        """Stack the wheels' elements, padding with zero-length (force-free) elements."""
        n_max = max(w.n_elements for w in wheels)
        r = len(wheels)
        arr = {k: np.zeros((r, n_max)) for k in ("ax", "az", "bx", "bz", "nx", "nz")}
        arr["nz"][:] = 1.0
        one_sided = np.zeros((r, n_max), bool)
        spread = np.zeros((r, n_max))
        for k, w in enumerate(wheels):
            n = w.n_elements
            arr["ax"][k, :n], arr["az"][k, :n] = w.a[:, 0], w.a[:, 1]
            arr["bx"][k, :n], arr["bz"][k, :n] = w.b[:, 0], w.b[:, 1]
            arr["nx"][k, :n], arr["nz"][k, :n] = w.normal[:, 0], w.normal[:, 1]
            one_sided[k, :n] = ~w.two_sided
            spread[k, :n] = w.normal_spread
        axisymmetric = np.array([w.axisymmetric for w in wheels])
        radius = np.array([w.L if w.axisymmetric else 0.0 for w in wheels])
        return cls(one_sided=one_sided, spread=spread, axisymmetric=axisymmetric, radius=radius,
                   **arr)

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "mx", 0.5 * (self.ax + self.bx))
        set_(self, "mz", 0.5 * (self.az + self.bz))
        set_(self, "length", np.hypot(self.bx - self.ax, self.bz - self.az))
        set_(self, "c2", self.nz**2 - self.nx**2)
        set_(self, "s2", 2.0 * self.nx * self.nz)
        set_(self, "any_one_sided", bool(self.one_sided.any()))
        set_(self, "any_axisymmetric", bool(self.axisymmetric.any()))
        set_(self, "n_real", (self.length > 0).sum(axis=1))

    def take_cols(self, cols: np.ndarray) -> Geometry:
        """The elements ``cols`` of every wheel (axisymmetric wheels are not column-sliced)."""
        return Geometry(self.ax[:, cols], self.az[:, cols], self.bx[:, cols], self.bz[:, cols],
                        self.nx[:, cols], self.nz[:, cols], self.one_sided[:, cols],
                        self.spread[:, cols], self.axisymmetric, self.radius)

    @property
    def n_runs(self) -> int:
        """Number of wheels in the batch."""
        return int(self.ax.shape[0])

    def take(self, idx: np.ndarray) -> Geometry:
        """The sub-batch of runs ``idx`` (no copy when ``idx`` is every run in order)."""
        if idx.shape[0] == self.n_runs:
            return self
        return Geometry(self.ax[idx], self.az[idx], self.bx[idx], self.bz[idx], self.nx[idx],
                        self.nz[idx], self.one_sided[idx], self.spread[idx],
                        self.axisymmetric[idx], self.radius[idx])


@dataclass(frozen=True)
class WheelLoad:
    """Resultants on each wheel of a batch (leading dimension R).

    Attributes
    ----------
    force : (R, 2) [N]        x and z force of the sand on the wheel.
    torque : (R,) [N m]       y torque about the hub (P = -omega * torque).
    dissipation : (R,) [W]    -sum F_i . v_i >= 0, power lost to the sand.
    submerged : (R,) [m^2]    submerged profile area (integral of depth ds).
    dF_dV : (R, 2, 2) [N s/m] derivative of ``force`` with respect to the hub velocity.
    dF_dz : (R, 2) [N/m]      derivative of ``force`` with respect to the hub height.
    """

    force: np.ndarray
    torque: np.ndarray
    dissipation: np.ndarray
    submerged: np.ndarray
    dF_dV: np.ndarray | None
    dF_dz: np.ndarray | None


def submerged_depth_integral(za, zb, length):
    """Exact integral of ``max(-z, 0) ds`` and submerged length of straight segments.

    With ``w = max(-z, 0)`` at the ends and ``z`` linear along the segment::

        int_0^1 max(-z(t), 0) dt = (w_a^2 - w_b^2) / (2 (z_b - z_a))
        int_0^1 H(-z(t)) dt      = (w_a - w_b) / (z_b - z_a)

    (the limits ``(w_a + w_b)/2`` and ``[z < 0]`` when ``z_a = z_b``).

    Returns
    -------
    depth_int : [m^2], len_sub : [m]
    """
    wa = np.maximum(-za, 0.0)
    wb = np.maximum(-zb, 0.0)
    dz = zb - za
    flat = np.abs(dz) <= 1e-12 * np.maximum(length, 1e-300)
    safe = np.where(flat, 1.0, dz)
    depth = np.where(flat, 0.5 * (wa + wb), 0.5 * (wa - wb) * (wa + wb) / safe) * length
    frac = np.where(flat, (za + zb < 0.0).astype(float), (wa - wb) / safe)
    return depth, frac * length


def _submerged_arc(geom: Geometry, z_hub):
    """Chords spread over the submerged arc of each circle (radius ``geom.radius``).

    The circle about the hub meets z = 0 at angles ``-pi/2 +- a`` with ``cos a = z_hub / L``;
    the ``n`` chords between equally spaced nodes on that arc carry the whole contact, their
    outer nodes on the surface. Returns the arrays of :func:`wheel_load` for every run.
    """
    L = np.where(geom.radius > 0, geom.radius, 1.0)[:, None]
    n = geom.n_real[:, None].astype(float)
    a = np.arccos(np.clip(z_hub[:, None] / L, -1.0, 1.0))
    k = np.arange(geom.ax.shape[1])[None, :]
    phi_a = -0.5 * np.pi - a + 2.0 * a * k / n
    phi_b = phi_a + 2.0 * a / n
    phi_m = 0.5 * (phi_a + phi_b)
    real = k < n
    length = np.where(real, 2.0 * L * np.sin(a / n), 0.0)
    nx, nz = np.cos(phi_m), np.sin(phi_m)
    spread = np.broadcast_to(2.0 * a / n, phi_m.shape)
    rx = L * np.cos(a / n) * nx
    rz = L * np.cos(a / n) * nz
    return (L * np.sin(phi_a), L * np.sin(phi_b), rx, rz, length, spread,
            nz**2 - nx**2, 2.0 * nx * nz, nx, nz)


@dataclass(frozen=True)
class Frame:
    """Element arrays at one rotation angle, each (R, N): what does not depend on z or V.

    Relative heights of the endpoints ``zrel_a, zrel_b`` and midpoint ``rx, rz`` from the hub
    [m], ``length`` [m], normal ``nx, nz``, its ``spread`` [rad], and the coefficient arrays of
    :func:`rft_model.coefficients.alpha_affine` (``alpha = a0 + C @ u``).
    """

    zrel_a: np.ndarray
    zrel_b: np.ndarray
    rx: np.ndarray
    rz: np.ndarray
    length: np.ndarray
    spread: np.ndarray
    nx: np.ndarray
    nz: np.ndarray
    a0x: np.ndarray
    a0z: np.ndarray
    cxx: np.ndarray
    cxz: np.ndarray
    czx: np.ndarray
    czz: np.ndarray

    def take(self, idx: np.ndarray) -> Frame:
        """The rows ``idx`` (no copy when ``idx`` is every row in order)."""
        if idx.shape[0] == self.rx.shape[0]:
            return self
        return Frame(*(v[idx] for v in vars(self).values()))

    def take_cols(self, cols: np.ndarray) -> Frame:
        """The elements ``cols`` of every row."""
        return Frame(*(v[:, cols] for v in vars(self).values()))


def _coefficients(zrel_a, zrel_b, rx, rz, length, spread, c2, s2, nx, nz) -> Frame:
    """Li et al. (2013) in affine form (see rft_model.coefficients.alpha_affine)."""
    return Frame(zrel_a, zrel_b, rx, rz, length, spread, nx, nz,
                 co.D10 * s2, co.A00 + co.A10 * c2,
                 (co.C11 + co.CM11) * c2 + co.C01, (co.CM11 - co.C11) * s2,
                 (co.B11 - co.BM11) * s2, (co.B11 + co.BM11) * c2 + co.B01)


def element_frame(geom: Geometry, theta) -> Frame:
    """Rotate the body-frame elements by ``theta`` about +y (x' = x c + z s, z' = -x s + z c).

    The normal's tilt becomes ``beta + theta``, so ``cos 2 beta`` and ``sin 2 beta`` rotate by
    ``2 theta``. Axisymmetric wheels are handled in :func:`wheel_load`.
    """
    c = np.cos(theta)[:, None]
    s = np.sin(theta)[:, None]
    c2t, s2t = np.cos(2 * theta)[:, None], np.sin(2 * theta)[:, None]
    return _coefficients(
        geom.az * c - geom.ax * s, geom.bz * c - geom.bx * s,
        geom.mx * c + geom.mz * s, geom.mz * c - geom.mx * s,
        geom.length, geom.spread,
        geom.c2 * c2t - geom.s2 * s2t, geom.s2 * c2t + geom.c2 * s2t,
        geom.nx * c + geom.nz * s, geom.nz * c - geom.nx * s)


def wheel_load(geom: Geometry, theta, z_hub, velocity, omega, xi_D, v_reg,
               jacobian: bool = True, frame: Frame | None = None) -> WheelLoad:
    """RFT resultants for a batch of wheels at one instant.

    Parameters
    ----------
    geom : Geometry
        Body-frame elements, shape (R, N).
    theta : (R,) [rad]
        Rotation angle about +y.
    z_hub : (R,) [m]
        Hub height above the free surface.
    velocity : (R, 2) [m/s]
        Hub velocity (V_x, V_z).
    omega : (R,) [rad/s]
        Spin rate about +y.
    xi_D : (R,) [N/m^2]
        Product of the medium constant xi [N/m^3] and the width D [m].
    v_reg : (R,) [m/s]
        Regularisation velocity scale.
    jacobian : bool
        Also return the derivatives with respect to the hub velocity and height.
    frame : Frame, optional
        :func:`element_frame` of ``geom`` at ``theta``, when the caller already has it.

    Returns
    -------
    WheelLoad
    """
    if frame is None:
        frame = element_frame(geom, theta)
    if geom.any_axisymmetric:
        arc = _coefficients(*_submerged_arc(geom, z_hub))
        if geom.axisymmetric.all():
            frame = arc
        else:
            sel = geom.axisymmetric[:, None]
            frame = Frame(*(np.where(sel, new, old) for new, old in zip(
                vars(arc).values(), vars(frame).values(), strict=True)))
    f = frame
    rx, rz, nx, nz, spread = f.rx, f.rz, f.nx, f.nz, f.spread
    a0x, a0z, cxx, cxz, czx, czz = f.a0x, f.a0z, f.cxx, f.cxz, f.czx, f.czz
    za = z_hub[:, None] + f.zrel_a
    zb = z_hub[:, None] + f.zrel_b
    depth, len_sub = submerged_depth_integral(za, zb, f.length)
    om = omega[:, None]
    vx = velocity[:, 0:1] + om * rz
    vz = velocity[:, 1:2] - om * rx
    vreg2 = (v_reg**2)[:, None]
    speed2 = vx * vx + vz * vz
    inv_q = 1.0 / np.sqrt(speed2 + vreg2)
    ux, uz = -vx * inv_q, -vz * inv_q  # regularised (cos gamma, sin gamma)
    alx = a0x + cxx * ux + cxz * uz
    alz = a0z + czx * ux + czz * uz
    weight = xi_D[:, None] * depth
    if geom.any_one_sided:
        nv = nx * vx + nz * vz
        q = 1.0 / inv_q
        den = 0.5 * spread * q + v_reg[:, None]
        arg = np.clip(nv / den, -40.0, 40.0)
        th = np.tanh(arg)
        lead = np.where(geom.one_sided, 0.5 * (1.0 + th), 1.0)
        wl = weight * lead
    else:
        wl = weight
    fx = wl * alx
    fz = wl * alz
    force = np.stack([fx.sum(axis=1), fz.sum(axis=1)], axis=1)
    torque = (rz * fx - rx * fz).sum(axis=1)
    dissipation = -(fx * vx + fz * vz).sum(axis=1)
    submerged = depth.sum(axis=1)
    if not jacobian:
        return WheelLoad(force, torque, dissipation, submerged, None, None)
    # d(u)/d(v) = -(I/q - v v^T/q^3)
    inv_q3 = inv_q**3
    duxx = -(inv_q - vx * vx * inv_q3)
    duxz = vx * vz * inv_q3
    duzz = -(inv_q - vz * vz * inv_q3)
    # dalpha_i/dv_j
    dxx = cxx * duxx + cxz * duxz
    dxz = cxx * duxz + cxz * duzz
    dzx = czx * duxx + czz * duxz
    dzz = czx * duxz + czz * duzz
    J = np.empty((theta.shape[0], 2, 2))
    J[:, 0, 0] = (wl * dxx).sum(axis=1)
    J[:, 0, 1] = (wl * dxz).sum(axis=1)
    J[:, 1, 0] = (wl * dzx).sum(axis=1)
    J[:, 1, 1] = (wl * dzz).sum(axis=1)
    lead_sub = xi_D[:, None] * len_sub
    if geom.any_one_sided:
        # d(arg)/dv = n/den - nv * (spread/2) v / (q den^2)
        dl = np.where(geom.one_sided, 0.5 * (1.0 - th * th) / den, 0.0) * weight
        kq = nv * 0.5 * spread * inv_q / den
        gx = nx - kq * vx
        gz = nz - kq * vz
        J[:, 0, 0] += (dl * alx * gx).sum(axis=1)
        J[:, 0, 1] += (dl * alx * gz).sum(axis=1)
        J[:, 1, 0] += (dl * alz * gx).sum(axis=1)
        J[:, 1, 1] += (dl * alz * gz).sum(axis=1)
        lead_sub = lead_sub * lead
    dF_dz = -np.stack([(lead_sub * alx).sum(axis=1), (lead_sub * alz).sum(axis=1)], axis=1)
    return WheelLoad(force, torque, dissipation, submerged, J, dF_dz)
