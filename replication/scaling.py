"""Dimensionless groups and scaled twins of a driven wheel in granular media.

Nondimensionalisation (Slonaker et al. 2017, Eqs. 1, 4, 8, 9): with L the wheel's length scale,
M its mass, D its width, omega its imposed angular speed, g gravity and F_d a constant backward
drawbar force,

    t~ = t sqrt(g/L),  P~ = P / (M g sqrt(L g)),  V~ = V / sqrt(L g),
    g~ = g / (L omega^2),  rho~ = rho D L^2 / M  (Eqs. 4, 8),  xi D L^2 / (M g)  (Eq. 1),
    F~ = F_d / (M g)  (Eq. 9).

Two tests with the same shape and grains and inputs related by (q, r, s) (Sec. Potential
Extraplanetary Applications, and Eq. 9 for F_d),

    (g', L', M', D', omega', F_d') = (q g, r L, s M, s r^-2 D, q^1/2 r^-1/2 omega, s q F_d),

share every dimensionless input, so <P'> = q^3/2 r^1/2 s <P> and <V'> = q^1/2 r^1/2 <V>. For RFT
the grains' constant follows gravity, xi' = q xi (Eq. 7: xi = rho g xi_hat(mu, mu_w)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from .excerpt import excerpt


class ScalingError(ValueError):
    """A locomotor or twin factor that breaks the scaling's domain (one line: field, value)."""

# --------------------------------------------------------------------------------------------
# Dimensionless groups (array-friendly)
# --------------------------------------------------------------------------------------------


def t_tilde(t, g, L):
    """Dimensionless time t sqrt(g/L) (Eq. 1)."""
    return np.asarray(t) * np.sqrt(g / L)


def P_tilde(P, M, g, L):
    """Dimensionless power P / (M g sqrt(L g)) (Eq. 1)."""
    return np.asarray(P) / (M * g * np.sqrt(L * g))


def V_tilde(V, g, L):
    """Dimensionless forward velocity V / sqrt(L g) (Eq. 1)."""
    return np.asarray(V) / np.sqrt(L * g)


def g_tilde(g, L, omega):
    """Dimensionless gravity g / (L omega^2) (Eqs. 1, 4)."""
    return g / (L * omega**2)


def rho_tilde(rho, D, L, M):
    """Dimensionless grain density rho D L^2 / M (Eq. 4; rho is the grain material density)."""
    return rho * D * L**2 / M


def xi_tilde(xi, D, L, M, g):
    """The RFT group xi D L^2 / (M g) (Eq. 1)."""
    return xi * D * L**2 / (M * g)



def drawbar_tilde(F_d, M, g):
    """Dimensionless drawbar pull F_d / (M g) (Eq. 9)."""
    return F_d / (M * g)


def effective_gravity(M_T, M_p, F_c, g_e):
    """Effective gravity of the pulley-and-spring rig, Eq. (6).

    Parameters
    ----------
    M_T : float
        Mass of wheel, motor, main platform and added mass [kg].
    M_p : float
        Hanging counter-mass [kg].
    F_c : float
        Constant spring force [N] (66.7 N in the paper).
    g_e : float
        Earth gravity [m/s^2].

    Returns
    -------
    g : float
        The gravity [m/s^2] of a free wheel of mass M_T + M_p with the same translational motion.
    """
    if M_T <= 0 or M_p < 0:
        raise ScalingError(f"M_T must be > 0 kg and M_p >= 0 kg, got M_T={M_T!r}, M_p={M_p!r}")
    return (M_T * g_e - M_p * g_e - F_c) / (M_T + M_p)


def power_ratio(q, r, s):
    """Predicted <P'>/<P> = q^3/2 r^1/2 s of a (q, r, s) twin."""
    return q**1.5 * r**0.5 * s


def velocity_ratio(q, r):
    """Predicted <V'>/<V> = q^1/2 r^1/2 of a (q, r, s) twin."""
    return q**0.5 * r**0.5


# --------------------------------------------------------------------------------------------
# A locomotor's inputs and its scaled twin
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Locomotor:
    """The dimensional inputs of one driven-wheel test, SI units.

    Attributes
    ----------
    g : float
        Gravity [m/s^2].
    L : float
        Length scale of the wheel shape [m].
    M : float
        Mass carried by the axle [kg].
    D : float
        Width [m].
    omega : float
        Imposed angular speed [rad/s].
    F_d : float
        Constant backward drawbar force [N] (Eq. 9); 0 by default.
    xi : float or None
        RFT grain-structure coefficient [N/m^3], when the test is an RFT one.
    """

    g: float
    L: float
    M: float
    D: float
    omega: float
    F_d: float = 0.0
    xi: float | None = None

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None:
                continue
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise TypeError(f"Locomotor.{f.name}: must be a number, got {excerpt(value)}")
            try:
                finite = math.isfinite(value)
            except OverflowError:  # an int past the float range
                finite = False
            if not finite:
                raise ScalingError(f"Locomotor.{f.name}: must be finite, got {excerpt(value)}")
            if f.name == "F_d":
                if value < 0:
                    raise ScalingError(
                        f"Locomotor.F_d: must be >= 0 N (a backward pull), got {value!r}"
                    )
            elif value <= 0:
                raise ScalingError(f"Locomotor.{f.name}: must be > 0, got {value!r}")

    def __getitem__(self, name: str):
        return getattr(self, name)

    def groups(self, rho: float | None = None) -> dict[str, float]:
        """The dimensionless inputs of Eqs. (1), (8), (9).

        Parameters
        ----------
        rho : float, optional
            Grain material density [kg/m^3], for rho~ of Eq. (8).
        """
        out = {
            "g_tilde": g_tilde(self.g, self.L, self.omega),
            "D_L2_over_M": self.D * self.L**2 / self.M,  # Eq. 2 at fixed g and xi [m^3/kg]
            "F_tilde": drawbar_tilde(self.F_d, self.M, self.g),
        }
        if rho is not None:
            out["rho_tilde"] = rho_tilde(rho, self.D, self.L, self.M)
        if self.xi is not None:
            out["xi_tilde"] = xi_tilde(self.xi, self.D, self.L, self.M, self.g)
        return out

    def twin(self, q: float, r: float, s: float) -> Locomotor:
        """This test's (q, r, s) twin; see :func:`scaled_twin`."""
        for name, value in (("q", q), ("r", r), ("s", s)):
            if not (isinstance(value, int | float | np.floating) and math.isfinite(value) and value > 0):
                raise ScalingError(f"{name}: must be a finite number > 0, got {value!r}")
        return replace(
            self,
            g=q * self.g,
            L=r * self.L,
            M=s * self.M,
            D=s * self.D / r**2,
            omega=math.sqrt(q / r) * self.omega,
            F_d=s * q * self.F_d,
            xi=None if self.xi is None else q * self.xi,
        )


