"""Figs. 6-8 over the seeds: the phase-averaged curves of big and small, and where they part.

Reads one pair per seed (``replication.dem.replicates.seed_pairs``); runs nothing.  Folds each
mode's seeds (``replication.dem.phase_fold.fold``) and draws ``figures/dem_phase.png``: the
mean over the seeds of each seed's phase means, the seeds' s.d. as a band; the partings are
tabulated by :func:`replication.report.dem_tables.parting_table`.  At a tier other than the
paper tier the paper tier's pairs are drawn too, above the tier's own.
"""
from __future__ import annotations

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError
from replication.dem.knobs import dataset_path
from replication.dem.phase_fold import PARTING, PARTS, fold
from replication.dem.replicates import seed_pairs
from replication.figures import subplots, tier_figure
from replication.report.dem_tables import parting_table
from replication.vocabulary import MODES, PAPER_TIER

QUANTITIES = (("P_tilde", r"$\tilde P$"), ("V_tilde", r"$\tilde V$"))
COLOURS = {"small": "tab:red", "big": "tab:blue"}
DOCS = "docs/reading_the_report.md#figs-6-8-over-the-seeds"


def tiers_drawn(tier: str) -> tuple[str, ...]:
    """The paper tier, then ``tier`` if it is another."""
    return (PAPER_TIER,) if tier == PAPER_TIER else (PAPER_TIER, tier)


def folded(data_dir, mode: str, tier: str) -> dict | None:
    """``phase_fold.fold`` of the seed pairs of ``mode`` at ``tier``, or ``None`` when the
    tier's pair is not in ``data_dir`` or no seed's steady window holds a whole half turn."""
    try:
        sets = seed_pairs(data_dir, mode, tier)
    except DatasetError:
        return None
    return fold(sets)


def _draw(panels: dict, path) -> None:
    """One column per mode, one row per (tier, quantity)."""
    keys = [(tier, q) for tier in dict.fromkeys(t for t, _ in panels) for q in QUANTITIES]
    fig, axes = subplots(len(keys), len(MODES), figsize=(12.0, 2.4 * len(keys)), squeeze=False)
    x = (np.arange(PARTS) + 0.5) / PARTS
    for i, (tier, (q, label)) in enumerate(keys):
        for j, mode in enumerate(MODES):
            ax = axes[i][j]
            f = panels.get((tier, mode))
            if f is None:
                ax.text(0.5, 0.5, "no dataset", ha="center", va="center",
                        transform=ax.transAxes, color="0.5")
            else:
                for size, colour in COLOURS.items():
                    for each in f["each"]:
                        ax.plot(x, [r[f"{q}_{size}"] for r in each], color=colour, lw=0.6,
                                alpha=0.45)
                    mean = np.array([r[f"{q}_{size}"] for r in f["mean"]])
                    sd = np.array([r[f"{q}_{size}_sd"] for r in f["mean"]])
                    ax.plot(x, mean, "o-", color=colour, ms=3, lw=1.4, label=size)
                    if np.isfinite(sd).all():
                        ax.fill_between(x, mean - sd, mean + sd, color=colour, alpha=0.2, lw=0)
            ax.set_title(f"{mode}, {tier}" + ("" if f is None else f" ({f['seeds']} seed(s))"),
                         fontsize=9)
            ax.set_xlim(0, 1)
            if j == 0:
                ax.set_ylabel(label)
            if i == len(keys) - 1:
                ax.set_xlabel("phase of the half turn")
    drawn = [ax for row in axes for ax in row if ax.get_legend_handles_labels()[1]]
    drawn[0].legend(fontsize=8, loc="best")
    fig.suptitle("Steady half turns folded onto one: mean over the seeds (thick), each seed "
                 "(thin), +- the seeds' s.d. (band)", fontsize=10)
    fig.savefig(path, dpi=120)


def plot(ctx) -> Section:
    """Draw ``figures/dem_phase.png`` (``dem_phase_<tier>.png`` off the quick tier) and return
    its report section."""
    panels = {(tier, mode): f for tier in tiers_drawn(ctx.tier) for mode in MODES
              if (f := folded(ctx.data_dir, mode, tier)) is not None}
    if not panels:
        return Section("", "Not available: no DEM pair in the data folder whose steady "
                       "window holds a whole half turn. Produce them with "
                       f"`python -m replication figure all --tier {ctx.tier}`.", ())
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = tier_figure(ctx.fig_dir, "dem_phase", ctx.tier)
    _draw(panels, path)
    md = [f"Each mode's pair on every committed seed (tiers {', '.join(tiers_drawn(ctx.tier))}), "
          f"its steady half turns folded onto one in {PARTS} blocks "
          "(`replication.dem.statistics.phase_curves`). Parting: (big - small) over the pooled "
          f"seed s.d.; beyond {PARTING:g} the tests differ by more than two beds of one test do; "
          f"how far to trust it: {DOCS}. Reproduce: "
          f"`python -m replication figure dem_phase --tier {ctx.tier}` (draws from the datasets).",
          "", *parting_table(panels)]
    return Section("", "\n".join(md), (path,))


def datasets(ctx) -> list:
    """The step's 'produce': the pairs are made by Figs. 6-8's steps; list the tier's own."""
    return [p for mode in MODES if (p := dataset_path(ctx.data_dir, mode, ctx.tier)).is_file()]
