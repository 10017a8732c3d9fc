"""The xi calibration's cases: its gravities, seeds, beds and checks, each plate's spec and
scenes (``replication.runs.xi_calibration`` runs them and writes the dataset)."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

from replication.datasets import code_fingerprint
from replication.dem import engines, runner, tiers
from replication.dem.engines.schema import PLATE_SERIES
from replication.dem.specs import ContactSpec, EngineOptions

# Parameters
#: Gravities [m/s^2]: the DEM pairs' two (Figs. 6-8) and the Moon's, where Eq. 7 predicts
#: xi(1.62)/xi(9.8) = 0.165; a run there costs 2.5x one at 9.8 (travel time ~ 1/sqrt(g)).
DEM_GRAVITIES = (9.8, 39.2)


MOON_G = 1.62


GRAVITIES = DEM_GRAVITIES + (MOON_G,)


#: Reference gravity of the ratios [m/s^2].
G_REF = 9.8


#: Bed seeds of the main runs; the Moon's, 2.5 times dearer each, has the first two.
SEEDS = (1, 2, 3)


MOON_SEEDS = (1, 2)


#: Plate speed / sqrt(g L) [-].  The dynamic pressure rho v^2 against the penetration
#: resistance xi d ~ 10 rho g d (measured) is v^2 / (10 g d) = 0.01 at d = 0.1 L, the start of
#: the fitted range, and less below; the ``slow`` run (half the speed) measures the effect.
SPEED_FACTOR = 0.1


#: Deepest plate bottom below the mean surface [L].
MAX_DEPTH_L = 0.35


#: Fitted depth range [L]: from about 2.6 mean grain diameters (0.1 L = 1.68 mm; above it the
#: plate meets individual surface grains) to the deepest point.
FIT_RANGE_L = (0.10, 0.35)


#: Initial clearance of the plate's bottom above the highest grain top [sphere radii].
START_GAP_R = 0.1


#: Depth between samples [L] (forces averaged over every step in between).
SAMPLE_DEPTH_L = 0.002


#: Main bed (length, depth) [L]: the plate (1 L) sits in the middle with 1.25 L of bed either
#: side and 0.85 L below its deepest point.  A 0.8 L bed (0.45 L below) gave an xi 11-17 %
#: higher than a 1.2 L one (the floor props up the soft contacts' force chains), so the main bed
#: is the deeper one and the ``deep`` check goes deeper still.
BED_L = (3.5, 1.2)


#: Size checks (length, depth) [L].
WIDE_BED_L = (5.0, 1.2)


DEEP_BED_L = (3.5, 1.6)


#: Speed check factor [-].
SLOW_FACTOR = 0.5


#: Checks (case, gravities [m/s^2]), each against the main run of the same g and seed 1.
#: At 39.2 a run to the same depth costs half the steps of one at 9.8 (travel time ~ 1/sqrt(g)),
#: so every check runs there; the speed and depth checks also at 9.8, because the ratio
#: xi(39.2)/xi(9.8) is the point.
CHECKS = (("slow", (39.2, 9.8)), ("wide", (39.2,)), ("deep", (39.2, 9.8)))


#: Stiffness factor of the main runs, pinned per tier [-] (k used / k paper; damping rescaled
#: by sqrt, time step from ``replication.dem.specs``).  Tiers not listed follow
#: ``modelling.dem_tiers``.  0.001 keeps the Moon runs affordable (2.4 min each).
STIFFNESS_FACTOR = {"quick": 0.001}


#: Stiffness ladder [-]: the main run repeated at these factors (case ``stiff``), at
#: ``DEM_GRAVITIES`` and, per factor, the seeds of ``LADDER_SEEDS``.  Up to 0.004 a kinematic
#: plate's curve stays linear (a 10-sphere plate at 0.01 stick-slips, see ``SMOKE_STIFFNESS``).
#: Both seeds at both factors (the seed-2 bed at 9.8 m/s^2 that once fell through its floor in
#: the 0.002 -> 0.004 stage was a stiffener fault, mended: ``yade_scripts/stiffen_bed.py``).
STIFFNESS_LADDER = (0.002, 0.004)


LADDER_SEEDS = {0.002: (1, 2), 0.004: (1, 2)}


#: Linearity tolerance: largest deviation of the mean pressure in ``N_BINS`` equal depth bins
#: of the fitted range from the fitted line, relative to the fitted pressure at the deepest
#: point [-].
LINEARITY_TOL = 0.15


N_BINS = 5


#: Smallest number of samples a fit accepts.
MIN_FIT_SAMPLES = 10


#: Case keys that set fields of its bed beyond the tier's (``BedSpec``): ``engine``
#: (``EngineOptions``: the engine that builds the bed and runs the plate), ``imported_from``
#: (a YADE bed read from that engine's bed of the same fields) and ``rest_hold``.
BED_FIELDS = ("engine", "imported_from", "rest_hold")


class CalibrationError(ValueError):
    """A calibration input or result that cannot give xi; the message names it and the fix."""


def plate_length(tables) -> float:
    """Plate length L [m]: the bar length of the small DEM tests (16.8 mm, Figs. 6-8)."""
    return tables.dem.pairs["walking"].small.L


def plate_width(tables) -> float:
    """Plate width D [m]: the paper's 2D depth D = 0.8 mm (Sec. Extraplanetary Applications)."""
    return tables.dem.material.D


