"""Frozen, engine-neutral DEM scene specs and their hashes.

A spec holds only what its run needs (physics and numerics, SI units); its identity is
``replication.datasets.spec_hash`` of its canonical JSON, which also names its cache folder.
Engine details that change results (the YADE size classes and damping-fix period) sit in a
separate ``engine`` block of the run's JSON so another engine can ignore them.  What an engine
makes of a spec (its scene kind, builder and input) is asked of the engine object
(``replication.dem.engines``).  The grains, the contact law and the time-step rule are
:mod:`replication.dem.contact`'s.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, replace

from replication.datasets import spec_hash

from . import engines
from .contact import ACCURATE_DT_FACTOR, STABILITY_SAFETY, ContactSpec, _positive  # noqa: F401
from .engines.base import kind_on  # noqa: F401 - named here by the xi calibration
from .engines.schema import WHEEL_SERIES
from .errors import SpecError

#: Simulated time each bed-settling phase may take at most [units of sqrt(L/g)].
SETTLE_BUDGET_T = 40.0
#: Stiffness ratio of one stage of ``stiffen_bed.py`` [-]: each stage over-presses the bed by
#: this factor (its overlaps, set by the softer contacts, now carry that much more force).
STIFFEN_STAGE_FACTOR = 2.0
#: Step of the damped settling phases, in units of sqrt(m_min / k) [-] (``BedSpec.settle_dt``).
SETTLE_STEP_FACTOR = 0.15


#: The YADE release the YADE scenes are run with (Debian's ``yade``) unless a spec names
#: another; part of every YADE spec's identity.
YADE_RELEASE = engines.YADE.default_release


@dataclass(frozen=True)
class EngineOptions:
    """Which DEM engine runs a scene, and its options that change results (hashed with it).

    Attributes
    ----------
    name : {"yade", "lammps"}
        ``"yade"``: YADE, the package's first engine (``yade_scripts/``); ``"lammps"``: the
        paper's engine (``lammps_scripts/``; its ``gran/hooke/history`` is the exact law).
    version : str or None
        The engine's release the scene is run with (``"20210929"`` for LAMMPS, ``"2023.02a"``
        for YADE), part of its identity so that another release never reuses its results; the
        runner refuses to run it with another.  Required for LAMMPS; YADE's defaults to
        ``YADE_RELEASE``.
    n_size_classes : int
        YADE only: grain materials by radius class (placeholder damping close to exact before
        the fix).
    fixer_period : int
        YADE only: steps between exact-damping fixes of grain-grain contacts (wheel contacts:
        every step).
    """

    name: str = engines.DEFAULT.name
    version: str | None = None
    n_size_classes: int = 8
    fixer_period: int = 5

    def __post_init__(self):
        try:
            engine = self.engine
        except ValueError as exc:
            raise SpecError(str(exc)) from None
        if engine.needs_release and not self.version:
            raise SpecError(f"engine.version: a {engine.label} scene needs the release it runs "
                            "with, e.g. '20210929' (engine_version of its tier)")

    @property
    def engine(self) -> engines.Engine:
        """The engine object (``replication.dem.engines``)."""
        return engines.engine(self.name)

    @property
    def release(self) -> str:
        """The engine release the scene runs with."""
        return self.version or self.engine.default_release

    def to_json(self) -> dict:
        """Its hashed fields: the engine's name and release, and the options of its own that
        change results (``Engine.options_json``)."""
        return self.engine.options_json(self)


@dataclass(frozen=True)
class BedSpec:
    """A settled, effectively-2D bed (size in units of the wheel's L).

    Attributes
    ----------
    contact : ContactSpec
    g : float  [m/s^2]
    L : float  [m], the wheel length that sets the bed's size
    length_L, depth_L : float  [-]
    seed : int
    settle_speed_factor : float  [-], max grain speed at rest / sqrt(g 2 r_min)
    engine : EngineOptions
        The engine that builds it and runs on it.  A LAMMPS bed settles at its own contacts
        (no ``stiffened_from``) and holds itself at rest in the same scene.
    stiffened_from : float or None  [-], the bed settled (``build_bed.py``) at this softer
        stiffness factor f_0 and was then stiffened to ``contact.stiffness_factor``
        (``stiffen_bed.py``, ``STIFFEN_STAGE_FACTOR`` per stage); ``None``: settled at its own
        contacts.  Left out of the hashed spec when ``None``, so other beds keep their hash.
    rest_hold : float or None  [-], the bed, once settled (and stiffened), must stay at rest
        undamped at the run's step for this time in units of sqrt(2 r_min / g), settling again
        with damping until it does (``rest_bed.py``); ``None``: accepted at the builder's first
        check below the criterion, which a bed that is about to collapse can pass at a lull
        (docs/known_problems.md).  Left out of the hashed spec when ``None``.
    settle_step_factor : float or None  [-], the step of its damped settling phases (the
        stiffening stages and the hold's) in units of sqrt(m_min / k); ``None``:
        ``SETTLE_STEP_FACTOR``.  Left out of the hashed spec when ``None``.  A soft bed it is
        stiffened from settles at the default (``settled_at``).  Measured need: the 39.2 m/s^2
        fidelity bed stiffened from f = 0.1 does not settle in its 0.8 stage at 0.15 (bursts
        to 93 mm/s over 1.3e5 steps; docs/known_problems.md) and settled in 36,000 steps at
        half of it (0.0707).
    imported_from : EngineOptions or None
        A YADE bed that is another engine's bed, read from its engine-neutral ``bed.npz``
        (``yade_scripts/import_bed.py``): the same grains, walls and velocities, so runs in
        both engines start from one state.  Its ``parent`` is that engine's bed of the same
        fields.  Left out of the hashed spec when ``None``.
    scaled_from : BedSpec or None
        A LAMMPS bed that is another test's settled bed in this one's units (``scaled_to``,
        ``lammps_scripts/scale_bed.py``): the bed of an exact scaled twin, not a new fill.  Its
        ``parent`` is that bed.  Left out of the hashed spec when ``None``.
    """

    contact: ContactSpec
    g: float
    L: float
    length_L: float
    depth_L: float
    seed: int
    settle_speed_factor: float = 0.01
    engine: EngineOptions = field(default_factory=EngineOptions)
    stiffened_from: float | None = None
    rest_hold: float | None = None
    settle_step_factor: float | None = None
    imported_from: EngineOptions | None = None
    scaled_from: BedSpec | None = None

    def __post_init__(self):
        for name in ("g", "L", "length_L", "depth_L", "settle_speed_factor"):
            _positive(f"bed.{name}", getattr(self, name))
        if self.rest_hold is not None:
            _positive("bed.rest_hold", self.rest_hold)
        if self.settle_step_factor is not None:
            _positive("bed.settle_step_factor", self.settle_step_factor)
        self.engine.engine.check_bed(self)
        f0 = self.stiffened_from
        if f0 is not None and not (math.isfinite(f0) and 0 < f0 < self.contact.stiffness_factor):
            raise SpecError(f"bed.stiffened_from: {f0!r}; give the softer stiffness factor the "
                            f"bed settled at, 0 < f_0 < {self.contact.stiffness_factor}")

    def scaled_to(self, g: float, L: float) -> BedSpec:
        """This bed in the units of a test at gravity ``g`` [m/s^2] and length ``L`` [m]: its
        grains' positions, radii and velocities rescaled, not a new fill."""
        contact = self.contact.scaled(g / self.g, L / self.L)
        return BedSpec(contact=contact, g=g, L=L, length_L=self.length_L, depth_L=self.depth_L,
                       seed=self.seed, settle_speed_factor=self.settle_speed_factor,
                       engine=self.engine, scaled_from=self)

    def fields_json(self) -> dict:
        """Its hashed fields (``stiffened_from``, ``rest_hold`` and ``settle_step_factor`` only
        when set, so other beds keep their hash)."""
        d = asdict(self)
        d["engine"] = self.engine.to_json()
        if self.imported_from is not None:
            d["imported_from"] = self.imported_from.to_json()
        if self.scaled_from is not None:
            d["scaled_from"] = self.scaled_from.fields_json()
        for name in ("stiffened_from", "rest_hold", "settle_step_factor", "imported_from",
                     "scaled_from"):
            if d[name] is None:
                del d[name]
        return d

    def to_json(self) -> dict:
        return {**self.fields_json(), "kind": "dem_bed"}

    def settled_at(self, stiffness_factor: float) -> BedSpec:
        """The same bed with contacts of ``stiffness_factor``, settled at them from its fill (no
        rest hold, the default settling step)."""
        return replace(self, contact=replace(self.contact, stiffness_factor=stiffness_factor),
                       stiffened_from=None, rest_hold=None, settle_step_factor=None)

    @property
    def parent(self) -> BedSpec | None:
        """The bed its builder starts from (``Engine.bed_parent``): the same bed before its
        rest hold, the soft bed a stiffened bed starts from, the bed an imported or a scaled
        bed is of; ``None`` for a bed settled from its fill (a LAMMPS builder holds its bed at
        rest itself)."""
        return self.engine.engine.bed_parent(self)

    @property
    def builder(self) -> str:
        """The script in its engine's scripts folder that makes it."""
        return self.engine.engine.bed_builder(self)

    @property
    def result_file(self) -> str:
        """The file its builder writes: YADE's saved scene, or LAMMPS's engine-neutral bed."""
        return self.engine.engine.bed_result(self)

    @property
    def scene_kind(self) -> str:
        """Its kind in ``replication.dem.runner.SCENE_CODE`` (``Engine.bed_kind``)."""
        return self.engine.engine.bed_kind(self)

    def stages(self) -> list[dict]:
        """Stiffening stages: f_0 times ``STIFFEN_STAGE_FACTOR``^k up to the target f, each
        with its run step and settling step [s] (the contact's time-step rule at that f)."""
        f, target, out = self.stiffened_from, self.contact.stiffness_factor, []
        while f < target:
            f = min(f * STIFFEN_STAGE_FACTOR, target)
            bed = replace(self.settled_at(f), settle_step_factor=self.settle_step_factor)
            out.append({"stiffness_factor": f, "law": bed.contact.law, "dt": bed.contact.dt,
                        "settle_dt": bed.settle_dt})
        return out

    @property
    def hash(self) -> str:
        return spec_hash(self.to_json())

    def yade_input(self, parent_file: str | None = None) -> dict:
        """The JSON its builder reads (``Engine.bed_input``; ``parent_file``: the result of its
        ``parent``)."""
        return self.engine.engine.bed_input(self, parent_file)

    @property
    def settle_dt(self) -> float:
        """Step of the damped settling phases [s]: ``settle_step_factor`` (default
        ``SETTLE_STEP_FACTOR``) sqrt(m_min / k), within the stability rule."""
        factor = SETTLE_STEP_FACTOR if self.settle_step_factor is None else self.settle_step_factor
        return min(factor * self.contact.time_unit, self.contact.dt_limit)

    @property
    def max_settle_steps(self) -> int:
        """Step budget of each settling phase: ``SETTLE_BUDGET_T`` sqrt(L/g), at least 1e5 steps.

        Stiff contacts take small steps and weak gravity settles slowly; a fixed step count
        would stop a stiff or a Moon bed's fall midway (at the paper's stiffness 1e5 steps are
        0.05 s, about the fall time).
        """
        budget_s = SETTLE_BUDGET_T * math.sqrt(self.L / self.g)
        return max(100_000, int(math.ceil(budget_s / self.settle_dt)))


@dataclass(frozen=True)
class BedWindow:
    """A moving window of bed around the wheel (leave out what the run does not need).

    Attributes
    ----------
    behind_L : float  [-], grains more than this many L behind the hub are erased
    ahead_L : float  [-], a fresh settled segment is added when the front wall is nearer
    segment_L : float  [-], length of the added segment (the bed's first segment_L L)
    """

    behind_L: float = 1.0
    ahead_L: float = 2.0
    segment_L: float = 0.5

    def __post_init__(self):
        for name in ("behind_L", "ahead_L", "segment_L"):
            _positive(f"window.{name}", getattr(self, name))


@dataclass(frozen=True)
class WheelRunSpec:
    """One bar-wheel run on a bed.

    Attributes
    ----------
    mode, size : str  ("walking" | "trudging" | "skipping", "small" | "big")
    bed : BedSpec  (its g and L are the run's)
    M : float  [kg];  omega : float  [rad/s]
    sphere_diameter : float  [m], the bar's spheres; n = L / d of them
    duration_t_tilde, sample_interval_t_tilde : float  [-]
    snapshot_t_tilde : tuple of float  [-]
    hub_height_L : float  [-], hub above the local surface at t = 0, in units of L
    initial_angle : float  [rad], 0 = bar horizontal
    start_x_L : float  [-], hub x at t = 0 from the bed's rear wall
    exit_height_L : float  [-], grains above this many L are removed and counted
    stop_before_wall_L : float  [-], the run stops when the hub gets this close to the front
        wall (fixed bed only)
    window : BedWindow or None  (None: the fixed bed)
    frame_interval_t_tilde : float or None  [-], LAMMPS only: record movie frames (every grain
        and bar sphere) this often beside the result (``frames.npz``).  Left out of the hashed
        spec when ``None``.
    drawbar_force : float  [N], a constant backward pull on the hub (Eq. 9: F_d / (M g) is held
        across a pair); 0 runs ``bar_wheel.py``, > 0 ``drawbar_wheel.py`` (the same scene plus
        the pull).  Left out of the hashed spec when 0, so runs without a pull keep their hash.
    """

    mode: str
    size: str
    bed: BedSpec
    M: float
    omega: float
    sphere_diameter: float
    duration_t_tilde: float
    sample_interval_t_tilde: float
    snapshot_t_tilde: tuple
    hub_height_L: float = 0.05
    initial_angle: float = 0.0
    start_x_L: float = 1.0
    exit_height_L: float = 3.0
    stop_before_wall_L: float = 0.75
    window: BedWindow | None = None
    drawbar_force: float = 0.0
    frame_interval_t_tilde: float | None = None

    def __post_init__(self):
        for name in ("M", "omega", "sphere_diameter", "duration_t_tilde",
                     "sample_interval_t_tilde", "hub_height_L", "start_x_L"):
            _positive(f"run.{name}", getattr(self, name))
        n = self.n_spheres
        if abs(n * self.sphere_diameter - self.bed.L) > 1e-6 * self.bed.L:
            raise SpecError(f"run.sphere_diameter: L = {self.bed.L} m is not a whole number of "
                            f"{self.sphere_diameter} m spheres")
        if self.window is not None and (self.start_x_L + self.window.ahead_L > self.bed.length_L
                                        or self.window.segment_L > self.bed.length_L):
            raise SpecError(f"run.window: ahead_L {self.window.ahead_L} + start_x_L "
                            f"{self.start_x_L} exceeds the bed length {self.bed.length_L} L")
        if not (math.isfinite(self.drawbar_force) and self.drawbar_force >= 0.0):
            raise SpecError(f"run.drawbar_force: {self.drawbar_force!r} N; give the backward "
                            "pull's magnitude, a finite number >= 0")
        if self.frame_interval_t_tilde is not None:
            _positive("run.frame_interval_t_tilde", self.frame_interval_t_tilde)
            if not self.bed.engine.engine.records_frames:
                raise SpecError("run.frame_interval_t_tilde: movie frames are recorded by the "
                                "LAMMPS scene only; drop it for a YADE run")
        if self.hub_height_L * self.bed.L <= 0.5 * self.sphere_diameter:
            raise SpecError(f"run.hub_height_L: {self.hub_height_L} L puts the bar into the bed; "
                            f"use > {0.5 * self.sphere_diameter / self.bed.L:.4f}")

    @property
    def n_spheres(self) -> int:
        return int(round(self.bed.L / self.sphere_diameter))

    @property
    def t_scale(self) -> float:
        """sqrt(L / g) [s]: one unit of t_tilde."""
        return math.sqrt(self.bed.L / self.bed.g)

    @property
    def n_steps(self) -> int:
        return int(math.ceil(self.duration_t_tilde * self.t_scale / self.bed.contact.dt))

    @property
    def engine(self) -> str:
        """The engine that runs it: its bed's."""
        return self.bed.engine.name

    @property
    def script(self) -> str:
        """The scene script in its engine's folder (a YADE pull needs ``drawbar_wheel.py``)."""
        return self.bed.engine.engine.run_script(self)

    @property
    def scene_kind(self) -> str:
        """Its kind in ``replication.dem.runner.SCENE_CODE`` (what its cache key fingerprints:
        its scene script and the scripts that made its bed; ``Engine.run_kind``)."""
        return self.bed.engine.engine.run_kind(self)

    @property
    def drawbar_ratio(self) -> float:
        """F_d / (M g) [-], the dimensionless pull of Eq. 9."""
        return self.drawbar_force / (self.M * self.bed.g)

    def to_json(self) -> dict:
        d = asdict(self)
        if not self.drawbar_force:
            del d["drawbar_force"]
        if self.frame_interval_t_tilde is None:
            del d["frame_interval_t_tilde"]
        d["bed"] = self.bed.fields_json()
        d["snapshot_t_tilde"] = list(self.snapshot_t_tilde)
        d["kind"] = "dem_bar_wheel"
        return d

    @property
    def hash(self) -> str:
        return spec_hash(self.to_json())

    def yade_input(self, bed_file: str, checkpoint_wall_s: float = 300.0) -> dict:
        """The JSON ``yade_scripts/bar_wheel.py`` reads (``bed_file`` is not part of the hash)."""
        b, c = self.bed, self.bed.contact
        return {"material": c.material_json(), "law": c.law,
                "dt": c.dt, "n_size_classes": b.engine.n_size_classes,
                "fixer_period": b.engine.fixer_period, "g": b.g, "L": b.L, "M": self.M,
                "omega": self.omega, "n_spheres": self.n_spheres,
                "sphere_radius": 0.5 * self.sphere_diameter, "hub_height_L": self.hub_height_L,
                "initial_angle": self.initial_angle, "start_x_L": self.start_x_L,
                "bed_length_L": b.length_L, "bed_depth_L": b.depth_L,
                "exit_height_L": self.exit_height_L,
                "stop_before_wall_L": self.stop_before_wall_L,
                "duration_t_tilde": self.duration_t_tilde,
                "sample_interval_t_tilde": self.sample_interval_t_tilde,
                "snapshot_t_tilde": list(self.snapshot_t_tilde),
                "checkpoint_wall_s": checkpoint_wall_s, "check_torque": False,
                "conveyor": None if self.window is None else asdict(self.window),
                "drawbar_force": self.drawbar_force, "bed_file": bed_file,
                "frame_interval_t_tilde": self.frame_interval_t_tilde,
                "series": list(WHEEL_SERIES)}
