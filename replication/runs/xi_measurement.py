"""``figure xi``: the DEM measurement of the RFT constant xi against Eq. 7, at any tier.

A YADE tier runs the xi calibration (:mod:`replication.runs.xi_calibration`: its plates,
its slow and size checks and its soft-contact stiffness ladder).  A LAMMPS tier (the
paper's) runs the xi ladder (:mod:`replication.runs.xi_ladder`) instead: the calibration's
stiffness ladder would "stiffen" the beds from f = 1 down to 0.002, which measures nothing,
while the ladder is that tier's xi measurement (``docs/xi_ladder.md``).
"""
from __future__ import annotations

from pathlib import Path

from replication.dem import tiers
from replication.runs import xi_calibration, xi_ladder


def by_ladder(tables, tier: str) -> bool:
    """Whether ``tier`` measures xi on the LAMMPS ladder (its engine is ``xi_ladder.ENGINE``)."""
    return tiers.tier_of(tables, tier).engine == xi_ladder.ENGINE


def produce(ctx, workers: int | None = None) -> list[Path]:
    """Produce (or reuse) the tier's xi dataset: the ladder's at a LAMMPS tier, else the
    calibration's; return its path."""
    if by_ladder(ctx.tables, ctx.tier):
        return xi_ladder.produce(ctx, workers)
    return xi_calibration.produce(ctx, workers)