def cases(tier: str, gravities=GRAVITIES, seeds=SEEDS, checks: bool = True) -> list[dict]:
    """The runs of a calibration, in launch order: the main runs at g >= 9.8, the checks, then
    the expensive low gravity (``MOON_SEEDS`` among ``seeds``).

    Checks (``CHECKS``, against the main run of the same g and seed): ``slow`` (half speed,
    same bed), ``wide``, ``deep`` (larger beds); with them the stiffness ladder (``stiff``:
    ``STIFFNESS_LADDER`` x ``DEM_GRAVITIES`` x ``LADDER_SEEDS``).
    """
    order = sorted(gravities, key=lambda g: (g < G_REF, -g))  # 39.2, 9.8, then 1.62
    out = []
    for g in order:
        for s in seeds:
            if g >= G_REF:
                out.append({"case": "main", "g": g, "seed": s, "bed_L": BED_L,
                            "speed_factor": SPEED_FACTOR})
    if checks:
        s = seeds[0]
        for case, gs in CHECKS:
            for g in gs:
                c = {"case": case, "g": g, "seed": s, "bed_L": BED_L, "speed_factor": SPEED_FACTOR}
                if case == "slow":
                    c["speed_factor"] = SPEED_FACTOR * SLOW_FACTOR
                elif case == "wide":
                    c["bed_L"] = WIDE_BED_L
                elif case == "deep":
                    c["bed_L"] = DEEP_BED_L
                out.append(c)
        for f in STIFFNESS_LADDER:
            for g in (g for g in order if g in DEM_GRAVITIES):
                for s in (s for s in seeds if s in LADDER_SEEDS[f]):
                    out.append({"case": "stiff", "g": g, "seed": s, "bed_L": BED_L,
                                "speed_factor": SPEED_FACTOR, "stiffness_factor": f,
                                "stiffened": True})
    for s in (s for s in seeds if s in MOON_SEEDS):
        for g in order:
            if g < G_REF:
                out.append({"case": "main", "g": g, "seed": s, "bed_L": BED_L,
                            "speed_factor": SPEED_FACTOR})
    return out


