"""Load ``paper_tables.yaml``: validate every field and convert to SI, once.

The YAML holds the paper's numbers in the paper's units (cm, deg/s, mm); everything returned here
is SI (m, kg, s, rad). A malformed file stops with one :class:`TablesError` whose message names the
YAML path, the offending value and what was expected, e.g.::

    experiments.B.masses[1][0]: must be > 0 kg, got -3

Examples
--------
>>> from replication.tables import load_tables
>>> t = load_tables()
>>> t.experiments["A"].L_big            # m
0.125
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from .excerpt import excerpt
from .resources import ResourceMissing, tables_path
from .vocabulary import ENGINES, MODES, TIERS

CM = 1e-2  # m per cm
MM = 1e-3  # m per mm
DEG = math.pi / 180.0  # rad per degree

#: The units the loader converts from, by block; the YAML must declare exactly these.
EXPECTED_UNITS = {
    "experiments": {"L": "cm", "D": "cm", "g": "m/s^2", "masses": "kg", "omegas": "deg/s"},
    "apparatus": {"spring_force": "N"},
    "dem_material": {
        "density": "kg/m^3", "k_n": "N/m", "k_t": "N/m", "gamma_n": "1/s", "mu": "1",
        "r_min": "mm", "r_max": "mm",
    },
    "dem_wheel": {"sphere_diameter": "mm", "D": "mm"},
    "dem_pairs": {"g": "m/s^2", "L": "m", "M": "kg", "omega": "rad/s"},
}

SHAPES = ("cylinder", "lug", "bar")
DEM_MODES = MODES
DEM_TIERS = TIERS
#: The DEM engines a tier may name (``modelling.dem_tiers.<tier>.engine``).
DEM_ENGINES = ENGINES
#: What a tier may choose per mode (``modelling.dem_tiers.<tier>.modes.<mode>``), with units.
DEM_MODE_CHOICES = {"stiffness_factor": "(k used / k paper)", "bed_depth_L": "L",
                    "bed_length_L": "L", "rest_hold": "sqrt(2 r_min / g)"}
TOP = "<top level>"  # the path of the document itself in error messages

#: Bounds checked before the YAML is built, so that a hostile file is refused in one line, fast:
#: its size, how deep it nests, how many values its aliases expand to, and the longest value.
#: The shipped file is 11 kB, 6 levels deep, about 550 values, its longest text 367 characters.
MAX_YAML_BYTES = 2**20
MAX_YAML_DEPTH = 32
MAX_YAML_NODES = 100_000
MAX_YAML_SCALAR = 4000
#: Every number of the tables lies within these magnitudes (the widest, k_n and mm radii, span
#: about 1e-2 to 1e7); beyond them a value is a typo or a unit slip, and products of such
#: values overflow (a pair factor of 1e400 became inf and a "-100 %" row that passed as valid).
MIN_MAGNITUDE, MAX_MAGNITUDE = 1e-12, 1e12
#: The largest DEM time step, dt / sqrt(m_min / k_n): a collision of two of the lightest grains
#: lasts half a period, pi sqrt(m_min / (2 k_n)) = 2.2 sqrt(m_min / k_n), and must take at least
#: 10 steps (the explicit integrator itself goes unstable near 1.4).
MAX_DT_FACTOR = 0.2


class TablesError(ValueError):
    """A malformed ``paper_tables.yaml``; the message is one line naming path, value and fix."""


# --------------------------------------------------------------------------------------------
# The typed, frozen view of the tables (SI units)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ExperimentPair:
    """One row of Table I: a big and a small wheel of one shape in a common effective gravity.

    Attributes
    ----------
    key : str
        "A", "B" or "C".
    shape : str
        "cylinder" or "lug".
    L_big, L_small : float
        Characteristic length [m] (radius of a cylinder, arm length of a lug wheel).
    D_big, D_small : float
        Width [m].
    g : float
        Effective gravity common to both wheels [m/s^2] (Eq. 6).
    masses : tuple of (float, float)
        The three (M_big, M_small) pairs [kg].
    omegas : tuple of (float, float)
        The four (omega_big, omega_small) pairs [rad/s].
    source : str
        Where in the paper the row comes from.
    """

    key: str
    shape: str
    L_big: float
    L_small: float
    D_big: float
    D_small: float
    g: float
    masses: tuple[tuple[float, float], ...]
    omegas: tuple[tuple[float, float], ...]
    source: str

    def driving_combinations(self):
        """Yield ``(i_mass, i_omega, M_big, M_small, omega_big, omega_small)`` for all 12.

        Table I's driving parameters are the Cartesian product masses x omegas.
        """
        for i, (m_b, m_s) in enumerate(self.masses):
            for j, (w_b, w_s) in enumerate(self.omegas):
                yield i, j, m_b, m_s, w_b, w_s


@dataclass(frozen=True)
class ExperimentCounts:
    """The size of the experimental campaign (Sec. Experiments)."""

    experiments: int
    repetitions: int
    driving_combinations_per_pair: int


@dataclass(frozen=True)
class Apparatus:
    """The effective-gravity rig (Fig. 2, Eq. 6).

    Attributes
    ----------
    spring_force : float
        F_c of the constant-force spring [N].
    effective_gravity : str
        Eq. (6) as printed in the paper.
    """

    spring_force: float
    effective_gravity: str


@dataclass(frozen=True)
class LugWheel:
    """The lug-wheel geometry the paper states in words (Sec. Experiments).

    Attributes
    ----------
    arms : int
        Number of arms (4).
    elbow_position : float
        Elbow position as a fraction of the arm length from the hub (0.5).
    elbow_angle : float
        Included angle at the elbow [rad] (150 deg); the bend is pi minus this.
    """

    arms: int
    elbow_position: float
    elbow_angle: float


@dataclass(frozen=True)
class Claims:
    """The paper's quantitative claims that the replication checks.

    Attributes
    ----------
    slope_predicted : float
        The predicted slope of <X_b> against <X_s> (1).
    slope_tolerance : float
        "within 3 %" of the predicted slope, for all six Table I datasets.
    fig5_power_ratio : float
        The dimensional power ratio big/small of the Fig. 5 Pair C experiments (2.45).
    fig5_pair : str
        The Table I pair of Fig. 5 ("C").
    """

    slope_predicted: float
    slope_tolerance: float
    slope_datasets: int
    fig5_power_ratio: float
    fig5_pair: str
    fig5_experiment_pairs: int


@dataclass(frozen=True)
class DemMaterial:
    """Grain and contact parameters of the paper's DEM (LAMMPS gran/hooke/history), SI.

    Attributes
    ----------
    density : float
        Grain material density rho_s [kg/m^3].
    k_n, k_t : float
        Normal and tangential contact stiffness [N/m].
    gamma_n : float
        Normal damping coefficient [1/s] (LAMMPS: force m_eff gamma_n v_n).
    mu : float
        Friction coefficient [-].
    r_min, r_max : float
        Grain radius range [m], uniformly distributed.
    wheel_sphere_diameter : float
        Diameter of the spheres that make up the wheel [m].
    D : float
        Wheel width [m] (= the sphere diameter).
    """

    density: float
    k_n: float
    k_t: float
    gamma_n: float
    mu: float
    r_min: float
    r_max: float
    radius_distribution: str
    packing: str
    wheel_sphere_diameter: float
    D: float
    wheel_shape: str


@dataclass(frozen=True)
class DemInputs:
    """Dimensional inputs of one DEM test: gravity [m/s^2], bar length [m], mass [kg], omega [rad/s]."""

    g: float
    L: float
    M: float
    omega: float


@dataclass(frozen=True)
class DemPair:
    """One DEM pair of Figs. 6-8: the small and big tests and the quoted dimensionless inputs."""

    mode: str
    small: DemInputs
    big: DemInputs
    rho_tilde_quoted: float
    g_tilde_quoted: float
    source: str


@dataclass(frozen=True)
class DemPairFactors:
    """The big test's inputs over the small test's: (4, 4/3, 16/9, sqrt 3) in the paper."""

    g: float
    L: float
    M: float
    omega: float
    expressions: tuple[str, str, str, str]


@dataclass(frozen=True)
class DemTier:
    """A numerical tier of the DEM runs (a modelling choice, not the paper's).

    Attributes
    ----------
    stiffness_factor : float
        k_n and k_t used over the paper's; damping is rescaled to keep every pair's restitution.
    dt_factor : float
        Time step over sqrt(m_min / k_n_used).
    bed_length_L, bed_depth_L : float
        Bed size in units of the wheel's L.
    duration_t_tilde, sample_interval_t_tilde : float
        Simulated duration and sample interval in units of sqrt(L/g).
    seeds : tuple of int
        Bed seeds.
    modes : mapping of str to mapping of str to float
        Per-mode replacements of the numbers above (``DEM_MODE_CHOICES``), e.g. a stiffer
        contact for the mode whose overlap needs it; empty when every mode shares them.
    settle_stiffness_factor : float or None
        Beds settle at this softer factor and are then stiffened to ``stiffness_factor``
        (``yade_scripts/stiffen_bed.py``); ``None``: they settle at ``stiffness_factor``.
    rest_hold : float or None
        Time a settled bed must stay at rest undamped, in units of sqrt(2 r_min / g)
        (``yade_scripts/rest_bed.py``); ``None``: accepted at the builder's first check below
        the criterion.
    engine : {"yade", "lammps"}
        The DEM engine of its runs (default ``"yade"``).
    engine_version : str or None
        The LAMMPS release its runs are made with (required for ``"lammps"``); part of every
        run's identity, checked against the installed one before a run.
    frame_interval_t_tilde : float or None
        LAMMPS only: its runs record movie frames this often, in units of sqrt(L/g).
    """

    name: str
    description: str
    stiffness_factor: float
    dt_factor: float
    bed_length_L: float
    bed_depth_L: float
    duration_t_tilde: float
    sample_interval_t_tilde: float
    seeds: tuple[int, ...]
    modes: Mapping[str, Mapping[str, float]] = dataclasses.field(default_factory=dict)
    settle_stiffness_factor: float | None = None
    rest_hold: float | None = None
    engine: str = "yade"
    engine_version: str | None = None
    frame_interval_t_tilde: float | None = None

    def for_mode(self, mode: str | None) -> DemTier:
        """The tier's numbers for ``mode`` (its ``modes`` entry applied; ``None``: the base)."""
        if mode is None or mode not in self.modes:
            return self
        return dataclasses.replace(self, modes={}, **self.modes[mode])


@dataclass(frozen=True)
class Modelling:
    """Choices this package makes that are not the paper's numbers (each justified in the YAML)."""

    rft_xi: float
    standard_gravity: float
    lug_elbow_angle: float
    dem_gamma_t: float
    wheel_length_scale: Mapping[str, str]
    dem_tiers: Mapping[str, DemTier]
    justifications: Mapping[str, str]


@dataclass(frozen=True)
class Dem:
    """The DEM section of the paper."""

    material: DemMaterial
    pair_factors: DemPairFactors
    pairs: Mapping[str, DemPair]
    engine: str


@dataclass(frozen=True)
class PaperTables:
    """Everything in ``paper_tables.yaml``, validated and in SI units."""

    experiments: Mapping[str, ExperimentPair]
    experiment_counts: ExperimentCounts
    apparatus: Apparatus
    lug_wheel: LugWheel
    claims: Claims
    dem: Dem
    modelling: Modelling
    path: Path


# --------------------------------------------------------------------------------------------
# Validation primitives: each names the YAML path of what it rejects
# --------------------------------------------------------------------------------------------


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe YAML loader that rejects duplicate mapping keys (PyYAML keeps the last silently)."""


def _construct_unique_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, str | int | float | bool | type(None)):
            raise TablesError(
                f"line {key_node.start_mark.line + 1}: a key must be a plain name, got a "
                f"{type(key).__name__} {excerpt(key)}; write the key as text"
            )
        if key in seen:
            raise TablesError(
                f"line {key_node.start_mark.line + 1}: duplicate key {excerpt(key)}; keep only one"
            )
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(
    yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_unique_mapping
)
# YAML 1.1 (PyYAML) reads 1.6411e4 as a string: it wants a dot and a signed exponent. Read every
# plain decimal with an exponent as a number, as YAML 1.2 and every other reader do.
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+0123456789."),
)


def _check_shape(text: str, path) -> None:
    """Refuse, before building anything, YAML too deep, too long a value, or an alias bomb.

    Walks the parser's events (which neither recurse nor expand aliases) counting the values
    each anchor stands for, so a 400-byte file whose aliases expand to 10^9 values is refused
    in milliseconds instead of taking minutes and gigabytes.
    """
    sizes: dict[str, int] = {}
    stack: list[list] = []  # [anchor, values so far] of each open mapping or sequence
    total = 0

    def add(n, mark):
        nonlocal total
        total += n
        if stack:
            stack[-1][1] += n
        if total > MAX_YAML_NODES:
            raise TablesError(f"{path}: line {mark.line + 1}: aliases expand to more than "
                              f"{MAX_YAML_NODES} values (an alias bomb?); write the values out")

    for event in yaml.parse(text, Loader=yaml.SafeLoader):
        mark = event.start_mark
        if isinstance(event, yaml.CollectionStartEvent):
            if len(stack) >= MAX_YAML_DEPTH:
                raise TablesError(f"{path}: line {mark.line + 1}: nested deeper than "
                                  f"{MAX_YAML_DEPTH} levels; the tables are at most 6 deep")
            stack.append([event.anchor, 1])
        elif isinstance(event, yaml.CollectionEndEvent):
            anchor, n = stack.pop()
            if anchor is not None:
                sizes[anchor] = n
            total -= n  # counted again, as a whole, by add()
            add(n, mark)
        elif isinstance(event, yaml.ScalarEvent):
            if len(event.value) > MAX_YAML_SCALAR:
                raise TablesError(f"{path}: line {mark.line + 1}: a value of {len(event.value)} "
                                  f"characters ({event.value[:20]!r}...); values are at most "
                                  f"{MAX_YAML_SCALAR}")
            if event.anchor is not None:
                sizes[event.anchor] = 1
            add(1, mark)
        elif isinstance(event, yaml.AliasEvent):
            add(sizes.get(event.anchor, 1), mark)


def _join(path: str, key: str) -> str:
    return key if path == TOP else f"{path}.{key}"


def _mapping(node: Any, path: str, required: tuple[str, ...], optional: tuple[str, ...] = ()):
    if not isinstance(node, Mapping):
        raise TablesError(f"{path}: must be a mapping with keys {list(required)}, got {excerpt(node)}")
    allowed = set(required) | set(optional)
    for key in node:
        if key not in allowed:
            raise TablesError(
                f"{_join(path, str(key))}: unknown key; expected one of {sorted(allowed)}"
            )
    for key in required:
        if key not in node:
            raise TablesError(
                f"{_join(path, key)}: missing; add it (see the shipped paper_tables.yaml)"
            )
    return node


def _number(node: Any, path: str, unit: str, *, positive: bool = True) -> float:
    if isinstance(node, bool) or not isinstance(node, int | float):
        hint = ""
        if isinstance(node, str) and re.fullmatch(r"\s*[-+]?[\d.]+[eE][-+]?\d+\s*", node):
            hint = " (quoted? write it unquoted, e.g. 1.6411e+4)"
        raise TablesError(f"{path}: must be a number in {unit}, got {excerpt(node)}{hint}")
    try:
        value = float(node)
    except OverflowError:  # an integer past 1.8e308
        value = math.inf
    if not math.isfinite(value):
        raise TablesError(f"{path}: must be a finite number in {unit}, got {excerpt(node)}")
    if positive and value <= 0:
        raise TablesError(f"{path}: must be > 0 {unit}, got {excerpt(node)}")
    if not positive and value < 0:
        raise TablesError(f"{path}: must be >= 0 {unit}, got {excerpt(node)}")
    _magnitude(value, node, path, unit)
    return value


def _magnitude(value: float, node: Any, path: str, unit: str = "") -> None:
    if value != 0 and not MIN_MAGNITUDE <= abs(value) <= MAX_MAGNITUDE:
        raise TablesError(f"{path}: {value:g} {unit} is outside {MIN_MAGNITUDE:g} to "
                          f"{MAX_MAGNITUDE:g}, where every table value lies; check the value "
                          "and its unit")


def _integer(node: Any, path: str, *, minimum: int = 1) -> int:
    if isinstance(node, bool) or not isinstance(node, int):
        raise TablesError(f"{path}: must be an integer, got {excerpt(node)}")
    if node < minimum:
        raise TablesError(f"{path}: must be >= {minimum}, got {excerpt(node)}")
    return node


def _string(node: Any, path: str, choices: tuple[str, ...] | None = None) -> str:
    if not isinstance(node, str) or not node.strip():
        raise TablesError(f"{path}: must be a non-empty string, got {excerpt(node)}")
    if choices is not None and node not in choices:
        raise TablesError(f"{path}: must be one of {list(choices)}, got {excerpt(node)}")
    return node


def _sequence(node: Any, path: str, length: int | None, what: str) -> list:
    if not isinstance(node, list):
        raise TablesError(f"{path}: must be a list of {what}, got {excerpt(node)}")
    if length is not None and len(node) != length:
        raise TablesError(f"{path}: must have {length} entries ({what}), got {len(node)}")
    if not node:
        raise TablesError(f"{path}: must not be empty ({what})")
    return node


def _big_small(node: Any, path: str, unit: str, scale: float) -> tuple[float, float]:
    pair = _sequence(node, path, 2, f"[big, small] in {unit}")
    return tuple(_number(v, f"{path}[{i}]", unit) * scale for i, v in enumerate(pair))


_FACTOR = re.compile(r"^\s*(?:(\d+(?:\.\d*)?)\s*(?:/\s*(\d+(?:\.\d*)?))?|sqrt\((\d+(?:\.\d*)?)\))\s*$")


def _factor(node: Any, path: str) -> float:
    """Parse a pair factor written as the paper prints it: "4", "4/3", "16/9" or "sqrt(3)"."""
    if isinstance(node, float) and not isinstance(node, bool):
        text = repr(node)
    elif isinstance(node, int) and not isinstance(node, bool):
        text = str(node) if node.bit_length() < 1100 else "inf"  # str() stops at 4300 digits
    else:
        text = node
    match = _FACTOR.match(text) if isinstance(text, str) and len(text) < 1000 else None
    if match is None:
        raise TablesError(f"{path}: must be a number, 'a/b' or 'sqrt(a)', got {excerpt(node)}")
    num, den, root = match.groups()
    if den is not None and float(den) == 0:
        raise TablesError(f"{path}: {excerpt(node)} divides by zero; write a/b with b > 0")
    value = math.sqrt(float(root)) if root is not None else float(num) / float(den or 1)
    if not math.isfinite(value):
        raise TablesError(f"{path}: must be a finite number, got {excerpt(node)}")
    if value <= 0:
        raise TablesError(f"{path}: must be > 0, got {excerpt(node)}")
    _magnitude(value, node, path)
    return value


# --------------------------------------------------------------------------------------------
# Block parsers
# --------------------------------------------------------------------------------------------


def _check_units(node: Any) -> None:
    _mapping(node, "units", tuple(EXPECTED_UNITS))
    for block, expected in EXPECTED_UNITS.items():
        declared = _mapping(node[block], f"units.{block}", tuple(expected))
        for field, unit in expected.items():
            if str(declared[field]) != unit:
                raise TablesError(
                    f"units.{block}.{field}: the loader converts from {unit!r}, got "
                    f"{excerpt(declared[field])}; write the values in {unit}"
                )


def _experiment(node: Any, key: str) -> ExperimentPair:
    path = f"experiments.{key}"
    _mapping(node, path, ("source", "shape", "L", "D", "g", "masses", "omegas"))
    masses = _sequence(node["masses"], f"{path}.masses", 3, "[big, small] mass pairs in kg")
    omegas = _sequence(node["omegas"], f"{path}.omegas", 4, "[big, small] speed pairs in deg/s")
    L_big, L_small = _big_small(node["L"], f"{path}.L", "cm", CM)
    D_big, D_small = _big_small(node["D"], f"{path}.D", "cm", CM)
    return ExperimentPair(
        key=key,
        shape=_string(node["shape"], f"{path}.shape", ("cylinder", "lug")),
        L_big=L_big,
        L_small=L_small,
        D_big=D_big,
        D_small=D_small,
        g=_number(node["g"], f"{path}.g", "m/s^2"),
        masses=tuple(
            _big_small(m, f"{path}.masses[{i}]", "kg", 1.0) for i, m in enumerate(masses)
        ),
        omegas=tuple(
            _big_small(w, f"{path}.omegas[{i}]", "deg/s", DEG) for i, w in enumerate(omegas)
        ),
        source=_string(node["source"], f"{path}.source"),
    )


def _claims(node: Any) -> Claims:
    _mapping(node, "claims", ("table1_slopes", "fig5_power_ratio"))
    slopes = _mapping(
        node["table1_slopes"], "claims.table1_slopes", ("source", "predicted", "tolerance", "datasets")
    )
    fig5 = _mapping(
        node["fig5_power_ratio"], "claims.fig5_power_ratio",
        ("source", "value", "pair", "experiment_pairs"),
    )
    _string(slopes["source"], "claims.table1_slopes.source")
    _string(fig5["source"], "claims.fig5_power_ratio.source")
    return Claims(
        slope_predicted=_number(slopes["predicted"], "claims.table1_slopes.predicted", "1"),
        slope_tolerance=_number(slopes["tolerance"], "claims.table1_slopes.tolerance", "1"),
        slope_datasets=_integer(slopes["datasets"], "claims.table1_slopes.datasets"),
        fig5_power_ratio=_number(fig5["value"], "claims.fig5_power_ratio.value", "1"),
        fig5_pair=_string(fig5["pair"], "claims.fig5_power_ratio.pair", ("A", "B", "C")),
        fig5_experiment_pairs=_integer(
            fig5["experiment_pairs"], "claims.fig5_power_ratio.experiment_pairs"
        ),
    )


def _dem_inputs(node: Any, path: str) -> DemInputs:
    _mapping(node, path, ("g", "L", "M", "omega"))
    units = EXPECTED_UNITS["dem_pairs"]
    return DemInputs(**{k: _number(node[k], f"{path}.{k}", units[k]) for k in ("g", "L", "M", "omega")})


def _dem(node: Any) -> Dem:
    _mapping(node, "dem", ("source", "engine", "material", "wheel", "pair_factors", "pairs"))
    _string(node["source"], "dem.source")
    mat = _mapping(
        node["material"], "dem.material",
        ("source", "density", "k_n", "k_t", "gamma_n", "mu", "r_min", "r_max",
         "radius_distribution", "packing"),
    )
    wheel = _mapping(node["wheel"], "dem.wheel", ("source", "sphere_diameter", "D", "shape"))
    _string(mat["source"], "dem.material.source")
    _string(wheel["source"], "dem.wheel.source")
    u = EXPECTED_UNITS["dem_material"]
    r_min = _number(mat["r_min"], "dem.material.r_min", "mm") * MM
    r_max = _number(mat["r_max"], "dem.material.r_max", "mm") * MM
    if r_max < r_min:
        raise TablesError(
            f"dem.material.r_max: must be >= r_min ({r_min / MM} mm), got {mat['r_max']!r}"
        )
    material = DemMaterial(
        density=_number(mat["density"], "dem.material.density", u["density"]),
        k_n=_number(mat["k_n"], "dem.material.k_n", u["k_n"]),
        k_t=_number(mat["k_t"], "dem.material.k_t", u["k_t"]),
        gamma_n=_number(mat["gamma_n"], "dem.material.gamma_n", u["gamma_n"]),
        mu=_number(mat["mu"], "dem.material.mu", "(dimensionless)"),
        r_min=r_min,
        r_max=r_max,
        radius_distribution=_string(mat["radius_distribution"], "dem.material.radius_distribution", ("linear",)),
        packing=_string(mat["packing"], "dem.material.packing", ("planar",)),
        wheel_sphere_diameter=_number(wheel["sphere_diameter"], "dem.wheel.sphere_diameter", "mm") * MM,
        D=_number(wheel["D"], "dem.wheel.D", "mm") * MM,
        wheel_shape=_string(wheel["shape"], "dem.wheel.shape", ("bar",)),
    )
    fac = _mapping(node["pair_factors"], "dem.pair_factors", ("source", "g", "L", "M", "omega"))
    _string(fac["source"], "dem.pair_factors.source")
    factors = DemPairFactors(
        **{k: _factor(fac[k], f"dem.pair_factors.{k}") for k in ("g", "L", "M", "omega")},
        expressions=tuple(str(fac[k]) for k in ("g", "L", "M", "omega")),
    )
    pairs_node = _mapping(node["pairs"], "dem.pairs", DEM_MODES)
    pairs = {}
    for mode in DEM_MODES:
        path = f"dem.pairs.{mode}"
        p = _mapping(pairs_node[mode], path, ("source", "small", "big", "rho_tilde", "g_tilde"))
        pairs[mode] = DemPair(
            mode=mode,
            small=_dem_inputs(p["small"], f"{path}.small"),
            big=_dem_inputs(p["big"], f"{path}.big"),
            rho_tilde_quoted=_number(p["rho_tilde"], f"{path}.rho_tilde", "(dimensionless)"),
            g_tilde_quoted=_number(p["g_tilde"], f"{path}.g_tilde", "(dimensionless)"),
            source=_string(p["source"], f"{path}.source"),
        )
    return Dem(
        material=material,
        pair_factors=factors,
        pairs=pairs,
        engine=_string(node["engine"], "dem.engine"),
    )


def _dem_tier_modes(node: Any, path: str) -> dict[str, dict[str, float]]:
    _mapping(node, path, (), DEM_MODES)
    out = {}
    for mode, choices in node.items():
        _mapping(choices, f"{path}.{mode}", (), DEM_MODE_CHOICES)
        out[mode] = {k: _number(v, f"{path}.{mode}.{k}", DEM_MODE_CHOICES[k])
                     for k, v in choices.items()}
    return out


def _dem_tier(node: Any, name: str) -> DemTier:
    path = f"modelling.dem_tiers.{name}"
    fields = ("description", "stiffness_factor", "dt_factor", "bed_length_L", "bed_depth_L",
              "duration_t_tilde", "sample_interval_t_tilde", "seeds")
    _mapping(node, path, fields, ("modes", "settle_stiffness_factor", "rest_hold", "engine",
                                  "engine_version", "frame_interval_t_tilde"))
    engine = _string(node.get("engine", "yade"), f"{path}.engine")
    if engine not in DEM_ENGINES:
        raise TablesError(f"{path}.engine: {engine!r} is not one of {list(DEM_ENGINES)}")
    version = node.get("engine_version")
    if engine == "lammps" and version is None:
        raise TablesError(f"{path}.engine_version: missing; name the LAMMPS release its runs "
                          "are made with, e.g. \"20210929\" (lmp -h prints it)")
    seeds = _sequence(node["seeds"], f"{path}.seeds", None, "integer seeds")
    tier = DemTier(
        name=name,
        description=_string(node["description"], f"{path}.description"),
        stiffness_factor=_number(node["stiffness_factor"], f"{path}.stiffness_factor", "(k used / k paper)"),
        dt_factor=_number(node["dt_factor"], f"{path}.dt_factor", "(dt / sqrt(m_min/k_n))"),
        bed_length_L=_number(node["bed_length_L"], f"{path}.bed_length_L", "L"),
        bed_depth_L=_number(node["bed_depth_L"], f"{path}.bed_depth_L", "L"),
        duration_t_tilde=_number(node["duration_t_tilde"], f"{path}.duration_t_tilde", "sqrt(L/g)"),
        sample_interval_t_tilde=_number(
            node["sample_interval_t_tilde"], f"{path}.sample_interval_t_tilde", "sqrt(L/g)"
        ),
        seeds=tuple(_integer(s, f"{path}.seeds[{i}]", minimum=0) for i, s in enumerate(seeds)),
        modes=_dem_tier_modes(node.get("modes", {}), f"{path}.modes"),
        settle_stiffness_factor=(None if node.get("settle_stiffness_factor") is None else _number(
            node["settle_stiffness_factor"], f"{path}.settle_stiffness_factor",
            "(k used / k paper)")),
        rest_hold=(None if node.get("rest_hold") is None else _number(
            node["rest_hold"], f"{path}.rest_hold", "sqrt(2 r_min / g)")),
        engine=engine,
        frame_interval_t_tilde=(None if node.get("frame_interval_t_tilde") is None else _number(
            node["frame_interval_t_tilde"], f"{path}.frame_interval_t_tilde", "sqrt(L/g)")),
        engine_version=None if version is None else _string(str(version),
                                                             f"{path}.engine_version"),
    )
    if tier.dt_factor > MAX_DT_FACTOR:
        raise TablesError(
            f"{path}.dt_factor: must be <= {MAX_DT_FACTOR} (at least 10 steps per collision of "
            f"the lightest grains), got {tier.dt_factor:g}; the tiers use 0.025 to 0.1"
        )
    repeated = sorted({s for s in tier.seeds if tier.seeds.count(s) > 1})
    if repeated:
        raise TablesError(f"{path}.seeds: {repeated} given more than once; each seed is a bed, "
                          "so a repeat is the same run twice; list distinct seeds")
    if tier.settle_stiffness_factor is not None and not (
            tier.settle_stiffness_factor < tier.stiffness_factor):
        raise TablesError(
            f"{path}.settle_stiffness_factor: must be below stiffness_factor "
            f"({tier.stiffness_factor}), got {tier.settle_stiffness_factor}; drop it to settle "
            "beds at their own stiffness"
        )
    if tier.sample_interval_t_tilde > tier.duration_t_tilde:
        raise TablesError(
            f"{path}.sample_interval_t_tilde: must not exceed duration_t_tilde "
            f"({tier.duration_t_tilde}), got {tier.sample_interval_t_tilde}"
        )
    return tier


def _modelling(node: Any, lug: LugWheel) -> Modelling:
    keys = ("rft_xi", "standard_gravity", "wheel_length_scale", "dem_tangential_damping", "dem_tiers")
    _mapping(node, "modelling", keys)
    justifications = {}
    for key in ("rft_xi", "standard_gravity", "dem_tangential_damping"):
        block = _mapping(node[key], f"modelling.{key}", ("value", "justification"))
        justifications[key] = _string(block["justification"], f"modelling.{key}.justification")
    lengths = _mapping(node["wheel_length_scale"], "modelling.wheel_length_scale", SHAPES)
    tiers = _mapping(node["dem_tiers"], "modelling.dem_tiers", DEM_TIERS)
    return Modelling(
        rft_xi=_number(node["rft_xi"]["value"], "modelling.rft_xi.value", "N/m^3"),
        standard_gravity=_number(
            node["standard_gravity"]["value"], "modelling.standard_gravity.value", "m/s^2"
        ),
        lug_elbow_angle=math.pi - lug.elbow_angle,
        dem_gamma_t=_number(
            node["dem_tangential_damping"]["value"], "modelling.dem_tangential_damping.value",
            "1/s", positive=False,
        ),
        wheel_length_scale={
            s: _string(lengths[s], f"modelling.wheel_length_scale.{s}") for s in SHAPES
        },
        dem_tiers={name: _dem_tier(tiers[name], name) for name in DEM_TIERS},
        justifications=justifications,
    )


def parse_tables(raw: Any, path: Path | str = "<memory>") -> PaperTables:
    """Validate a parsed YAML document and return it in SI units.

    Parameters
    ----------
    raw : mapping
        The document as ``yaml.safe_load`` returns it.
    path : path-like
        Where it came from (recorded on the result).

    Raises
    ------
    TablesError
        On the first malformed field, naming its YAML path.
    """
    top = ("units", "experiments", "experiment_counts", "apparatus", "lug_wheel", "claims", "dem",
           "modelling")
    _mapping(raw, TOP, top)
    _check_units(raw["units"])
    exp_node = _mapping(raw["experiments"], "experiments", ("A", "B", "C"))
    experiments = {key: _experiment(exp_node[key], key) for key in ("A", "B", "C")}

    counts = _mapping(
        raw["experiment_counts"], "experiment_counts",
        ("source", "experiments", "repetitions", "driving_combinations_per_pair"),
    )
    _string(counts["source"], "experiment_counts.source")
    experiment_counts = ExperimentCounts(
        experiments=_integer(counts["experiments"], "experiment_counts.experiments"),
        repetitions=_integer(counts["repetitions"], "experiment_counts.repetitions"),
        driving_combinations_per_pair=_integer(
            counts["driving_combinations_per_pair"],
            "experiment_counts.driving_combinations_per_pair",
        ),
    )
    for key, pair in experiments.items():
        n = len(pair.masses) * len(pair.omegas)
        if n != experiment_counts.driving_combinations_per_pair:
            raise TablesError(
                f"experiments.{key}: {n} driving combinations, but "
                f"experiment_counts.driving_combinations_per_pair is "
                f"{experiment_counts.driving_combinations_per_pair}"
            )

    app = _mapping(raw["apparatus"], "apparatus", ("source", "spring_force", "effective_gravity"))
    _string(app["source"], "apparatus.source")
    apparatus = Apparatus(
        spring_force=_number(app["spring_force"], "apparatus.spring_force", "N"),
        effective_gravity=_string(app["effective_gravity"], "apparatus.effective_gravity"),
    )
    lug_node = _mapping(
        raw["lug_wheel"], "lug_wheel", ("source", "arms", "elbow_position", "elbow_angle_deg")
    )
    _string(lug_node["source"], "lug_wheel.source")
    elbow_deg = _number(lug_node["elbow_angle_deg"], "lug_wheel.elbow_angle_deg", "deg")
    if elbow_deg > 180:
        raise TablesError(f"lug_wheel.elbow_angle_deg: must be <= 180 deg, got {elbow_deg!r}")
    position = _number(lug_node["elbow_position"], "lug_wheel.elbow_position", "(fraction of L)")
    if position >= 1:
        raise TablesError(f"lug_wheel.elbow_position: must be < 1 (a fraction of L), got {position!r}")
    lug = LugWheel(
        arms=_integer(lug_node["arms"], "lug_wheel.arms"),
        elbow_position=position,
        elbow_angle=elbow_deg * DEG,
    )
    return PaperTables(
        experiments=experiments,
        experiment_counts=experiment_counts,
        apparatus=apparatus,
        lug_wheel=lug,
        claims=_claims(raw["claims"]),
        dem=_dem(raw["dem"]),
        modelling=_modelling(raw["modelling"], lug),
        path=Path(path),
    )


def load_tables(path: Path | str | None = None) -> PaperTables:
    """Read, validate and convert ``paper_tables.yaml`` (the shipped one by default).

    Parameters
    ----------
    path : path-like, optional
        The YAML file; defaults to the shipped ``paper_tables.yaml``
        (:func:`replication.resources.tables_path`: the checkout's, or the wheel's copy).

    Returns
    -------
    PaperTables
        Frozen dataclasses in SI units.

    Raises
    ------
    TablesError
        One line naming the YAML path, the value and what was expected.
    """
    if path is None:
        try:
            path = tables_path()
        except ResourceMissing as exc:
            raise TablesError(str(exc)) from None
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read(MAX_YAML_BYTES + 1)
    except OSError as exc:
        raise TablesError(f"{path}: cannot be read ({exc.strerror}); pass an existing YAML file") from None
    if len(data) > MAX_YAML_BYTES:
        raise TablesError(f"{path}: larger than {MAX_YAML_BYTES} bytes; the tables are about "
                          "11 kB, so this is not a paper_tables.yaml")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise TablesError(f"{path}: line {line}: byte 0x{data[exc.start]:02x} is not UTF-8; save "
                          "the file as UTF-8") from None
    try:
        _check_shape(text, path)
        raw = yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else "unknown position"
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise TablesError(f"{path}: not valid YAML at {where}: {problem}") from None
    return parse_tables(raw, path)
