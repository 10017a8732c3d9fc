"""The xi ladder's cases: its stiffness rungs, gravities, seeds and bed-size checks, and what
each plate costs (``replication.runs.xi_ladder`` runs them)."""

from __future__ import annotations

import math

from replication.dem import tiers
from replication.dem.specs import EngineOptions, SpecError
from replication.runs import xi_calibration as xc
from replication.tables import load_tables

# Parameters
#: Contact stiffness factors of the rungs, in launch order [-] (k used / k paper).
STIFFNESSES = (0.01, 0.1, 1.0)


#: Gravities of a rung, in launch order (the cheapest first: travel time ~ 1 / sqrt(g))
#: [m/s^2]; the ratios are to ``xi_calibration.G_REF``.
GRAVITIES = (39.2, xc.G_REF, xc.MOON_G)


#: Bed seeds of every rung.
SEEDS = (1, 2, 3)


#: Size checks (case, bed (length, depth) [L]) at ``SIZE_CHECK_STIFFNESS`` [-] and
#: ``SIZE_CHECK_GRAVITIES`` [m/s^2], seed ``SEEDS[0]``, against the main run of the same g.
SIZE_CHECKS = (("deep", xc.DEEP_BED_L), ("wide", xc.WIDE_BED_L))


SIZE_CHECK_STIFFNESS = 1.0


SIZE_CHECK_GRAVITIES = (39.2, xc.G_REF)


#: The size check run at every seed, its further seeds ``WIDE_SEEDS`` in a group after the
#: size checks: the seed mean of xi on that bed against the main runs', and Eq. 7's ratio on it.
WIDE_CHECK = "wide"


WIDE_SEEDS = SEEDS[1:]


#: The cross-engine check: YADE's plate (case ``CROSS_ENGINE_CASE``) on the LAMMPS beds of the
#: rung at ``CROSS_ENGINE_STIFFNESS`` [-], g in ``CROSS_ENGINE_GRAVITIES`` [m/s^2], every seed,
#: each against the LAMMPS plate on the same bed.
CROSS_ENGINE_STIFFNESS = 0.01


CROSS_ENGINE_GRAVITIES = (39.2, xc.G_REF)


CROSS_ENGINE_CASE = "yade"


#: The rung [-] after which the cross-engine check runs (before the dear f = 1 rung).
CROSS_ENGINE_AFTER = 0.1


#: The engine a tier must run: beds settle directly at f = 1 in LAMMPS only
#: (``docs/decisions.md#paper-yade-settling``).
ENGINE = "lammps"


#: Wall time of the bed and of the plate of one case at ``BASE_CASE`` [s], one process on a
#: shared core (``docs/xi_ladder.md``); :func:`cost_s` scales them.
BASE_CASE = {"stiffness_factor": 0.01, "g": xc.G_REF, "bed_L": xc.BED_L}


BASE_COST_S = {"bed": 54.0, "plate": 91.0}


def case(f: float, g: float, seed: int, name: str = "main", bed_L=xc.BED_L) -> dict:
    """One plate case of the ladder (the quick calibration's plate and speed at stiffness f)."""
    return {"case": name, "g": g, "seed": seed, "bed_L": bed_L,
            "speed_factor": xc.SPEED_FACTOR, "stiffness_factor": f}


def yade_case(tables, tier: str, f: float, g: float, seed: int) -> dict:
    """YADE's plate on the LAMMPS bed of the main case (f, g, seed): the bed read from the
    LAMMPS bed's ``bed.npz``, not rebuilt (``xi_calibration.BED_FIELDS``)."""
    lammps = tiers.bed_spec(tables, tier, g, xc.plate_length(tables), seed).engine
    return {**case(f, g, seed, CROSS_ENGINE_CASE), "engine": EngineOptions(),
            "imported_from": lammps}


