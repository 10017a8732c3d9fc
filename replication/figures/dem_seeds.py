"""Run-to-run noise of the DEM pairs: the tier's pair against its replicates on other beds.

Reads ``data/dem_<mode>_<tier>.nc`` (Figs. 6-7) and ``dem_<mode>_seed<n>_<tier>.nc`` (made by
:mod:`replication.runs.dem_pairs`, the study ``seeds``); runs nothing.  Per mode and seed: the steady means and the
big/small ratios of ``replication.dem.agreement``; over the seeds: the mean ratio, its sample
standard deviation and standard error, and how much each test's own mean moves between beds.
"""
from __future__ import annotations

import math

from replication.context import Section
from replication.dem.replicates import seed_spread
from replication.figures.dem_study import StudyFigure

QUANTITIES = ("P_tilde", "V_tilde")


def _intro(ctx, command: str, names: str) -> str:
    return (f"Each pair of Figs. 6-7 again on beds of another seed, everything else equal "
            f"(`replication.runs.dem_pairs`, tier `{ctx.tier}`); datasets {names}. Reproduce: "
            f"`{command}`. Means over each run's steady window (`replication.dem.agreement`).")


def _table(ctx, sets, agr) -> list[str]:
    md = ["| mode | seed | window [t~] | <P~>_s | <P~>_b | P~ big/small | <V~>_s | <V~>_b | "
          "V~ big/small |", "|---|---|---|---|---|---|---|---|---|"]
    for mode, by_seed in agr.items():
        for v, a in by_seed.items():
            P, V = a["P_tilde"], a["V_tilde"]
            md.append(f"| {mode} | {v.get('seed')} | {a['window'][0]:.1f}-{a['window'][1]:.1f} | "
                      f"{P['small']:.4g} | {P['big']:.4g} | {P['ratio']:.4f} | {V['small']:.4g} | "
                      f"{V['big']:.4g} | {V['ratio']:.4f} |")
    md += ["", "Over the seeds: the ratio's mean +- sample s.d. (its standard error), and each "
           "test's steady mean, its s.d. over the seeds relative to its mean:", "",
           "| mode | quantity | big/small mean +- s.d. | s.e. | small: s.d./mean | "
           "big: s.d./mean |", "|---|---|---|---|---|---|"]
    for mode, by_seed in agr.items():
        for name in QUANTITIES:
            r = seed_spread([a[name]["ratio"] for a in by_seed.values()])
            rel = {}
            for size in ("small", "big"):
                m = seed_spread([a[name][size] for a in by_seed.values()])
                rel[size] = m["sd"] / abs(m["mean"]) if m["mean"] else math.nan
            md.append(f"| {mode} | {name} | {r['mean']:.3f} +- {r['sd']:.3f} | {r['sem']:.3f} | "
                      f"{rel['small']:.3f} | {rel['big']:.3f} |")
    return md


FIGURE = StudyFigure(
    "seeds", lambda v: f"seed {v.get('seed')}",
    "DEM pairs on beds of two seeds (steady windows start at the grey lines)", _intro, _table)


def plot(ctx) -> Section:
    """Draw ``figures/dem_seeds.png`` and return its report section."""
    return FIGURE.section(ctx)
