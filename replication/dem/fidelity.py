"""Error against run time of the DEM bar-wheel runs: a ladder of fidelities.

Every rung is the same physical scene as the ``quick`` tier (the same pair inputs, the same
initial state in units of L) run with one numerical choice changed: the stiffness factor f
(contacts softened by f, damping rescaled so every pair keeps the paper's restitution), the bed
depth, the moving window's extent, or the bed's seed.  Every rung uses the conservative step
dt_factor 0.025, and the stiffest rung run so far (``REFERENCE``) is the reference the others are
measured against.

A rung's steps grow as 1/sqrt(f) (dt ~ sqrt(m_min / k)), so the study is run over a short window
of ``STUDY_DURATION_T_TILDE`` units of sqrt(L/g) from the common initial state: the bar's drop
and first dig-in, where every rung starts from the same state and the time-resolved curves can
be compared sample by sample.  The error measures (``replication.dem.fidelity_error``) are
relative to the reference over that window; the run-to-run noise, measured with a second seed,
is the yardstick they are read against.  The paper's own contacts (f = 1, ``PAPER``) cost
sqrt(10) times the reference's steps and cover the window's first part; ``REFERENCE_HELD`` and
``PAPER_HELD`` are the same two on beds held at rest first, as the quick tier's walking beds
are, and ``PAPER_HELD`` is the paper-parameter reference of the quick tier's target.

Reproduce: ``replication fidelity run`` (every rung, two at a time, reusing finished runs;
``--rungs NAME ...`` for some), then ``replication figure fidelity``; ``replication fidelity
assemble`` writes the dataset from the finished runs alone (``replication.runs.dem_fidelity``).
"""
from __future__ import annotations

from dataclasses import dataclass

from .specs import BedWindow, WheelRunSpec
from .tiers import WINDOW, run_specs

#: Length of the study's common window [units of sqrt(L/g)].
STUDY_DURATION_T_TILDE = 3.0
#: Sample interval of the study [units of sqrt(L/g)] (the quick tier's).
STUDY_SAMPLE_T_TILDE = 0.05
#: Modes the study covers (walking and trudging at least).
STUDY_MODES = ("walking", "trudging")
#: The tier whose geometry every rung starts from.
BASE_TIER = "quick"


@dataclass(frozen=True)
class Rung:
    """One numerical variant of the quick-tier scene.

    Attributes
    ----------
    name : str
        Label in datasets and tables.
    group : str
        What the rung varies: "stiffness", "bed", "window" or "seed".
    stiffness_factor : float  [-], f = k used / k paper
    dt_factor : float  [-], dt / sqrt(m_min / k_n used)
    bed_depth_L, bed_length_L : float  [-], settled bed size in units of L
    window : BedWindow or None
    seed : int
    stiffened_from : float or None  [-], the bed settled at this softer f and was stiffened
        (``stiffen_bed.py``): stiff beds do not settle from a fill within any affordable budget
    rest_hold : float or None  [-], the bed is held at rest for this time in units of
        sqrt(2 r_min / g) (``rest_bed.py``); ``None`` (every rung not named ``held``): as its
        builder left it
    settle_step_factor : float or None  [-], the step of the bed's damped settling phases in
        units of sqrt(m_min / k) (``BedSpec.settle_step_factor``); ``None``: the default
    duration_t_tilde : float  [-], the run's length (a dear rung may cover the first part of
        the study window only; its errors are then over that part)
    modes : tuple of str, the modes it runs
    """

    name: str
    group: str
    stiffness_factor: float
    dt_factor: float = 0.025
    bed_depth_L: float = 0.7
    bed_length_L: float = 3.0
    window: BedWindow | None = WINDOW
    seed: int = 1
    stiffened_from: float | None = None
    rest_hold: float | None = None
    settle_step_factor: float | None = None
    duration_t_tilde: float = STUDY_DURATION_T_TILDE
    modes: tuple = STUDY_MODES

    def knobs(self) -> dict:
        """The rung as values of ``replication.dem.knobs.KNOBS``: every numerical choice set,
        so no field of the base tier's own choices is left in (0 or "fixed": none)."""
        return {"seed": self.seed, "stiffness_factor": self.stiffness_factor,
                "dt_factor": self.dt_factor, "bed_depth_L": self.bed_depth_L,
                "bed_length_L": self.bed_length_L,
                "window": "fixed" if self.window is None else self.window,
                "stiffened_from": self.stiffened_from or 0.0,
                "rest_hold": self.rest_hold or 0.0,
                "settle_step_factor": self.settle_step_factor or 0.0,
                "duration_t_tilde": self.duration_t_tilde,
                "sample_interval_t_tilde": STUDY_SAMPLE_T_TILDE, "snapshots": (1.0,)}


