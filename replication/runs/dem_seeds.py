"""Run-to-run noise of the DEM pairs: walking and trudging repeated on beds of another seed.

Issue 4's target is <X~_b>/<X~_s> within 3 % of 1 for walking and trudging at the quick
tier.  One pair per mode cannot say whether a miss is the scaling's or the beds': two random
packings of the same grains give different steady means.  Here each of ``MODES`` runs again
with everything as in Figs. 6-7 except the bed seed (``REPLICATE_SEEDS``; the tier's own seed
is in ``paper_tables.yaml``, ``modelling.dem_tiers.<tier>.seeds``), into
``data/dem_<mode>_seed<n>_<tier>.nc`` (layout of ``replication.dem.assemble``); the spread of
the ratio over the seeds is the noise the 3 % target is to be judged against
(:mod:`replication.figures.dem_seeds`).

Reproduce: ``python -m replication figure dem_seeds --tier quick``, or the runs alone in the
background: ``python -m replication.dem.launch --tier quick --modes walking trudging --seed 2``.
Cost: as the quick pairs of these modes (on one free core: walking about 11 min per run,
trudging about 24).
"""
from __future__ import annotations

from pathlib import Path

from replication.runs import dem_pairs

#: Modes repeated (issue 4's 3 % target names walking and trudging); another mode's replicate
#: runs, checkpointed and resumable like every DEM run, with e.g.
#: ``python -m replication.dem.launch --tier quick --modes skipping --seed 2``.
MODES = ("walking", "trudging")
#: Bed seeds of the replicates (the tier's own seed excluded).
REPLICATE_SEEDS = (2,)
#: Per tier and mode, the pair the replicates repeat on other beds (``tiers.run_specs``
#: keywords other than the tier's; none: the tier's own pair, Figs. 6-7).
BASES = {}


def base(tier: str, mode: str) -> dict:
    """The keywords of the pair that ``mode``'s replicates repeat at ``tier``."""
    return dem_pairs.study_base(BASES, tier, mode)


def produce(ctx) -> list[Path]:
    """Run (or reuse) every replicate pair at ``ctx.tier``, and the pair it repeats; return
    the replicates' dataset paths, in ``MODES`` x ``REPLICATE_SEEDS`` order."""
    out = []
    for mode in MODES:
        dem_pairs.produce(ctx, mode, **base(ctx.tier, mode))
        for seed in REPLICATE_SEEDS:
            out += dem_pairs.produce(ctx, mode, seed=seed, **base(ctx.tier, mode))
    return out
