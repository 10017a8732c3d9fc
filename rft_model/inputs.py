"""Validated inputs of driven-wheel runs and the numerical settings derived from them.

Nondimensionalisation (paper, Eq. 1): ``rho_tilde = xi D L^2 / (M g)`` (the RFT group of Eq. 1,
written ``xi_tilde`` in :mod:`replication.scaling`), ``g_tilde = g / (L omega^2)``,
``F_tilde = F_d / (M g)`` (Eq. 9).
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

import numpy as np

from .shapes import Wheel

# Parameters
DEFAULT_STEPS_PER_PERIOD = 100  # BDF2 steps per period of the shape [-]
DEFAULT_V_REG_FRACTION = 1e-3  # regularisation velocity v_reg as a fraction of omega L [-]
UNDERDAMPED_LIMIT = 30.0  # sqrt(rho_tilde g_tilde) below which the bobbing is resolved [-]
STEPS_PER_BOB = 20  # steps per contact oscillation time sqrt(L / (g rho_tilde)) when resolved [-]
MAX_STEPS = 2_000_000  # refuse runs longer than this many steps [-]
#: [-] smallest rho_tilde accepted: below it the sand bears the wheel's weight only about
#: 1 / rho_tilde wheel sizes deep (100 L here), where a free-surface model means nothing
RHO_TILDE_MIN = 1e-2
#: [-] largest rho_tilde accepted: the equilibrium sinkage is about L / rho_tilde, and the force
#: its rounding leaves, about 2.2e-16 rho_tilde M g at a hub height of order L, must stay below
#: the Newton tolerance 1e-6 M g (:mod:`rft_model.dynamics`), i.e. rho_tilde below 4.5e9
RHO_TILDE_MAX = 1e9


#: A number as a person types it on a command line: ASCII digits, an optional sign, point and
#: exponent, or inf / nan (left for the bounds to name).  Python's own ``float`` and ``int`` also
#: take ``9_81`` (read as 981) and non-ASCII digits, which a user means as no number.
_FLOAT_TEXT = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:inf|infinity|nan)",
                         re.ASCII | re.IGNORECASE)
_INT_TEXT = re.compile(r"[-+]?\d+", re.ASCII)


def number_from_text(text: str, *, integer: bool = False) -> float | int:
    """The number ``text`` spells, read strictly.

    Parameters
    ----------
    text : str
        What the user typed; surrounding blanks are ignored.
    integer : bool
        Whether a whole number is wanted (``"12"``, not ``"12.0"`` or ``"1e3"``).

    Returns
    -------
    float or int

    Raises
    ------
    ValueError
        ``text`` is not a plain decimal number: an underscore (``9_81``), a non-ASCII digit,
        a hexadecimal or any other spelling, with the fix in the message.
    """
    body = str(text).strip()
    pattern = _INT_TEXT if integer else _FLOAT_TEXT
    if pattern.fullmatch(body) is None:
        kind = "a whole number such as 12" if integer else "a decimal number such as 9.81 or 2e-3"
        why = " (no underscores between digits)" if "_" in body else ""
        raise ValueError(f"{body[:40]!r} is not {kind}{why}")
    return int(body) if integer else float(body)


def _number(name: str, value, *, minimum: float | None = 0.0, strict: bool = True,
            fix: str = "") -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ValueError(f"{name} must be a number, got {value!r}; {fix}".rstrip("; "))
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value!r}; {fix}".rstrip("; "))
    if minimum is not None and (value <= minimum if strict else value < minimum):
        rel = ">" if strict else ">="
        raise ValueError(f"{name} must be {rel} {minimum:g}, got {value!r}; {fix}".rstrip("; "))
    return value


@dataclass(frozen=True)
class RunInputs:
    """One run's inputs in SI units, validated on construction.

    Attributes
    ----------
    wheel : Wheel
        Shape, L [m] and D [m].
    mass : float
        Mass carried by the hub [kg].
    gravity : float
        Gravity acting on the wheel [m/s^2] (the effective g of Eq. 6 in the experiments).
    omega : float
        Imposed spin about +y [rad/s], > 0 (drives toward +x).
    xi : float
        RFT medium constant [N/m^3] (stress per unit depth on a horizontal plate pushed down).
    periods : int
        Periods of the shape to simulate (a quarter turn for four lugs, half a turn for a bar,
        a turn for a cylinder).
    drawbar : float
        Constant backward force on the hub [N] (Eq. 9), >= 0.
    theta0 : float
        Initial rotation angle [rad].
    discard_periods : int
        Leading periods excluded from the averages (the transient).
    steps_per_period : int
        Minimum BDF2 steps per period.
    v_reg_fraction : float
        Regularisation velocity as a fraction of omega L.
    """

    wheel: Wheel
    mass: float
    gravity: float
    omega: float
    xi: float
    periods: int = 6
    drawbar: float = 0.0
    theta0: float = 0.0
    discard_periods: int | None = None
    steps_per_period: int = DEFAULT_STEPS_PER_PERIOD
    v_reg_fraction: float = DEFAULT_V_REG_FRACTION

    def __post_init__(self):
        if not isinstance(self.wheel, Wheel):
            raise ValueError(f"wheel must be a Wheel (Wheel.cylinder/lug/bar), got {self.wheel!r}")
        set_ = object.__setattr__
        set_(self, "mass", _number("mass", self.mass, fix="give the hub mass M in kg"))
        set_(self, "gravity", _number("gravity", self.gravity, fix="give g in m/s^2"))
        set_(self, "omega", _number(
            "omega", self.omega,
            fix="give the spin rate in rad/s (> 0 drives toward +x; mirror the set-up otherwise)"))
        set_(self, "xi", _number("xi", self.xi, fix="give the RFT constant in N/m^3, e.g. 2.02e6"))
        set_(self, "drawbar", _number("drawbar", self.drawbar, strict=False,
                                      fix="F_d is a backward pull in N, >= 0"))
        set_(self, "theta0", _number("theta0", self.theta0, minimum=None, fix="give radians"))
        set_(self, "v_reg_fraction", _number("v_reg_fraction", self.v_reg_fraction,
                                             fix="use e.g. 1e-3"))
        periods = self.periods
        if isinstance(periods, bool) or not isinstance(periods, int | np.integer) or periods < 1:
            raise ValueError(f"periods must be an integer >= 1, got {periods!r}; "
                             "it counts periods of the shape (6 is a good default)")
        set_(self, "periods", int(periods))
        discard = self.discard_periods
        if discard is None:
            discard = self.periods // 2
        if isinstance(discard, bool) or not isinstance(discard, int | np.integer) or not (
                0 <= discard < self.periods):
            raise ValueError(f"discard_periods must be an integer in [0, periods), got "
                             f"{self.discard_periods!r} with periods={self.periods}")
        set_(self, "discard_periods", int(discard))
        sp = self.steps_per_period
        if isinstance(sp, bool) or not isinstance(sp, int | np.integer) or sp < 8:
            raise ValueError(f"steps_per_period must be an integer >= 8, got {sp!r}")
        set_(self, "steps_per_period", int(sp))
        if self.v_reg_fraction > 0.1:
            raise ValueError(f"v_reg_fraction must be <= 0.1, got {self.v_reg_fraction!r}; the "
                             "regularisation must stay far below omega L (default 1e-3)")
        self._check_regime()

    def _check_regime(self) -> None:
        """Refuse dimensionless groups outside what the model means or resolves.

        Such inputs are unit slips more often than designs, and they ran for minutes before
        failing: the bounds are ``RHO_TILDE_MIN`` and ``RHO_TILDE_MAX``, and a pull no larger
        than ``xi D L^2``, the sand's force on the wheel's L x D face one L deep (``F_tilde``
        at most ``rho_tilde``): a larger pull drags the wheel backward ever faster, since no
        sinkage of the order of the wheel's size can hold it.
        """
        inputs = (f"xi={self.xi:g} N/m^3, D={self.wheel.D:g} m, L={self.wheel.L:g} m, "
                  f"mass={self.mass:g} kg, gravity={self.gravity:g} m/s^2")
        rho = self.rho_tilde
        if not RHO_TILDE_MIN <= rho <= RHO_TILDE_MAX:
            why = (f"below {RHO_TILDE_MIN:g}: the sand would bear the wheel only about "
                   f"{1 / rho:.3g} L deep" if rho < RHO_TILDE_MIN else
                   f"above {RHO_TILDE_MAX:g}: the wheel's sinkage, about {1 / rho:.3g} L, is "
                   "below what double precision resolves at its hub height")
            raise ValueError(f"rho_tilde = xi D L^2 / (M g) = {rho:.3g} ({inputs}) is {why}; "
                             "check the units of xi, the mass and gravity")
        if self.F_tilde > rho:
            raise ValueError(f"drawbar = {self.drawbar:g} N is F_tilde = F_d / (M g) = "
                             f"{self.F_tilde:.3g}, above rho_tilde = {rho:.3g}: it exceeds "
                             "xi D L^2, the sand's force on the wheel's face one L deep, so no "
                             "sinkage holds the wheel; give F_d in N, below the stall pull")

    # Dimensionless groups (paper, Eq. 1 and Eq. 9) --------------------------------------------
    @property
    def rho_tilde(self) -> float:
        """xi D L^2 / (M g) [-]."""
        w = self.wheel
        return self.xi * w.D * w.L**2 / (self.mass * self.gravity)

    @property
    def g_tilde(self) -> float:
        """g / (L omega^2) [-]."""
        return self.gravity / (self.wheel.L * self.omega**2)

    @property
    def F_tilde(self) -> float:
        """F_d / (M g) [-]."""
        return self.drawbar / (self.mass * self.gravity)

    @property
    def period_time(self) -> float:
        """Duration of one period of the shape [s]."""
        return self.wheel.period_angle / self.omega

    def steps_needed(self) -> int:
        """Steps per period: the requested minimum, more when the bobbing is underdamped.

        The hub's vertical motion on the sand is a contact oscillation of time scale
        ``sqrt(L / (g rho_tilde))``, damped by the rate-independent drag in about ``1/omega``
        seconds. When ``sqrt(rho_tilde g_tilde)`` (their ratio) is below ``UNDERDAMPED_LIMIT``
        the oscillation matters and is resolved with ``STEPS_PER_BOB`` steps.
        """
        steps = self.steps_per_period
        if math.sqrt(self.rho_tilde * self.g_tilde) < UNDERDAMPED_LIMIT:
            t_bob = math.sqrt(self.wheel.L / (self.gravity * max(self.rho_tilde, 1.0)))
            steps = max(steps, math.ceil(STEPS_PER_BOB * self.period_time / t_bob))
        if steps * self.periods > MAX_STEPS:
            raise ValueError(f"this run needs {steps * self.periods} steps (> {MAX_STEPS}); "
                             f"reduce periods or omega (g_tilde={self.g_tilde:.3g}, "
                             f"rho_tilde={self.rho_tilde:.3g})")
        return steps

    def initial_hub_height(self) -> float:
        """Hub height at which the lowest point of the profile touches z = 0 at theta0 [m]."""
        w = self.wheel
        c, s = math.cos(self.theta0), math.sin(self.theta0)
        pts = np.concatenate([w.a, w.b])
        z = -pts[:, 0] * s + pts[:, 1] * c
        return float(-z.min())
