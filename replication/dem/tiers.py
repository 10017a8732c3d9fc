"""Build the specs of one DEM pair at one tier from the paper tables.

The tier's numbers (stiffness factor, step factor, bed size, duration, sample interval, seeds)
live in ``paper_tables.yaml`` under ``modelling.dem_tiers``; this module adds the run choices
common to every tier, each with its reason:

- ``HUB_HEIGHT_L = 0.05``: hub 0.05 L above the local surface at rest, bar horizontal (angle 0):
  the bar's spheres (radius 0.4 mm) clear the grains in both sizes (0.84 / 1.12 mm), so both
  tests start from the same state in units of L and drop a fraction of a grain.
- ``START_X_L = 1.0``: one L of bed behind the hub (the rear tip clears the wall by L/2).
- ``WINDOW``: the bed is a moving window around the wheel, 1 L behind and at least 1.5 L
  ahead of the hub (the bar's tips reach L/2 either side), fed with fresh settled segments of 0.5 L;
  the skipping wheel travels tens of L, so a fixed bed long enough for it would cost ten
  times more.  The window's size is not yet justified by a sweep.
- snapshots at 1/4, 1/2, 3/4 and the end of the run, in t_tilde, for panel (a).

Measured cost on this machine (one YADE thread per run, damping fix every 5 steps, see
``python -m replication bench``): 1.2e6 to 1.6e6 particle-steps/s per run with two runs side by
side on two otherwise idle cores, 0.2e6 to 0.45e6 when five to seven processes share them.
The quick tier's six runs (per-mode choices of ``paper_tables.yaml``) cost 118 core-min at
1.2e6 particle-steps/s; measured 2026-12-13 with up to eight processes on the two cores, per
run (small / big): walking 23.1 / 26.8 min, trudging 65.7 / 78.9, skipping 33.9 / 40.2.
"""
from __future__ import annotations

from ..vocabulary import MODES, SIZES
from . import engines
from .cost import THROUGHPUT, cost_estimate  # noqa: F401 - named as tiers.* by the studies
from .knobs import apply as apply_knobs
from .knobs import set_knobs
from .runner import code_of
from .specs import BedSpec, BedWindow, ContactSpec, EngineOptions, WheelRunSpec

HUB_HEIGHT_L = 0.05
START_X_L = 1.0
WINDOW = BedWindow(behind_L=1.0, ahead_L=1.5, segment_L=0.5)


def tier_of(tables, tier: str, mode: str | None = None):
    """The ``DemTier`` called ``tier``, with its choices for ``mode`` applied (``None``: the
    tier's base numbers)."""
    try:
        t = tables.modelling.dem_tiers[tier]
    except KeyError:
        raise ValueError(f"tier: {tier!r} is not one of {sorted(tables.modelling.dem_tiers)}; "
                         "add it under modelling.dem_tiers in paper_tables.yaml") from None
    engines.engine(t.engine).check_tier(t, f"modelling.dem_tiers.{tier}")
    return t.for_mode(mode)


def check_engines(tables) -> None:
    """Raise ``TablesError`` for the first tier whose engine cannot run its options (a tier
    of an engine that pins no release names none): what the tables alone cannot check, since
    they sit below the engines (``Engine.check_tier``; ``check-tables`` asks it)."""
    for name in tables.modelling.dem_tiers:
        tier_of(tables, name)


def contact_spec(tables, tier: str, mode: str | None = None) -> ContactSpec:
    m = tables.dem.material
    t = tier_of(tables, tier, mode)
    return ContactSpec(density=m.density, k_n=m.k_n, k_t=m.k_t, gamma_n=m.gamma_n,
                       gamma_t=tables.modelling.dem_gamma_t, mu=m.mu, r_min=m.r_min,
                       r_max=m.r_max, stiffness_factor=t.stiffness_factor,
                       dt_factor=t.dt_factor)


def bed_spec(tables, tier: str, g: float, L: float, seed: int, mode: str | None = None) -> BedSpec:
    t = tier_of(tables, tier, mode)
    return BedSpec(contact=contact_spec(tables, tier, mode), g=g, L=L, length_L=t.bed_length_L,
                   depth_L=t.bed_depth_L, seed=seed,
                   engine=EngineOptions(name=t.engine, version=t.engine_version),
                   stiffened_from=t.settle_stiffness_factor, rest_hold=t.rest_hold)


def run_specs(tables, mode: str, tier: str, **knobs) -> dict:
    """``{"small": WheelRunSpec, "big": WheelRunSpec}`` of one mode at one tier, with the knobs
    of ``replication.dem.knobs.KNOBS`` that ``knobs`` names set for both tests (None: the
    tier's), e.g. ``drawbar_ratio`` (F_d / (M g), Eq. 9: a constant backward pull
    ``drawbar_ratio * M * g`` [N] on each hub), ``stiffness_factor`` (k used / k paper, both
    tests and their beds; the step follows the tier's ``dt_factor`` rule), ``seed``,
    ``bed_depth_L``, ``rest_hold`` or ``duration_t_tilde`` (the snapshots stay at the
    quarters of the run).
    """
    set_knobs(knobs)  # a bad knob is named before the mode
    if mode not in MODES:
        raise ValueError(f"mode: {mode!r} is not one of {list(MODES)}")
    t = tier_of(tables, tier, mode)
    pair = tables.dem.pairs[mode]
    d = t.duration_t_tilde
    out = {}
    for size in SIZES:
        inp = getattr(pair, size)
        out[size] = WheelRunSpec(
            mode=mode, size=size, bed=bed_spec(tables, tier, inp.g, inp.L, t.seeds[0], mode),
            M=inp.M, omega=inp.omega, sphere_diameter=tables.dem.material.wheel_sphere_diameter,
            duration_t_tilde=d, sample_interval_t_tilde=t.sample_interval_t_tilde,
            snapshot_t_tilde=(0.25 * d, 0.5 * d, 0.75 * d, d),
            hub_height_L=HUB_HEIGHT_L, start_x_L=START_X_L, window=WINDOW,
            drawbar_force=0.0, frame_interval_t_tilde=t.frame_interval_t_tilde)
    from .bounds import check_run

    return {size: check_run(run) for size, run in apply_knobs(out, knobs).items()}


def pair_spec(runs: dict) -> dict:
    """The spec of a mode's dataset: both runs' specs and the scene code that runs them.

    The fingerprint of the scripts the runs use (``replication.dem.runner.SCENE_CODE`` of their
    kind) makes a changed scene invalidate the dataset, as it keys the raw runs under
    ``data/cache/dem/runs``; a script the runs do not use (the xi plate's) does not.
    """
    return {"kind": "dem_pair", "runs": {s: r.to_json() for s, r in runs.items()},
            "code": code_of(runs.values())}