def stiffness_factor(tables, tier: str, case: dict | None = None) -> float:
    """Contact stiffness factor of a case [-]: ``case["stiffness_factor"]``, else the pinned
    ``STIFFNESS_FACTOR[tier]``, else the DEM tier's (``modelling.dem_tiers``)."""
    if case is not None and "stiffness_factor" in case:
        return float(case["stiffness_factor"])
    if tier in STIFFNESS_FACTOR:
        return STIFFNESS_FACTOR[tier]
    return tiers.tier_of(tables, tier).stiffness_factor


def bed_of(tables, tier: str, case: dict):
    """The ``BedSpec`` of a case (the tier's contact law and time step rule, the case's size
    and stiffness, and the fields of ``BED_FIELDS`` it names)."""
    L = case.get("L", plate_length(tables))
    base = tiers.bed_spec(tables, tier, case["g"], L, case["seed"])
    contact = replace(base.contact, stiffness_factor=stiffness_factor(tables, tier, case))
    soft = stiffness_factor(tables, tier) if case.get("stiffened") else None
    for k in ("engine", "imported_from"):
        if k in case and not isinstance(case[k], EngineOptions):
            raise CalibrationError(f"case {k}: {case[k]!r}; give a replication.dem.specs."
                                   "EngineOptions, e.g. EngineOptions('lammps', '20210929')")
    return replace(base, contact=contact, length_L=float(case["bed_L"][0]),
                   depth_L=float(case["bed_L"][1]), stiffened_from=soft,
                   **{k: case[k] for k in BED_FIELDS if k in case})


def plate_kind(bed) -> str:
    """Cache kind of a plate run on ``bed`` (``runner.SCENE_CODE``): ``xi`` on a bed settled
    from its fill, ``stiff_xi`` on a stiffened bed, ``rest_`` before either on a bed held at
    rest (its key then fingerprints the scripts that made the bed); ``lammps_xi`` on a LAMMPS
    bed, ``imported_xi`` on a YADE bed read from one (``Engine.plate_kind``)."""
    return bed.engine.engine.plate_kind(bed)


def run_spec(tables, tier: str, case: dict, max_depth_L=MAX_DEPTH_L) -> dict:
    """The hashed, engine-neutral spec of one plate run (``case["L"]`` overrides the plate
    length, for the smoke check only)."""
    L = case.get("L", plate_length(tables))
    d = tables.dem.material.wheel_sphere_diameter
    n = int(round(L / d))
    if abs(n * d - L) > 1e-6 * L:
        raise CalibrationError(f"plate L = {L} m is not a whole number of {d} m spheres")
    bed = bed_of(tables, tier, case)
    speed = case["speed_factor"] * math.sqrt(case["g"] * L)  # [m/s]
    return {"kind": "xi_plate", "tier": tier, "case": case["case"], "bed": bed.to_json(),
            "plate": {"L": L, "n_spheres": n, "sphere_radius": 0.5 * d, "speed": speed,
                      "speed_factor": case["speed_factor"], "max_depth_L": max_depth_L,
                      "x_centre_L": 0.5 * bed.length_L, "start_gap_r": START_GAP_R},
            "sample_depth_L": SAMPLE_DEPTH_L,
            "code": code_fingerprint(*runner.scene_code(plate_kind(bed)))}


def plate_input(spec: dict, bed_file: Path, dt: float) -> dict:
    """What the plate script of the bed's engine reads (``yade_scripts/xi_calibration.py``,
    ``lammps_scripts/xi_plate.py``; ``dt`` [s]: the bed's ``contact.dt``); YADE's options only
    for YADE."""
    b, p = spec["bed"], spec["plate"]
    contact, engine = ContactSpec(**b["contact"]), b["engine"]
    every = max(1, int(round(spec["sample_depth_L"] * p["L"] / (p["speed"] * dt))))
    own = {k: v for k, v in engine.items() if k not in ("name", "version")}
    return {"bed_file": str(bed_file),
            "material": contact.material_json(), "law": contact.law,
            "series": list(PLATE_SERIES), "dt": dt, **own, "g": b["g"], "L": p["L"],
            "n_spheres": p["n_spheres"], "sphere_radius": p["sphere_radius"],
            "speed": p["speed"], "max_depth_L": p["max_depth_L"], "x_centre_L": p["x_centre_L"],
            "start_gap_r": p["start_gap_r"], "sample_every": every}


