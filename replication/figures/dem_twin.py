"""What parts the paper's DEM pairs: each mode's small test against its exact twin and its
law-similar pair (the study ``twin``; docs/dem_twin.md).

Reads ``data/dem_<mode>_<tier>.nc`` and the study's ``dem_<mode>[_seed<k>]_twin_<tier>.nc``
and ``..._lawsim_<tier>.nc`` (made by :mod:`replication.runs.dem_pairs`); runs nothing.  The
study runs at the paper tier only; the quick report shows it from the paper tier's datasets.
"""
from __future__ import annotations

import dataclasses

from replication.context import Section
from replication.dem.variants import STUDIES
from replication.figures.dem_study import StudyFigure
from replication.vocabulary import PAPER_TIER


def _label(v) -> str:
    seed = v.get("seed")
    return f"{v.get('twin')}" + (f" seed {seed}" if seed else "")


def _intro(ctx, command: str, names: str) -> str:
    return (f"Each mode's pair with its big test the paper's, the small test's exact twin (every "
            f"DEM input rescaled: its curves must equal the small test's up to the grains' "
            f"chaos) and the law-similar pair (the paper's big test with its law scaled by the "
            f"gravity), tier `{ctx.tier}`; datasets {names}. Reproduce: `{command}`. Means over "
            "each run's steady window (`replication.dem.agreement`); the claims table judges "
            "the twins against the seeds (`replication.dem.twin_check`).")


def _table(ctx, sets, agr) -> list[str]:
    md = ["| mode | big test | <P~>_s | <P~>_b | P~ big/small | <V~>_s | <V~>_b | V~ big/small |",
          "|---|---|---|---|---|---|---|---|"]
    for mode, by_twin in agr.items():
        for v, a in by_twin.items():
            P, V = a["P_tilde"], a["V_tilde"]
            md.append(f"| {mode} | {_label(v)} | {P['small']:.4g} | {P['big']:.4g} | "
                      f"{P['ratio']:.4f} | {V['small']:.4g} | {V['big']:.4g} | {V['ratio']:.4f} |")
    return md


FIGURE = StudyFigure("twin", _label, "DEM pairs against their twins (steady windows start at "
                     "the grey lines)", _intro, _table)


def plot(ctx) -> Section:
    """Draw ``figures/dem_twin.png`` and return its report section, from the paper tier's
    datasets at a tier where the study does not run."""
    if not STUDIES["twin"].at(ctx.tier):
        ctx = dataclasses.replace(ctx, tier=PAPER_TIER)
    return FIGURE.section(ctx)
