"""Bounds on a DEM run, derived from what the run costs and what its numerics resolve.

Every knob of ``replication.dem.knobs.KNOBS`` and every count of ``replication launch`` is
held by one of the bounds below (the knob's own check says > 0 or >= 0 and finite):

============================  ===========================================================
knob or count                 bound
============================  ===========================================================
depth, length, hold,          the bed's particle-steps (:func:`bed_particle_steps`) at
settle-step, window           most ``MAX_PARTICLE_STEPS``
duration, dt, stiffness,      the run's particle-steps at most ``MAX_PARTICLE_STEPS``;
gravity (low)                 dt also within ``MIN_DT_FACTOR`` .. the stability rule
omega, gravity (high)         the bar's tips move at most ``MAX_TIP_STEP`` r_min a step
mass                          M >= m_min, and rho~ = rho D L^2 / M >= RHO_TILDE_MIN
pull                          F_d / (M g) at most rho~ = rho D L^2 / M
sample, snapshots             the result at most ``MAX_RESULT_BYTES``; a sample >= a step
seed                          0 <= seed <= ``MAX_SEED``
settled-at                    below the run's stiffness factor (``BedSpec``'s own check)
--ranks                       1 to the cores of this machine (``replication.cli``)
============================  ===========================================================

``RHO_TILDE_MIN`` is the RFT's (``rft_model.inputs``): the DEM's rho~ is the RFT's group with
xi read as the grains' weight per volume, and below it the sand bears the bar only about
1 / rho~ wheel sizes deep.  A bound validates a spec; it adds nothing to it, so no spec's hash depends on it.
"""
from __future__ import annotations

import math

from rft_model.inputs import RHO_TILDE_MIN

from .cost import cost_estimate
from .specs import SpecError, WheelRunSpec

#: [s] the longest wall time one run (or one bed build) may take: a month, resumable from its
#: checkpoints; the paper_yade tier's runs, the longest of any tier, take days.
MAX_RUN_WALL_S = 30 * 86400.0
#: [particle-steps/s] the faster engine's measured throughput (``tiers.THROUGHPUT``, LAMMPS).
FASTEST_RATE = 5.0e6
#: [-] particle-steps (grains x steps) of one run or one bed at most: ``MAX_RUN_WALL_S`` at
#: ``FASTEST_RATE``, 1.3e13.  The paper_yade tier's runs make about 3.6e11, 36 times fewer;
#: ``--set depth=1e9`` asked for beds of about 1e13 grains.
MAX_PARTICLE_STEPS = MAX_RUN_WALL_S * FASTEST_RATE
#: [-] the smallest step factor dt / sqrt(m_min / k): the integrator's error falls as dt^2,
#: so a hundredth of the tiers' 0.025 (where a collision's restitution is within 2 %) leaves
#: 1e-4 of that error, 2e-6; a finer step resolves nothing more and costs 100 times the steps.
MIN_DT_FACTOR = 2.5e-4
#: [-] the farthest the bar's tips may move in one step, in units of the smallest grain radius:
#: a tenth gives at least ten steps to cross a grain's radius, the resolution the collision
#: rule (``replication.tables.MAX_DT_FACTOR``: ten steps per collision) asks of the grains.
MAX_TIP_STEP = 0.1
#: [bytes] the largest result one run may write: the assembler reads both runs of a pair
#: whole, so 1 GiB each keeps a pair within a workstation's memory (the tiers write a few MB).
MAX_RESULT_BYTES = 2**30
#: [bytes] one sample of a run's series (10 float64: ``yade_scripts/scene_io.SERIES``) and one
#: grain of a snapshot (x, z, r and its material id, 4 float64).
SAMPLE_BYTES, SNAPSHOT_GRAIN_BYTES = 80, 32
#: [-] the largest bed seed: a spec is JSON, which many readers hold as a double, exact for
#: whole numbers up to 2^53 only.
MAX_SEED = 2**53


def _refuse(run: WheelRunSpec, field: str, text: str) -> None:
    raise SpecError(f"{field}: {run.mode} {run.size} run: {text}")


def bed_particle_steps(run: WheelRunSpec, grains: float) -> float:
    """Particle-steps of building the run's bed, at most: its settling and each stiffening
    stage at the final bed's step budget (``BedSpec.max_settle_steps``, the largest of them),
    then the hold at rest, over every grain."""
    bed = run.bed
    phases = 1 + (len(bed.stages()) if bed.stiffened_from is not None else 0)
    steps = phases * bed.max_settle_steps
    if bed.rest_hold:
        steps += bed.rest_hold * math.sqrt(2.0 * bed.contact.r_min / bed.g) / bed.contact.dt
    return grains * steps


def _check_cost(run: WheelRunSpec, grains: float) -> None:
    run_cost = grains * run.n_steps
    if run_cost > MAX_PARTICLE_STEPS:
        _refuse(run, "duration, dt, stiffness, gravity, length, depth",
                f"{grains:.3g} grains x {run.n_steps:.3g} steps = {run_cost:.3g} particle-steps, "
                f"above {MAX_PARTICLE_STEPS:.3g} (a month at {FASTEST_RATE:.0e} particle-steps/s);"
                " give a shorter duration, a larger dt or a smaller bed")
    bed_cost = bed_particle_steps(run, grains)
    if bed_cost > MAX_PARTICLE_STEPS:
        _refuse(run, "depth, length, hold, settle-step",
                f"its bed of {grains:.3g} grains ({run.bed.length_L:g} L x {run.bed.depth_L:g} L)"
                f" costs {bed_cost:.3g} particle-steps to build, above {MAX_PARTICLE_STEPS:.3g};"
                " give a smaller bed or a shorter hold")