def case_scenes(tables, tier: str, case: dict, data_dir: Path, *, force=False,
                max_depth_L=MAX_DEPTH_L) -> tuple[dict, list[runner.Scene], runner.Scene]:
    """The spec of one case, the scenes that make its bed (a stiffened bed's soft parent
    first) and the plate scene that needs them.

    The scenes go through ``replication.dem.runner`` (``execute`` here, ``run_scenes`` on an
    executor), cached by spec and by the fingerprint of ``runner.SCENE_CODE[plate_kind(bed)]``,
    each in the engine of the case's bed (its ``plate_script``); ``force`` recomputes the plate, never
    the shared bed.
    """
    data_dir = Path(data_dir).resolve()  # YADE runs inside the cache folder
    spec = run_spec(tables, tier, case, max_depth_L)
    bed = bed_of(tables, tier, case)
    beds = runner.bed_scenes(bed, data_dir)
    kind = plate_kind(bed)
    f = f" f={bed.contact.stiffness_factor:g}" if case["case"] == "stiff" else ""
    engine = bed.engine.engine
    on = (f" ({engine.name})" if engine is not engines.DEFAULT
          else f" (on a {bed.imported_from.name} bed)" if bed.imported_from else "")
    plate = runner.Scene(engine.plate_script, runner.keyed_spec(kind, spec),
                         plate_input(spec, beds[-1].result_path, bed.contact.dt),
                         runner.cache_dir(data_dir, kind, spec), "result.npz",
                         name=f"xi {case['case']} g={case['g']:g} seed={case['seed']}{f}{on}",
                         needs=(beds[-1].folder,), force=force, engine=engine.name)
    return spec, beds, plate


def run_case(tables, tier: str, case: dict, data_dir: Path, *, force=False, log=print,
             progress=False, max_depth_L=MAX_DEPTH_L) -> tuple[dict, Path]:
    """Build (or reuse) the case's bed, run (or reuse) the plate, in this process; return
    (spec, result.npz)."""
    spec, beds, plate = case_scenes(tables, tier, case, data_dir, force=force,
                                    max_depth_L=max_depth_L)
    for bed in beds:
        runner.execute(bed, log=log, progress=progress)
    return spec, runner.execute(plate, log=log, progress=progress)


#: Smoke check (CI; about 40 s on one free core): the full plate in a bed of ``SMOKE_BED_L``
#: plate lengths at the smoke tier's time-step factor (0.1) but the soft contacts of the quick
#: calibration (``SMOKE_STIFFNESS``): with the smoke tier's stiffer contacts (0.01) a kinematic
#: plate stick-slips (the force drops to zero between force-chain collapses; measured
#: linearity 0.4-0.55 with a 10-sphere plate), and softer contacts also allow the larger step.
SMOKE_BED_L = (2.0, 0.6)


SMOKE_SPEED_FACTOR = 0.1


SMOKE_STIFFNESS = 0.001


#: Linearity tolerance of the smoke check [-]: the bin means of a single small-bed run scatter
#: by up to a few tens of percent; the smoke checks the pipeline and the sign and order of
#: magnitude of xi, the committed dataset the physics (``LINEARITY_TOL``).
SMOKE_LINEARITY_TOL = 0.3


def smoke_cases(gravities=(G_REF,), seed: int = 1) -> list[dict]:
    """The smoke runs (one per gravity)."""
    return [{"case": "main", "g": g, "seed": seed, "bed_L": SMOKE_BED_L,
             "speed_factor": SMOKE_SPEED_FACTOR, "stiffness_factor": SMOKE_STIFFNESS}
            for g in gravities]
