"""Plan a scaled lab test of a target locomotor, and turn the lab's measurements into predictions.

Given a target test (g, L, M, D, omega[, F_d]) in some gravity (Mars, the Moon) and a lab whose
ambient gravity acts on the same grains, the lab test is the target's (q, r, s) twin with
q = g_lab / g_target (Sec. Potential Extraplanetary Applications; Eq. 9 for F_d):

    (g', L', M', D', omega', F_d') = (q g, r L, s M, s r^-2 D, q^1/2 r^-1/2 omega, s q F_d).

q is fixed by the two gravities; r and s follow from two lab constraints, each a quantity the lab
must hold at a given value: the wheel length L, mass M, width D, speed omega or pull F_d (or r or s
directly). In logarithms every constraint is linear in (ln r, ln s):

    L' fixed: ln r = ln(L'/L)              M' or F_d' fixed: ln s = ln(M'/M) or ln(F_d'/(q F_d))
    D' fixed: ln s - 2 ln r = ln(D'/D)     omega' fixed: -1/2 ln r = ln(omega'/omega) - 1/2 ln q

Two independent constraints determine the plan; more must agree (to ``rtol``), fewer leave it
open. The lab's measured means then give the target's:
<P> = <P'> / (q^3/2 r^1/2 s) and <V> = <V'> / (q^1/2 r^1/2).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import asdict, dataclass, fields

import numpy as np

from .excerpt import excerpt
from .scaling import Locomotor, power_ratio, velocity_ratio

#: Quantities a lab can fix, with their (d ln r, d ln s) coefficients.
CONSTRAINTS = {
    "L": (1.0, 0.0),
    "M": (0.0, 1.0),
    "D": (-2.0, 1.0),
    "omega": (-0.5, 0.0),
    "F_d": (0.0, 1.0),
    "r": (1.0, 0.0),
    "s": (0.0, 1.0),
}


class PlanError(ValueError):
    """An impossible or under-specified plan; the message names the quantity and the fix."""


#: Relative tolerance within which a plan's lab inputs and factors must follow from its target.
PLAN_RTOL = 1e-9


@dataclass(frozen=True)
class Plan:
    """A target, its scaled lab twin and the factors between their outputs.

    Attributes
    ----------
    target, lab : Locomotor
        The target test and the lab test that scales to it.
    q, r, s : float
        Gravity, length and mass factors, lab over target.
    power_factor, velocity_factor : float
        Target over lab: <P> = power_factor <P'>, <V> = velocity_factor <V'>.
    """

    target: Locomotor
    lab: Locomotor
    q: float
    r: float
    s: float

    def __post_init__(self):
        """Every field must follow from the others: a plan never carries a contradiction."""
        for name in ("q", "r", "s"):
            if _finite(getattr(self, name), name, "(lab over target)") <= 0:
                raise PlanError(f"{name}: must be > 0 (lab over target), got {getattr(self, name)!r}")
        if not _close(self.q, self.lab.g / self.target.g):
            raise PlanError(f"q: {self.q:.6g} contradicts the gravities, lab g / target g = "
                            f"{self.lab.g:.6g} / {self.target.g:.6g} = "
                            f"{self.lab.g / self.target.g:.6g}; use that q or replan")
        try:
            twin = self.target.twin(self.q, self.r, self.s)
            factors = (self.power_factor, self.velocity_factor)
        except (OverflowError, ValueError) as exc:
            raise PlanError(f"(q, r, s) = ({self.q:.6g}, {self.r:.6g}, {self.s:.6g}): out of "
                            f"floating-point range ({exc}); scale by less") from None
        for f in fields(Locomotor):
            want, got = twin[f.name], self.lab[f.name]
            if not (want is None and got is None) and not _close(got, want):
                raise PlanError(f"lab {f.name}: {got!r} does not follow from the target and "
                                f"(q, r, s), which require {want!r}; replan")
        if not all(math.isfinite(x) and x > 0 for x in factors):
            raise PlanError(f"(q, r, s) = ({self.q:.6g}, {self.r:.6g}, {self.s:.6g}): the power "
                            "or velocity factor is out of floating-point range; scale by less")

    @property
    def power_factor(self) -> float:
        return 1.0 / power_ratio(self.q, self.r, self.s)

    @property
    def velocity_factor(self) -> float:
        return 1.0 / velocity_ratio(self.q, self.r)

    def predict(self, P_lab: float | None = None, V_lab: float | None = None) -> dict[str, float]:
        """The target's <P> [W] and <V> [m/s] from the lab's measured means."""
        out = {}
        for name, value, factor, unit in (("P", P_lab, self.power_factor, "W"),
                                          ("V", V_lab, self.velocity_factor, "m/s")):
            if value is not None:
                out[name] = factor * _finite(value, f"{name}_lab", unit)
                if not math.isfinite(out[name]):
                    raise PlanError(f"{name}_lab: {value!r} {unit} gives a target <{name}> out of "
                                    "floating-point range; check the measurement")
        return out

    def to_json(self) -> str:
        """The plan as JSON (target, lab, factors); :func:`plan_from_json` reads it back."""
        return json.dumps({
            "target": asdict(self.target), "lab": asdict(self.lab),
            "q": self.q, "r": self.r, "s": self.s,
            "power_factor": self.power_factor, "velocity_factor": self.velocity_factor,
        }, indent=2)

    def describe(self) -> str:
        """A plain-text table of the plan, in SI units."""
        rows = [("g", "m/s^2"), ("L", "m"), ("M", "kg"), ("D", "m"), ("omega", "rad/s"),
                ("F_d", "N")]
        lines = [f"q = {self.q:.6g}   r = {self.r:.6g}   s = {self.s:.6g}", "",
                 f"{'input':<8}{'target':>14}{'lab':>14}  unit"]
        for name, unit in rows:
            lines.append(f"{name:<8}{self.target[name]:>14.6g}{self.lab[name]:>14.6g}  {unit}")
        lines += ["",
                  f"target <P> = {self.power_factor:.6g} x lab <P>    (1 / (q^3/2 r^1/2 s))",
                  f"target <V> = {self.velocity_factor:.6g} x lab <V>    (1 / (q^1/2 r^1/2))"]
        return "\n".join(lines)


def _finite(value, name, unit):
    what = f"{name}: must be a finite number {unit if unit.startswith('(') else 'in ' + unit}"
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise PlanError(f"{what}, got {excerpt(value)}")
    try:
        value = float(value)
    except OverflowError:
        raise PlanError(f"{what}, got {excerpt(value)}") from None
    if not math.isfinite(value):
        raise PlanError(f"{what}, got {value!r}")
    return value


def _close(a, b, rtol=PLAN_RTOL) -> bool:
    return a is not None and b is not None and abs(a - b) <= rtol * max(abs(a), abs(b))


def plan_lab_test(target: Locomotor, g_lab: float,
                  fixed: Mapping[str, float] | Iterable[tuple[str, float]],
                  rtol: float = PLAN_RTOL) -> Plan:
    """Plan the lab twin of ``target`` under gravity ``g_lab`` holding the ``fixed`` quantities.

    Parameters
    ----------
    target : Locomotor
        The test to predict (e.g. a rover wheel on Mars).
    g_lab : float
        The lab's ambient gravity [m/s^2], acting on the same grains.
    fixed : mapping or iterable of (name, value)
        Lab values the plan must hold, by name: "L" [m], "M" [kg], "D" [m], "omega" [rad/s],
        "F_d" [N], or the factors "r", "s" directly. A name may appear once (as pairs, a name
        given twice is refused, never "the last one wins").
    rtol : float
        Relative tolerance within which redundant constraints must agree.

    Raises
    ------
    PlanError
        Unknown, repeated, non-positive or contradictory constraints, fewer than two independent
        ones, or a plan out of floating-point range.
    """
    g_lab = _finite(g_lab, "g_lab", "m/s^2")
    if g_lab <= 0:
        raise PlanError(f"g_lab: must be > 0 m/s^2, got {g_lab!r}")
    q = g_lab / target.g
    if not 0 < q < math.inf:
        raise PlanError(f"g_lab: {g_lab!r} m/s^2 over the target's {target.g!r} is out of "
                        "floating-point range; check both gravities")
    items = list(fixed.items() if isinstance(fixed, Mapping) else fixed)
    given = {}
    for name, value in items:
        if name in given:
            raise PlanError(f"lab {name}: fixed twice ({excerpt(given[name])} and "
                            f"{excerpt(value)}); give each quantity once")
        given[name] = value
    rows, rhs, names = [], [], []
    for name, value in items:
        if name not in CONSTRAINTS:
            raise PlanError(f"fixed quantity {excerpt(name)}: unknown; choose from {sorted(CONSTRAINTS)}")
        value = _finite(value, f"lab {name}", "SI units")
        if value <= 0:
            raise PlanError(f"lab {name}: must be > 0, got {value!r}")
        if name in ("r", "s"):
            ratio = value
        elif name == "F_d":
            if target.F_d == 0:
                raise PlanError("lab F_d: the target has no drawbar pull (F_d = 0), so the lab's "
                                "F_d' = s q F_d is 0; fix another quantity")
            ratio = value / (q * target.F_d)
        elif name == "omega":
            ratio = value / (target.omega * math.sqrt(q))
        else:
            ratio = value / target[name]
        rows.append(CONSTRAINTS[name])
        rhs.append(math.log(ratio))
        names.append(name)
    basis = next(((i, j) for i in range(len(rows)) for j in range(i + 1, len(rows))
                  if abs(np.linalg.det(np.array([rows[i], rows[j]]))) > 0), None)
    if basis is None:
        raise PlanError(
            f"fixed {names or 'nothing'}: under-determined; fix two independent lab quantities, "
            "e.g. the wheel length L and the mass M (L, omega and r constrain the same factor, "
            "as do M, F_d and s)"
        )
    i, j = basis
    x = np.linalg.solve(np.array([rows[i], rows[j]]), np.array([rhs[i], rhs[j]]))
    for k, name in enumerate(names):
        implied = float(np.dot(rows[k], x))
        if abs(implied - rhs[k]) > rtol:
            wanted = given[name]
            required = wanted * math.exp(implied - rhs[k])
            raise PlanError(
                f"lab {name}: the scaling with {names[i]} and {names[j]} fixed requires "
                f"{required:.6g}, got {wanted:.6g}; fix only two independent quantities"
            )
    try:
        r, s = math.exp(x[0]), math.exp(x[1])
        lab = target.twin(q, r, s)
    except (OverflowError, ValueError) as exc:
        raise PlanError(f"fixed {names}: the lab twin is out of floating-point range ({exc}); "
                        "fix values nearer the target's") from None
    return Plan(target=target, lab=lab, q=q, r=r, s=s)


def plan_from_json(text: str) -> Plan:
    """Read a plan written by :meth:`Plan.to_json`, checking every field.

    The factors must be finite and positive, q must be the file's lab gravity over its target
    gravity, the lab inputs must be the target's (q, r, s) twin, and any stored power or
    velocity factor must be the one (q, r, s) give; anything else is a :class:`PlanError`
    naming the field.
    """
    try:
        raw = json.loads(text)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise PlanError(f"not JSON ({excerpt(str(exc))})") from None
    if not isinstance(raw, Mapping):
        raise PlanError(f"must be a JSON object with target, lab, q, r, s; got {excerpt(raw)}")
    missing = [k for k in ("target", "lab", "q", "r", "s") if k not in raw]
    if missing:
        raise PlanError(f"missing {missing}; write the plan with `plan --out`")
    sides = {}
    for side in ("target", "lab"):
        node = raw[side]
        known = {f.name for f in fields(Locomotor)}
        if not isinstance(node, Mapping) or set(node) - known:
            raise PlanError(f"{side}: must be an object with keys from {sorted(known)}, got "
                            f"{excerpt(node)}")
        try:
            sides[side] = Locomotor(**node)
        except (TypeError, ValueError) as exc:
            raise PlanError(f"{side}: {exc}") from None
    plan = Plan(target=sides["target"], lab=sides["lab"], q=raw["q"], r=raw["r"], s=raw["s"])
    for name in ("power_factor", "velocity_factor"):
        if name in raw and not _close(_finite(raw[name], name, "(1)"), getattr(plan, name)):
            raise PlanError(f"{name}: {raw[name]!r} is not the {getattr(plan, name)!r} that "
                            "(q, r, s) give; replan")
    return plan
