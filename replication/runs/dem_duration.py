"""The DEM pairs run longer than their tier: how much a steady mean over one half turn scatters.

The steady window (``replication.dem.agreement``) holds whole half turns after the transient; at
the quick tier's 16 t_tilde that is one half turn for walking (T_half = pi sqrt(g_tilde) = 12.1).
Walking's steady <P~> is a small difference of large swings, so one half turn cannot say whether
the two tests agree to 3 %; skipping's window (after its transient of 15) holds one half turn
of 1.2.  Each mode of ``VARIANTS`` runs again with everything as in its
figure except the run length (both tests, the same beds), into
``data/dem_<mode>_t<duration>_<tier>.nc`` (layout of ``replication.dem.assemble``);
:mod:`replication.figures.dem_duration` sets them beside the tier's own pair and gives the means
of each half turn.

Reproduce: ``python -m replication figure dem_duration --tier quick``, or the runs alone in the
background: ``python -m replication.dem.launch --tier quick --modes walking --duration 30``.
"""
from __future__ import annotations

from pathlib import Path

from replication.runs import dem_pairs

#: Per tier and mode, the run lengths [t_tilde] run besides the tier's own: the quick walking
#: pair over 30 t_tilde, whose steady window then holds two half turns (5 + 2 x 12.1 < 30), and
#: the skipping pair, whose window after its transient of 15 holds one half turn of 1.2 at
#: 16 t_tilde and twelve at 30.
VARIANTS = {"quick": {"walking": (30.0,), "skipping": (30.0,)}}


#: Per tier and mode, the pair run longer (``tiers.run_specs`` keywords other than the tier's;
#: none: the tier's own pair, Figs. 6-8).
BASES = {}


def variants(tier: str) -> dict:
    """``{mode: (duration, ...)}`` of ``tier`` (empty for a tier without variants)."""
    return VARIANTS.get(tier, {})


def base(tier: str, mode: str) -> dict:
    """The keywords of the pair that ``mode``'s longer runs repeat at ``tier``."""
    return dem_pairs.study_base(BASES, tier, mode)


def produce(ctx) -> list[Path]:
    """Run (or reuse) every longer pair of ``ctx.tier``, and the pair it lengthens; return the
    longer pairs' dataset paths, in ``VARIANTS`` order."""
    out = []
    for mode, durations in variants(ctx.tier).items():
        dem_pairs.produce(ctx, mode, **base(ctx.tier, mode))
        for d in durations:
            out += dem_pairs.produce(ctx, mode, duration_t_tilde=d, **base(ctx.tier, mode))
    return out
