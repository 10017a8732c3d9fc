"""The time-resolved claim of Figs. 6-8: the phase-averaged curves of big and small over the
seeds, and where they part against the seed-to-seed spread.

The paper's claim for its DEM pairs is a "strong overlap" of P~(t~) and V~(t~), not only of
their means.  Per mode, each seed's steady half turns are folded onto one half turn
(``replication.dem.agreement.phase_means``); the curves drawn are the mean over the seeds of
each seed's phase means, with the seeds' standard deviation as a band
(``replication.dem.statistics.phase_curves``).  The parting, (big - small) over the pooled
seed s.d., says where the two tests differ by more than two beds of one test differ.

Reads one pair per seed (``replication.dem.replicates.seed_pairs``); runs nothing.  At a tier
other than the paper tier the paper tier's pairs are drawn too, above the tier's own.
"""
from __future__ import annotations

import math

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError
from replication.dem.agreement import phase_means, steady_window
from replication.dem.knobs import dataset_path
from replication.dem.replicates import seed_pairs
from replication.dem.statistics import phase_curves
from replication.figures import subplots, tier_figure
from replication.vocabulary import MODES, PAPER_TIER

QUANTITIES = (("P_tilde", r"$\tilde P$"), ("V_tilde", r"$\tilde V$"))
#: [-] blocks per half turn, as in the tables of each pair's section
PARTS = 12
#: [-] |parting| beyond which the curves part by more than the seeds spread
PARTING = 2.0
COLOURS = {"small": "tab:red", "big": "tab:blue"}


def tiers_drawn(tier: str) -> tuple[str, ...]:
    """The paper tier, then ``tier`` if it is another."""
    return (PAPER_TIER,) if tier == PAPER_TIER else (PAPER_TIER, tier)


def folded(data_dir, mode: str, tier: str) -> dict | None:
    """The folded curves of ``mode`` at ``tier``, or ``None`` when the tier's pair is not in
    ``data_dir`` or no seed's steady window holds a whole half turn: ``seeds`` (how many),
    ``half_turns`` (steady half turns over all seeds), ``mean`` (the ``phase_curves`` rows)
    and ``each`` (every seed's ``phase_means`` rows)."""
    try:
        sets = [ds for ds in seed_pairs(data_dir, mode, tier) if whole_half_turn(ds)]
    except DatasetError:
        return None
    if not sets:
        return None
    return {"seeds": len(sets), "half_turns": sum(steady_window(ds)[2] for ds in sets),
            "mean": phase_curves(sets, PARTS), "each": [phase_means(ds, PARTS) for ds in sets]}


def whole_half_turn(ds) -> bool:
    """Whether the steady window of ``ds`` holds at least one whole half turn (a smoke run's
    does not, and folding part of a half turn leaves blocks without samples)."""
    start, end, _, T_half = steady_window(ds)
    return end - start >= T_half * (1 - 1e-9)


def widest_parting(rows, quantity: str) -> tuple[float, float, int]:
    """``(parting, phase, count)``: the parting of largest magnitude over the rows, the phase
    where it is, and how many rows part by more than ``PARTING``; NaN and 0 with one seed."""
    parting = np.array([r[f"{quantity}_parting"] for r in rows])
    if not np.isfinite(parting).any():
        return math.nan, math.nan, 0
    j = int(np.nanargmax(np.abs(parting)))
    return float(parting[j]), rows[j]["phase"], int(np.sum(np.abs(parting) > PARTING))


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
          f"seed s.d.; beyond {PARTING:g} the tests differ by more than two beds of one test do. "
          "With two seeds the s.d. has one degree of freedom, so the parting is a rough scale; "
          "with one seed (or none between the seeds) there is no parting. Reproduce: "
          f"`python -m replication figure dem_phase --tier {ctx.tier}` (draws from the datasets).",
          "", "| tier | mode | seeds | half turns | P~: widest parting (phase) | P~: blocks beyond "
          f"{PARTING:g} | V~: widest parting (phase) | V~: blocks beyond {PARTING:g} |",
          "|---|---|---|---|---|---|---|---|"]
    for (tier, mode), f in panels.items():
        cells = []
        for q, _ in QUANTITIES:
            p, phase, n = widest_parting(f["mean"], q)
            cells += (["none (no seed spread)", "-"] if math.isnan(p)
                      else [f"{p:+.2f} ({phase:.2f})", f"{n} of {PARTS}"])
        md.append(f"| {tier} | {mode} | {f['seeds']} | {f['half_turns']} | " + " | ".join(cells)
                  + " |")
    return Section("", "\n".join(md), (path,))


def datasets(ctx) -> list:
    """The step's 'produce': the pairs are made by Figs. 6-8's steps; list the tier's own."""
    return [p for mode in MODES if (p := dataset_path(ctx.data_dir, mode, ctx.tier)).is_file()]