def rungs(tables=None, tier: str = "paper") -> list[tuple[str, list[dict]]]:
    """``[(label, cases)]`` in launch order: the rungs of ``STIFFNESSES`` (gravities in the
    order of ``GRAVITIES``, seeds within) with the cross-engine check after the rung
    ``CROSS_ENGINE_AFTER``, then the size checks.  ``tables`` (default: the package's) and ``tier`` name the
    LAMMPS engine the cross-engine check reads its beds from."""
    tables = load_tables() if tables is None else tables
    out = [(f"rung f={f:g}", [case(f, g, s) for g in GRAVITIES for s in SEEDS])
           for f in STIFFNESSES]
    cross = [yade_case(tables, tier, CROSS_ENGINE_STIFFNESS, g, s)
             for g in CROSS_ENGINE_GRAVITIES for s in SEEDS]
    checks = [case(SIZE_CHECK_STIFFNESS, g, SEEDS[0], name, bed)
              for name, bed in SIZE_CHECKS for g in SIZE_CHECK_GRAVITIES]
    wide = [case(SIZE_CHECK_STIFFNESS, g, s, WIDE_CHECK, dict(SIZE_CHECKS)[WIDE_CHECK])
            for g in SIZE_CHECK_GRAVITIES for s in WIDE_SEEDS]
    i = STIFFNESSES.index(CROSS_ENGINE_AFTER) + 1
    return (out[:i] + [(f"cross-engine f={CROSS_ENGINE_STIFFNESS:g}", cross)] + out[i:]
            + [(f"size checks f={SIZE_CHECK_STIFFNESS:g}", checks),
               (f"{WIDE_CHECK}-bed seeds f={SIZE_CHECK_STIFFNESS:g}", wide)])


def cases(tables=None, tier: str = "paper") -> list[dict]:
    """Every case of :func:`rungs`, in launch order."""
    return [c for _, group in rungs(tables, tier) for c in group]


def check_tier(tables, tier: str) -> None:
    """Raise ``SpecError`` unless the tier's engine is ``ENGINE``."""
    engine = tiers.tier_of(tables, tier).engine
    if engine != ENGINE:
        raise SpecError(f"tier: {tier!r} runs {engine}; the xi ladder settles its beds "
                        f"directly at f = 1, which needs {ENGINE}: give --tier paper")


def cost_s(c: dict) -> dict:
    """Projected wall time [s] of the bed and of the plate of case ``c``: ``BASE_COST_S``
    times sqrt(f / f_0) sqrt(g_0 / g) times the bed's area over the base bed's; a YADE plate
    (the cross-engine check) at YADE's throughput (``tiers.THROUGHPUT``), on the LAMMPS bed of
    its main case (no bed of its own to build)."""
    b = BASE_CASE
    scale = (math.sqrt(c["stiffness_factor"] / b["stiffness_factor"]) * math.sqrt(b["g"] / c["g"])
             * (c["bed_L"][0] * c["bed_L"][1]) / (b["bed_L"][0] * b["bed_L"][1]))
    cost = {k: v * scale for k, v in BASE_COST_S.items()}
    if c["case"] == CROSS_ENGINE_CASE:
        slower = tiers.THROUGHPUT[ENGINE] / tiers.THROUGHPUT["yade"]
        cost = {"bed": 0.0, "plate": cost["plate"] * slower}
    return cost


def plan_line(label: str, group: list[dict]) -> str:
    """The group's plates and their projected wall time on one process, beds and plates."""
    cost = [cost_s(c) for c in group]
    beds, plates = (sum(x[k] for x in cost) for k in ("bed", "plate"))
    where = ("each on its own bed" if beds else
             f"on the LAMMPS beds of the rung f={CROSS_ENGINE_STIFFNESS:g}")
    return (f"xi ladder, {label}: {len(group)} plates, {where}, about "
            f"{(beds + plates) / 60:.0f} min of one process ({beds / 60:.0f} min beds, "
            f"{plates / 60:.0f} min plates; docs/xi_ladder.md)")
