"""Drawbar-pull scaling (Eq. 9) in DEM: the trudging pair pulled back by F_d = F~ M g.

The paper proposes, and leaves to future work, a constant backward drawbar force on the hub
scaled as F_d' = s q F_d (Eq. 9), i.e. the same F~ = F_d / (M g) in both tests of a pair.  Here
the trudging pair of Fig. 7 (small: g = 9.8 m/s^2; big: 4 g, 4/3 L, 16/9 M, sqrt(3) omega) runs
at each pull of ``PULLS`` with everything else as in Fig. 7 (``yade_scripts/drawbar_wheel.py``,
the bar-wheel scene plus the pull), and each pulled pair gets its own dataset
``data/dem_trudging_pull<F~>_<tier>.nc`` (layout of ``replication.dem.assemble``; the unpulled
pair is Fig. 7's ``dem_trudging_<tier>.nc``).

The pulls: RFT with the calibrated xi (``python -m replication figure rft_dem``) has the small
trudging bar's <V~> fall from 0.032 at F~ = 0 to 0.024 at 0.2 and 0.010 at 0.5, stalling near
0.6; ``PULLS`` = 0.1 and 0.3 sit well inside that range.

Reproduce: ``python -m replication figure drawbar_dem --tier quick``.  Cost: two trudging runs
of the tier per pull (quick: about 25 min each on a free core, two at a time).
"""
from __future__ import annotations

from pathlib import Path

from replication.dem import tiers
from replication.runs import dem_pairs

MODE = "trudging"
#: F_d / (M g) of the pulled pairs [-].
PULLS = (0.1, 0.3)
#: Per tier and mode (``MODE``), the pair pulled back (``tiers.run_specs`` keywords other than
#: the tier's; none: the tier's own trudging pair, Fig. 7).
BASES = {}


def base(tier: str) -> dict:
    """The keywords of the pair pulled back at ``tier``."""
    return dem_pairs.study_base(BASES, tier, MODE)


def pulled_pairs(tables, tier: str) -> dict:
    """``{F~: {"small": WheelRunSpec, "big": WheelRunSpec}}`` of every pull."""
    return {r: tiers.run_specs(tables, MODE, tier, drawbar_ratio=r, **base(tier)) for r in PULLS}


def produce(ctx) -> list[Path]:
    """Run (or reuse) the pulled pairs at ``ctx.tier`` through ``ctx.executor``, and the pair
    they pull back; return the pulled pairs' dataset paths (one per pull, in ``PULLS`` order)."""
    return dem_pairs.produce(ctx, MODE, drawbar_ratios=(0.0,) + PULLS, **base(ctx.tier))[1:]
