"""The grains, the contact law after the stiffness knob, and the time-step rule of a DEM scene.

Time step rule
--------------
dt = dt_factor * sqrt(m_min / k_n_used), m_min the lightest grain (radius r_min, sphere mass).
The leapfrog stability limit of the stiffest contact between the two lightest grains is
dt_crit = 2 / omega_max, omega_max = sqrt(k_n_used / (m_min / 2)), i.e. sqrt(2) sqrt(m_min/k).
A grain with several contacts is stiffer, so a step above ``STABILITY_SAFETY * dt_crit`` is
refused.  Accuracy is a stricter matter: the restitution check (``yade_scripts/collision.py``,
``replication collision-check --tier quick``) passes within 2 % at dt_factor 0.025
and f >= 0.002 (measured; 0.03 fails the r_max-bar pair by 2.5 %).  Two effects set the error:
the dashpot acts over whole steps at the start and end of a contact (about gamma_n dt, phase
dependent: up to 2.7 % for r_max-bar over contact-start phases at 0.025), and an error that grows
with the overlap reached, i.e. with v / sqrt(f) (measured at f = 0.001: -0.7 % at an overlap of
2.5 % of r, -3.6 % at 24 %), so very soft contacts fail for fast impacts whatever the step.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from .errors import SpecError

#: Fraction of the two-grain leapfrog stability limit a step may use [-].
STABILITY_SAFETY = 0.1
#: Largest dt_factor whose collision check passes within 2 % (measured; see module docstring).
ACCURATE_DT_FACTOR = 0.025


def _positive(name, value):
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise SpecError(f"{name}: must be a finite number > 0, got {value!r}")


@dataclass(frozen=True)
class ContactSpec:
    """Grain material and contact law (LAMMPS gran/hooke/history), with the stiffness knob.

    Attributes
    ----------
    density : float  [kg/m^3]
    k_n, k_t : float  [N/m], the paper's stiffnesses (before ``stiffness_factor``)
    gamma_n : float  [1/s], the paper's normal damping (before rescaling by sqrt(f))
    gamma_t : float  [1/s], tangential damping (0: no tangential dashpot)
    mu : float  [-]
    r_min, r_max : float  [m], radii uniform in [r_min, r_max]
    stiffness_factor : float  [-], f = k used / k paper (gamma_n used = sqrt(f) gamma_n)
    dt_factor : float  [-], dt / sqrt(m_min / k_n_used)
    """

    density: float
    k_n: float
    k_t: float
    gamma_n: float
    gamma_t: float
    mu: float
    r_min: float
    r_max: float
    stiffness_factor: float
    dt_factor: float

    def __post_init__(self):
        for name in ("density", "k_n", "k_t", "gamma_n", "r_min", "r_max", "stiffness_factor",
                     "dt_factor"):
            _positive(f"contact.{name}", getattr(self, name))
        if self.gamma_t != 0.0:
            raise SpecError(f"contact.gamma_t: only 0 (no tangential dashpot) is implemented, "
                            f"got {self.gamma_t!r}")
        if self.r_max < self.r_min:
            raise SpecError(f"contact.r_max: must be >= r_min = {self.r_min}, got {self.r_max}")
        limit = self.dt_limit
        if self.dt > limit:
            raise SpecError(
                f"contact.dt_factor: {self.dt_factor} gives dt = {self.dt:.3e} s, beyond the "
                f"stability limit {limit:.3e} s (dt_factor <= "
                f"{limit / self.time_unit:.3f}; {ACCURATE_DT_FACTOR} for 2 % restitution)")

    @property
    def m_min(self) -> float:
        """Lightest grain mass [kg] (a sphere of radius r_min, as LAMMPS gives 2D grains)."""
        return self.density * 4.0 / 3.0 * math.pi * self.r_min**3

    @property
    def law(self) -> dict:
        """The contact law the engines are given, after the stiffness knob (the one place the
        rule is written): ``k_n``, ``k_t`` [N/m] times f, ``gamma_n`` [1/s] times sqrt(f),
        ``mu`` [-].  For the linear spring-dashpot a pair's restitution depends only on
        gamma_n / sqrt(k_n / m_eff), so every pair keeps the paper's restitution at any f."""
        f = self.stiffness_factor
        return {"k_n": self.k_n * f, "k_t": self.k_t * f,
                "gamma_n": self.gamma_n * math.sqrt(f), "mu": self.mu}

    @property
    def k_n_used(self) -> float:
        """Normal stiffness used [N/m]."""
        return self.law["k_n"]

    @property
    def time_unit(self) -> float:
        """sqrt(m_min / k_n_used) [s]."""
        return math.sqrt(self.m_min / self.k_n_used)

    @property
    def dt(self) -> float:
        """The time step [s]."""
        return self.dt_factor * self.time_unit

    @property
    def dt_limit(self) -> float:
        """Largest accepted step [s]: STABILITY_SAFETY * sqrt(2 m_min / k_n_used)."""
        return STABILITY_SAFETY * math.sqrt(2.0 * self.m_min / self.k_n_used)

    def scaled(self, q: float, r: float) -> ContactSpec:
        """The same grains and law in the units of a twin with q times the gravity and r times
        the lengths: radii x r, k_n and k_t x q r^2, gamma_n x (q / r)^1/2 (lengths x r, times x
        (r/q)^1/2, masses x r^3 at the same density), the rest as they are.  Its step follows
        as dt x (r/q)^1/2 from the same ``dt_factor``."""
        return replace(self, r_min=self.r_min * r, r_max=self.r_max * r,
                       k_n=self.k_n * q * r * r, k_t=self.k_t * q * r * r,
                       gamma_n=self.gamma_n * math.sqrt(q / r))

    def material_json(self) -> dict:
        """The grains an engine builds: density [kg/m^3] and radii [m] (the law: :attr:`law`)."""
        return {"density": self.density, "r_min": self.r_min, "r_max": self.r_max}