#: The reference of every error: the stiffest rung that covers the whole study window.  The
#: paper's contacts (rung ``PAPER``, f = 1) cost sqrt(10) times its steps, so they run over the
#: first ``PAPER_DURATION_T_TILDE`` only, on the reference's beds stiffened to f = 1 (a bed
#: does not settle from a fill at f = 1 within ``build_bed.py``'s budget: measured, the fall
#: still moves grains at 0.04 m/s after 3.3e5 steps); their row is the reference's own error.
REFERENCE = "f=0.1"
PAPER = "f=1 (paper)"
PAPER_DURATION_T_TILDE = 1.0
#: The same two on beds held at rest before the run (``rest_bed.py``), as the quick tier's
#: walking beds are: the paper-parameter reference of the quick tier's target.
REFERENCE_HELD = "f=0.1 held"
PAPER_HELD = "f=1 (paper) held"

LADDER = (
    Rung(PAPER, "stiffness", 1.0, stiffened_from=0.1, duration_t_tilde=PAPER_DURATION_T_TILDE),
    Rung("f=0.1", "stiffness", 0.1),
    Rung("f=0.02", "stiffness", 0.02),
    Rung("f=0.006", "stiffness", 0.006),
    Rung("f=0.002", "stiffness", 0.002),
    Rung("f=0.02 seed 2", "seed", 0.02, seed=2),
    Rung("f=0.002 seed 2", "seed", 0.002, seed=2),
    Rung("f=0.002 depth 1.0 L", "bed", 0.002, bed_depth_L=1.0),
    # the quick tier's walking scene since its f went to 0.02 (paper_tables.yaml), on beds
    # not held at rest (the tier's are)
    Rung("f=0.02 depth 1.0 L", "bed", 0.02, bed_depth_L=1.0, modes=("walking",)),
    # the scene of the quick walking and trudging pairs at f = 0.05 on beds held at rest
    # (the study ``stiffness`` of ``replication.dem.variants``), the candidates for a stiffer tier
    Rung("f=0.05 held", "bed", 0.05, rest_hold=5.0),
    # the reference and the paper's contacts on beds held at rest (the quick tier's walking and
    # skipping beds are held); the paper's beds stiffen and settle at half the default settling
    # step: at the default the 39.2 m/s^2 bed's 0.8 stage does not settle (bursts to 93 mm/s
    # over 1.3e5 steps), at half of it (0.0707 sqrt(m_min / k) there) it settled in 36,000
    # steps (BedSpec.settle_step_factor); 0.07 is that, rounded down
    Rung(PAPER_HELD, "bed", 1.0, stiffened_from=0.1, rest_hold=5.0, settle_step_factor=0.07,
         duration_t_tilde=PAPER_DURATION_T_TILDE),
    Rung(REFERENCE_HELD, "bed", 0.1, rest_hold=5.0),
    Rung("f=0.002 depth 0.5 L", "bed", 0.002, bed_depth_L=0.5),
    Rung("f=0.002 window 0.5/1.0 L", "window", 0.002,
         window=BedWindow(behind_L=0.5, ahead_L=1.0, segment_L=0.5)),
    Rung("f=0.002 fixed bed 6 L", "window", 0.002, bed_length_L=6.0, window=None),
)


def rung(name: str) -> Rung:
    """The rung called ``name``."""
    for r in LADDER:
        if r.name == name:
            return r
    raise ValueError(f"rung: {name!r} is not one of {[r.name for r in LADDER]}")


def rung_specs(tables, mode: str, r: Rung) -> dict:
    """``{"small": WheelRunSpec, "big": WheelRunSpec}`` of ``mode`` on rung ``r``: the base
    tier's pair with every knob of the rung set (``Rung.knobs``)."""
    return run_specs(tables, mode, BASE_TIER, **r.knobs())


def ladder_specs(tables, rungs=LADDER, modes=STUDY_MODES):
    """Yield (rung, mode, size, WheelRunSpec) of every run of the study, in ladder order."""
    for r in rungs:
        for m in (m for m in modes if m in r.modes):
            for size, spec in rung_specs(tables, m, r).items():
                yield r, m, size, spec


def study_runs(tables, rungs=LADDER, modes=STUDY_MODES) -> list[tuple[Rung, str, WheelRunSpec]]:
    """Every (rung, mode, spec) of the study, most expensive rung first (it sets the wall time).

    Within a rung the sizes alternate, so two workers build the rung's two beds side by side.
    """
    out = [(r, m, s) for r, m, _, s in ladder_specs(tables, rungs, modes)]
    rung_cost = {r.name: max(cost(s) for q, _, s in out if q.name == r.name) for r in rungs}
    return sorted(out, key=lambda t: (-rung_cost[t[0].name], modes.index(t[1]), t[2].size))


def cost(spec: WheelRunSpec) -> float:
    """Expected wall time of a run [s] at 1.2e6 particle-steps/s."""
    from .tiers import cost_estimate

    return cost_estimate(spec)["wall_s"]