def scaled_twin(g, L, M, D, omega, q, r, s, F_d=0.0, xi=None) -> Locomotor:
    """Map a test's inputs through (q, r, s) to the twin that shares its dimensionless form.

    (g', L', M', D', omega', F_d') = (q g, r L, s M, s r^-2 D, q^1/2 r^-1/2 omega, s q F_d)
    (Sec. Potential Extraplanetary Applications; Eq. 9 for F_d), and xi' = q xi (Eq. 7).

    Parameters
    ----------
    g, L, M, D, omega : float
        Gravity [m/s^2], length [m], mass [kg], width [m], angular speed [rad/s].
    q, r, s : float
        The gravity, length and mass factors, each > 0.
    F_d : float, optional
        Backward drawbar force [N].
    xi : float, optional
        RFT coefficient [N/m^3].

    Returns
    -------
    Locomotor
        The twin's inputs (attribute or ``twin["g"]`` access). Its predicted output ratios are
        :func:`power_ratio` and :func:`velocity_ratio`.
    """
    return Locomotor(g=g, L=L, M=M, D=D, omega=omega, F_d=F_d, xi=xi).twin(q, r, s)


# --------------------------------------------------------------------------------------------
# How well does a given big/small pair satisfy the scaling?
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PairCheck:
    """(q, r, s) recovered from a pair and how far its other inputs are from the scaled ones.

    q = g'/g and r = L'/L are exact; s is taken from the masses, s = M'/M. Each ``*_ratio`` is the
    pair's actual ratio over the one the scaling requires (1 when exactly scaled).

    Attributes
    ----------
    q, r, s : float
        Recovered factors.
    s_from_width : float
        The mass factor the widths imply, (D'/D) r^2.
    width_ratio, omega_ratio, drawbar_ratio : float
        (D'/D) / (s r^-2), (omega'/omega) / (q/r)^1/2, (F_d'/F_d) / (s q) (1 if both F_d are 0).
    group_rel_diff : dict
        Relative difference (twin - base) / base of every dimensionless input.
    power_ratio, velocity_ratio : float
        The predicted <P'>/<P> and <V'>/<V> for the recovered (q, r, s).
    """

    q: float
    r: float
    s: float
    s_from_width: float
    width_ratio: float
    omega_ratio: float
    drawbar_ratio: float
    group_rel_diff: dict[str, float]
    power_ratio: float
    velocity_ratio: float

    @property
    def worst_group_rel_diff(self) -> float:
        """The largest |relative difference| of any dimensionless input."""
        return max((abs(v) for v in self.group_rel_diff.values()), default=0.0)


def check_pair(base: Locomotor, twin: Locomotor, rho: float | None = None) -> PairCheck:
    """Recover (q, r, s) from a pair of tests and report how exactly it is scaled.

    Parameters
    ----------
    base, twin : Locomotor
        The reference (e.g. small) test and its supposed scaled twin (e.g. big).
    rho : float, optional
        Grain density [kg/m^3], to include rho~ among the compared groups.
    """
    q, r, s = twin.g / base.g, twin.L / base.L, twin.M / base.M
    if base.F_d == 0 and twin.F_d == 0:
        drawbar = 1.0
    elif base.F_d == 0:
        drawbar = math.inf
    else:
        drawbar = (twin.F_d / base.F_d) / (s * q)
    g_base, g_twin = base.groups(rho), twin.groups(rho)
    rel = {}
    for key, value in g_base.items():
        if value == 0:
            rel[key] = 0.0 if g_twin[key] == 0 else math.inf
        else:
            rel[key] = g_twin[key] / value - 1.0
    return PairCheck(
        q=q,
        r=r,
        s=s,
        s_from_width=(twin.D / base.D) * r**2,
        width_ratio=(twin.D / base.D) / (s / r**2),
        omega_ratio=(twin.omega / base.omega) / math.sqrt(q / r),
        drawbar_ratio=drawbar,
        group_rel_diff=rel,
        power_ratio=power_ratio(q, r, s),
        velocity_ratio=velocity_ratio(q, r),
    )
