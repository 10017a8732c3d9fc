"""The typed, frozen view of ``paper_tables.yaml``, in SI units."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path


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
        The engine release its runs are made with (required by an engine that pins none,
        LAMMPS: ``replication.dem.tiers.check_engines``); part of every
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