def _check_motion(run: WheelRunSpec) -> None:
    c = run.bed.contact
    tip = run.omega * run.bed.L / 2.0 * c.dt / c.r_min
    if tip > MAX_TIP_STEP:
        _refuse(run, "omega, gravity",
                f"omega = {run.omega:.3g} rad/s moves the bar's tips {tip:.3g} r_min a step "
                f"(dt = {c.dt:.3g} s), above {MAX_TIP_STEP:g}: contacts would be jumped; give a "
                "smaller omega or gravity factor, or a smaller dt")
    if c.dt_factor < MIN_DT_FACTOR:
        _refuse(run, "dt", f"dt_factor {c.dt_factor:g} is below {MIN_DT_FACTOR:g}, finer than "
                "anything it resolves; give 0.025 (the tiers') or larger")


def _check_loads(run: WheelRunSpec) -> None:
    c, bed = run.bed.contact, run.bed
    sand = c.density * run.sphere_diameter * bed.L**2  # rho D L^2 [kg]
    if run.M < c.m_min:
        _refuse(run, "mass", f"M = {run.M:.3g} kg is below the lightest grain's {c.m_min:.3g} kg,"
                " whose step does not resolve a lighter hub on its contacts; give a larger mass")
    if sand / run.M < RHO_TILDE_MIN:
        _refuse(run, "mass", f"M = {run.M:.3g} kg gives rho~ = rho D L^2 / M = "
                f"{sand / run.M:.3g}, below {RHO_TILDE_MIN:g}: the sand would bear the bar only "
                f"about {run.M / sand:.3g} L deep, far below any bed; give a smaller mass")
    rho_tilde = sand / run.M
    if run.drawbar_ratio > rho_tilde:
        _refuse(run, "pull", f"F_d / (M g) = {run.drawbar_ratio:.3g} is above rho~ = rho D L^2 / "
                f"M = {rho_tilde:.3g}: it exceeds the weight of sand on the bar's L x D face one "
                "L deep, so nothing holds the bar; give a smaller pull")


def _check_output(run: WheelRunSpec, grains: float) -> None:
    interval_s = run.sample_interval_t_tilde * run.t_scale
    if interval_s < run.bed.contact.dt:
        _refuse(run, "sample", f"a sample every {interval_s:.3g} s is shorter than a step "
                f"({run.bed.contact.dt:.3g} s); give a larger sample interval")
    samples = run.duration_t_tilde / run.sample_interval_t_tilde
    size = samples * SAMPLE_BYTES + len(run.snapshot_t_tilde) * grains * SNAPSHOT_GRAIN_BYTES
    if size > MAX_RESULT_BYTES:
        _refuse(run, "sample, snapshots",
                f"{samples:.3g} samples and {len(run.snapshot_t_tilde)} snapshots of "
                f"{grains:.3g} grains make a result of {size:.3g} bytes, above "
                f"{MAX_RESULT_BYTES:.3g}; sample less often or take fewer snapshots")


def _check_bed(run: WheelRunSpec) -> None:
    bed = run.bed
    if not 0 <= bed.seed <= MAX_SEED:
        _refuse(run, "seed", f"{bed.seed} is outside 0 to 2^53; give a smaller seed")


def _grains(run: WheelRunSpec) -> float:
    """The grains the run holds at most: its bed's (``cost.cost_estimate``), or its moving
    window's, which keeps ``behind_L + ahead_L`` of bed and adds ``segment_L`` at a time."""
    grains = cost_estimate(run)["grains"]
    w = run.window
    if w is not None:
        grains *= max(1.0, (w.behind_L + w.ahead_L + w.segment_L) / run.bed.length_L)
    return grains


def check_run(run: WheelRunSpec) -> WheelRunSpec:
    """``run``, when it is within every bound of this module.

    Raises
    ------
    SpecError
        One line naming the knobs that move the quantity out of bounds, its value, the bound
        and the fix.
    """
    grains = _grains(run)
    _check_bed(run)
    _check_motion(run)
    _check_loads(run)
    _check_cost(run, grains)
    _check_output(run, grains)
    return run


def check_ranks(ranks: int, cores: int | None) -> int:
    """``ranks``, the MPI ranks of each LAMMPS scene, from 1 to ``cores`` (None: no upper
    bound, the ranks run on a cluster's workers): more ranks than cores only share them.

    Raises
    ------
    ValueError
        Naming ``--ranks``, its value and the range.
    """
    top = "the cores of this machine" if cores is None else f"{cores}, the cores of this machine"
    if isinstance(ranks, bool) or not isinstance(ranks, int) or ranks < 1 or (
            cores is not None and ranks > cores):
        raise ValueError(f"--ranks: {ranks!r}; give a whole number from 1 to {top}")
    return ranks
