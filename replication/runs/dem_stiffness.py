"""The DEM pairs at a contact stiffness other than the tier's: what the tier's choice of f does.

A DEM pair tests the scaling only if both tests resolve their contacts alike.  At a softened
stiffness f = k / k_paper the big test, with 4 g on the same grains, overlaps its contacts
about four times deeper in grain diameters than the small one, so a soft tier can part the two
curves by itself.  Each mode of ``VARIANTS`` runs again with everything as in its figure except
f (both tests and their beds), into ``data/dem_<mode>_f<f>_<tier>.nc`` (layout of
``replication.dem.assemble``); :mod:`replication.figures.dem_stiffness` sets them beside the
tier's own pair.  This is how the quick tier's walking f was chosen (``paper_tables.yaml``,
``modelling.dem_tiers.quick.modes``), on beds as built; on beds held at rest the two f no longer
rank that way (README, "What the replication shows so far").

Reproduce: ``python -m replication figure dem_stiffness --tier quick``, or the runs alone in the
background: ``python -m replication.dem.launch --tier quick --modes walking --stiffness 0.002``
(trudging: ``--modes trudging --stiffness 0.1``).
"""
from __future__ import annotations

from pathlib import Path

from replication.runs import dem_pairs

#: Per tier and mode, the stiffness factors run besides the tier's own: the quick tier's
#: walking pair at its former f = 0.002 (the tier now runs it at 0.02), at f = 0.1 and at 0.05
#: on 0.7 L beds; its trudging pair at f = 0.1, the fidelity ladder's stiffest full rung, where
#: the first 3 t_tilde collapse, and at 0.05 on beds held at rest (the tier's are as built):
#: the two f = 0.05 pairs share their beds and were the candidates for a stiffer tier; its
#: skipping pair (tier: 0.002, the bar's tip impact overlapping 11 % / 25 % of a grain
#: diameter, small / big) at walking's and trudging's f = 0.02 (3.5 % / 8 %).  An entry is f,
#: or (f, {bed fields of ``tiers.run_specs``}) for a pair whose beds differ from the tier's too
#: (another depth, or held at rest for another time, 0: as built).
VARIANTS = {"quick": {"walking": (0.002, 0.1, (0.05, {"bed_depth_L": 0.7})),
                      "trudging": (0.1, (0.05, {"rest_hold": 5.0})),
                      "skipping": (0.02,)}}


def keywords(entry) -> dict:
    """The ``tiers.run_specs`` keywords of one ``VARIANTS`` entry."""
    f, beds = (entry, {}) if isinstance(entry, (int, float)) else entry
    return {"stiffness_factor": float(f), **beds}


def variants(tier: str) -> dict:
    """``{mode: [run_specs keywords, ...]}`` of ``tier`` (empty for a tier without variants)."""
    return {mode: [keywords(e) for e in entries]
            for mode, entries in VARIANTS.get(tier, {}).items()}


def produce(ctx) -> list[Path]:
    """Run (or reuse) every variant pair of ``ctx.tier``; return the dataset paths, in
    ``VARIANTS`` order."""
    out = []
    for mode, entries in variants(ctx.tier).items():
        for kw in entries:
            out += dem_pairs.produce(ctx, mode, **kw)
    return out
