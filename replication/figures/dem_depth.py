"""The trudging pair on beds of two depths: does the bed's floor carry the bar?

Reads ``data/dem_trudging_<tier>.nc`` (Fig. 7, on the tier's trudging beds) and
``dem_trudging_d<depth>_<tier>.nc`` (made by :mod:`replication.runs.dem_pairs`, the study
``depth``: the beds of the tier's other modes); runs nothing.  Per bed depth: the
steady means and big/small ratios (``replication.dem.agreement``) and the bar's gap over the
floor (``replication.dem.clearance``).  The study runs at the paper tier only; the quick
report shows it from the paper tier's datasets.
"""
from __future__ import annotations

import dataclasses

from replication.context import Section
from replication.dem import clearance
from replication.dem.variants import STUDIES, Variant
from replication.figures.dem_study import StudyFigure, compared
from replication.vocabulary import PAPER_TIER


def _depths(ctx) -> tuple[float, tuple]:
    """The tier's own trudging bed depth and the study's others [L]."""
    study = STUDIES["depth"]
    own = compared(ctx, study, Variant("trudging")).get(study.compares)
    return own, study.values(ctx.tier, "trudging")


def _intro(ctx, command: str, names: str) -> str:
    own, others = _depths(ctx)
    return (f"The trudging pair of Fig. 7 on its own {own:g} L beds and again on beds of "
            f"{', '.join(f'{d:g}' for d in others)} L (the depth of the tier's other modes), "
            f"everything else equal (`replication.runs.dem_pairs`, tier `{ctx.tier}`); datasets "
            f"{names}. On a bed too shallow the bar reaches the floor, which then bears it "
            f"(docs/known_problems.md). Reproduce: `{command}`. Means over each run's steady "
            "window (`replication.dem.agreement`); gaps over the floor in mean grain diameters "
            "(`replication.dem.clearance`).")


def _table(ctx, sets, agr) -> list[str]:
    md = ["| mode | bed depth [L] | <P~>_s | <P~>_b | P~ big/small | <V~>_s | <V~>_b | "
          "V~ big/small | smallest gap s / b | window under one diameter s / b |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    for mode, by_depth in agr.items():
        for v, a in by_depth.items():
            P, V = a["P_tilde"], a["V_tilde"]
            c = clearance.floor_clearance(sets[mode][v])
            md.append(f"| {mode} | {v.get('bed_depth_L'):g} | {P['small']:.4g} | {P['big']:.4g} | "
                      f"{P['ratio']:.4f} | {V['small']:.4g} | {V['big']:.4g} | {V['ratio']:.4f} | "
                      f"{c['small'].gap_grains:.2f} / {c['big'].gap_grains:.2f} | "
                      f"{c['small'].near_fraction:.0%} / {c['big'].near_fraction:.0%} |")
    return md


FIGURE = StudyFigure(
    "depth", lambda v: f"bed {v.get('bed_depth_L'):g} L",
    "The trudging pair on beds of two depths (steady windows start at the grey lines)",
    _intro, _table)


def plot(ctx) -> Section:
    """Draw ``figures/dem_depth.png`` and return its report section, from the paper tier's
    datasets at a tier where the study does not run."""
    if not STUDIES["depth"].at(ctx.tier):
        ctx = dataclasses.replace(ctx, tier=PAPER_TIER)
    return FIGURE.section(ctx)
