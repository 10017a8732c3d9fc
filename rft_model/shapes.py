"""Wheel shapes as straight surface elements in the wheel's body frame.

Every shape is a planar profile ``f`` scaled by the characteristic length ``L`` and extruded over
the width ``D`` (paper, Sec. III). A profile is a list of straight segments (endpoints ``a``,
``b`` relative to the hub, in metres) with a unit normal each. Closed bodies (the cylinder) carry
outward normals and obey the leading-edge rule; thin plates (lug arms, bar) are two-sided: of the
two faces exactly one leads, and because the generic fit is pi-periodic in ``beta`` both faces
have the same coefficients, so a two-sided element stands for both faces of the plate.

Body frame at ``theta = 0``: x forward, z up, hub at the origin. The wheel turns with
``+omega`` about ``+y`` (the bottom moves toward ``-x``, the wheel drives toward ``+x``).

Readings of the paper (Fig. 1(b),(c) and Sec. V are not explicit; stated here once):

* cylinder: ``L`` is the radius.
* lug: four arms at 90 degrees; ``L`` is the length of each arm's plate measured along the plate
  from the hub centre (straight for ``L/2``, then the outer ``L/2`` bent by 30 degrees, "an
  elbow ... bent 150 degrees"); the tip therefore lies ``L cos 15 deg = 0.966 L`` from the hub.
  ``bend="leading"`` (default) tilts the outer half toward the direction the arm moves (a scoop,
  concave face pushing the sand); ``bend="trailing"`` tilts it back. The mounting circle never
  touches the sand (paper, footnote) and is not modelled.
* bar: a thin plate of length ``L`` turning about its centre (the DEM wheel of Sec. VII).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

# Parameters
DEFAULT_ELEMENTS_PER_L = 48  # surface elements per length L of profile [1/L] (converged to 0.1 %)
LUG_ELBOW_BEND = np.pi / 6  # bend of the outer half of a lug arm [rad] (150 deg elbow)
LUG_ARMS = 4  # number of arms of the lug wheel [-]


def _check_positive(name: str, value: float, fix: str) -> float:
    value = float(value)
    if not np.isfinite(value) or value <= 0.0:
        raise ValueError(f"{name} must be a positive finite number, got {value!r}; {fix}")
    return value


def _segments(points: np.ndarray, n_per_piece: int) -> tuple[np.ndarray, np.ndarray]:
    """Split the polyline ``points`` (k, 2) into ``n_per_piece`` equal segments per piece."""
    a_list, b_list = [], []
    t = np.linspace(0.0, 1.0, n_per_piece + 1)[:, None]
    for p, q in zip(points[:-1], points[1:], strict=True):
        nodes = p + t * (q - p)
        a_list.append(nodes[:-1])
        b_list.append(nodes[1:])
    return np.concatenate(a_list), np.concatenate(b_list)


def _plate_normals(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    e = b - a
    e = e / np.linalg.norm(e, axis=1, keepdims=True)
    return np.stack([e[:, 1], -e[:, 0]], axis=1)


@dataclass(frozen=True, eq=False)
class Wheel:
    """A rigid wheel profile discretised into straight surface elements.

    Use the constructors :meth:`cylinder`, :meth:`lug` and :meth:`bar`.

    Attributes
    ----------
    kind : str
        ``"cylinder"``, ``"lug"`` or ``"bar"``.
    L : float
        Characteristic length [m] (see the module docstring for each shape).
    D : float
        Width into the plane [m].
    period_angle : float
        Rotation after which the profile repeats [rad]: 2 pi, pi/2 (four lugs), pi (bar).
    a, b : numpy.ndarray, shape (N, 2)
        Segment endpoints relative to the hub at ``theta = 0`` [m], columns (x, z).
    normal : numpy.ndarray, shape (N, 2)
        Unit normal of each segment (outward for closed bodies).
    two_sided : numpy.ndarray of bool, shape (N,)
        True for thin-plate elements (both faces), False for a closed body's surface.
    normal_spread : numpy.ndarray, shape (N,)
        Angle [rad] through which the true surface's normal turns across the element (2 pi / N
        for the polygonal cylinder, 0 for flat facets); the leading-edge rule is applied to the
        fraction of that arc that leads, so it varies smoothly as the velocity turns.
    axisymmetric : bool
        True for the cylinder: its profile is the same at every angle, so its elements are
        placed over the submerged arc at each instant instead of turning with the material.
    options : dict
        The keyword arguments that built the shape (used by :meth:`with_resolution`).
    """

    kind: str
    L: float
    D: float
    period_angle: float
    a: np.ndarray
    b: np.ndarray
    normal: np.ndarray
    two_sided: np.ndarray
    options: dict = field(default_factory=dict)
    normal_spread: np.ndarray | None = None
    axisymmetric: bool = False

    def __post_init__(self):
        if self.normal_spread is None:
            object.__setattr__(self, "normal_spread", np.zeros(self.a.shape[0]))

    @property
    def n_elements(self) -> int:
        """Number of surface elements."""
        return int(self.a.shape[0])

    @property
    def lowest_point(self) -> float:
        """Lowest z of the profile at ``theta = 0`` relative to the hub [m]."""
        return float(min(self.a[:, 1].min(), self.b[:, 1].min()))

    def with_resolution(self, elements_per_L: int) -> Wheel:
        """The same shape rediscretised with ``elements_per_L`` elements per length L."""
        opts = dict(self.options, elements_per_L=elements_per_L)
        return getattr(Wheel, self.kind)(L=self.L, D=self.D, **opts)

    def __repr__(self) -> str:
        return (f"Wheel.{self.kind}(L={self.L:g} m, D={self.D:g} m, "
                f"{self.n_elements} elements, options={self.options})")

    # Constructors -----------------------------------------------------------------------------
    @classmethod
    def cylinder(cls, L: float, D: float, *, elements_per_L: int = DEFAULT_ELEMENTS_PER_L) -> Wheel:
        """A cylinder of radius ``L`` [m] and width ``D`` [m] (paper, Fig. 1(b)).

        A circle looks the same at every angle, so its elements are not fixed to the material:
        at each instant ``elements_per_L`` chords are spread over the submerged arc only
        (see :func:`rft_model.forces.wheel_load`), which resolves a shallow contact finely and
        removes the facet-passing bumps of a rotating polygon. The arrays stored here (a full
        polygon with as many sides) only describe the outline. Outward normals; the
        leading-edge rule applies.
        """
        L = _check_positive("L", L, "give the cylinder radius in metres")
        D = _check_positive("D", D, "give the wheel width in metres")
        n = _check_resolution(elements_per_L, minimum=4)
        n_arc = n
        phi = np.linspace(0.0, 2 * np.pi, n_arc + 1)
        pts = L * np.stack([np.cos(phi), np.sin(phi)], axis=1)
        a, b = pts[:-1], pts[1:]
        mid = 0.5 * (a + b)
        normal = mid / np.linalg.norm(mid, axis=1, keepdims=True)
        return cls("cylinder", L, D, 2 * np.pi, a, b, normal, np.zeros(n_arc, bool),
                   {"elements_per_L": n}, np.full(n_arc, 2 * np.pi / n_arc), True)

    @classmethod
    def lug(cls, L: float, D: float, *, bend_angle: float = LUG_ELBOW_BEND,
            bend: str = "leading", elements_per_L: int = DEFAULT_ELEMENTS_PER_L) -> Wheel:
        """Four thin-plate arms, each bent half way along its length (paper, Fig. 1(c), Sec. V).

        Parameters
        ----------
        L : float
            Plate length of one arm from the hub centre [m] (straight ``L/2``, bent ``L/2``).
        D : float
            Width [m].
        bend_angle : float
            Bend of the outer half [rad]; pi/6 is the paper's 150 degree elbow.
        bend : {"leading", "trailing"}
            Whether the outer half tilts toward the arm's direction of motion or away from it.
        elements_per_L : int
            Elements per arm (both halves together).
        """
        L = _check_positive("L", L, "give the arm length in metres")
        D = _check_positive("D", D, "give the wheel width in metres")
        n = _check_resolution(elements_per_L, minimum=2)
        if bend not in ("leading", "trailing"):
            raise ValueError(f"bend must be 'leading' or 'trailing', got {bend!r}")
        bend_angle = float(bend_angle)
        if not (np.isfinite(bend_angle) and 0.0 <= bend_angle < np.pi / 2):
            raise ValueError(f"bend_angle must be in [0, pi/2) rad, got {bend_angle!r}; "
                             "pi/6 is the paper's 150 degree elbow")
        sign = 1.0 if bend == "leading" else -1.0
        n_half = max(1, int(np.ceil(n / 2)))
        a_all, b_all = [], []
        for k in range(LUG_ARMS):
            phi = -np.pi / 2 + k * np.pi / 2  # arm 0 points straight down at theta = 0
            d = np.array([np.cos(phi), np.sin(phi)])
            motion = np.array([d[1], -d[0]])  # direction a point on the arm moves, omega > 0
            d_out = np.cos(bend_angle) * d + sign * np.sin(bend_angle) * motion
            elbow = 0.5 * L * d
            pts = np.array([[0.0, 0.0], elbow, elbow + 0.5 * L * d_out])
            a, b = _segments(pts, n_half)
            a_all.append(a)
            b_all.append(b)
        a, b = np.concatenate(a_all), np.concatenate(b_all)
        return cls("lug", L, D, np.pi / 2, a, b, _plate_normals(a, b), np.ones(len(a), bool),
                   {"bend_angle": bend_angle, "bend": bend, "elements_per_L": n})

    @classmethod
    def bar(cls, L: float, D: float, *, elements_per_L: int = DEFAULT_ELEMENTS_PER_L) -> Wheel:
        """A thin plate of length ``L`` [m] turning about its centre (horizontal at theta = 0)."""
        L = _check_positive("L", L, "give the bar length in metres")
        D = _check_positive("D", D, "give the bar width in metres")
        n = _check_resolution(elements_per_L, minimum=2)
        pts = np.array([[-0.5 * L, 0.0], [0.5 * L, 0.0]])
        a, b = _segments(pts, n)
        return cls("bar", L, D, np.pi, a, b, _plate_normals(a, b), np.ones(len(a), bool),
                   {"elements_per_L": n})


def _check_resolution(value, minimum: int) -> int:
    if isinstance(value, bool) or int(value) != value or int(value) < minimum:
        raise ValueError(f"elements_per_L must be an integer >= {minimum}, got {value!r}")
    return int(value)
