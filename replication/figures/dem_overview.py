"""Every DEM pair of a tier at a glance: the big/small ratios of the steady means against the
3 % band, one row per pair (the tier's own, its seeds, stiffnesses, run lengths and pulls).
At the quick tier the paper tier's own pairs (LAMMPS at the paper's stiffness, every seed)
lead each mode's rows wherever their datasets are committed: they are the replication.

Reads the datasets of every pair of ``replication.dem.variants.STUDIES`` (the table decides
the rows); runs nothing.  What a row varies and how its beds were made is read from the
dataset's own spec (``replication.dem.pair_summary.summary``); the table is
:func:`replication.report.dem_tables.overview_table`.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem.agreement import CLAIM_TOLERANCE
from replication.dem.knobs import dataset_path
from replication.dem.pair_summary import summary
from replication.dem.variants import overview
from replication.figures import subplots, tier_figure
from replication.report.dem_pair import HUB_GAP_WORDS
from replication.report.dem_tables import inside_line, overview_table
from replication.vocabulary import MODES, PAPER_TIER

#: [-] the claim's band about 1
BAND = CLAIM_TOLERANCE

DOCS = "docs/reading_the_report.md#every-pair-at-a-glance"

#: [-] the figure's ratio axis; a ratio outside it is drawn at the edge as an open marker
RATIO_AXIS = (0.0, 2.5)


def pairs(tier: str) -> list[tuple[str, dict]]:
    """``[(mode, dataset_path keywords)]`` of every pair the pipeline makes at ``tier``, each
    once (``replication.dem.variants.overview``): per mode its own pair, then the variants of
    each study."""
    return [(v.mode, v.kw) for v in overview(tier)]


def _label(mode: str, d: dict) -> str:
    """The row's name: its mode and what it was run with."""
    extra = [f"f {d['f']:g}", f"seed {d['seed']}", f"{d['duration']:g} t~"]
    if d["pull"]:
        extra.append(f"pull {d['pull']:g}")
    return f"{mode}: " + ", ".join(extra)


def _entries(ctx) -> list[tuple[str, str, dict]]:
    """``[(mode, tier, dataset_path keywords)]`` of the rows, mode by mode: at the quick tier
    the paper tier's own pair on each of its seeds first, then the tier's own pairs."""
    ours = pairs(ctx.tier)
    out = []
    for mode in MODES:
        if ctx.tier == "quick":
            seeds = ctx.tables.modelling.dem_tiers[PAPER_TIER].seeds
            out += [(mode, PAPER_TIER, {} if s == seeds[0] else {"seed": s}) for s in seeds]
        out += [(m, ctx.tier, kw) for m, kw in ours if m == mode]
    return out


def _read(ctx) -> tuple[list[dict], list[str]]:
    rows, missing = [], []
    for mode, tier, kw in _entries(ctx):
        path = dataset_path(ctx.data_dir, mode, tier, **kw)
        try:
            ds = read_dataset(path)
        except DatasetError:
            if tier == ctx.tier:
                missing.append(path.name)
            continue
        row = summary(ds)
        label = _label(mode, row) + (f" ({tier})" if tier != ctx.tier else "")
        rows.append({"mode": mode, "tier": tier, "dataset": path.name,
                     "own": not kw or tier != ctx.tier, **row, "label": label})
    return rows, missing


def _draw(rows, path) -> None:
    n = len(rows)
    fig, axes = subplots(1, 2, figsize=(10.0, 1.2 + 0.32 * n), sharey=True,
                             constrained_layout=True)
    y = list(range(n))[::-1]
    lo, hi = RATIO_AXIS
    for ax, key, name in zip(axes, ("P", "V"), ("P", "V"), strict=True):
        ax.axvspan(1 - BAND, 1 + BAND, color="0.85", lw=0)
        ax.axvline(1.0, color="0.4", lw=0.8)
        for yi, r in zip(y, rows, strict=True):
            x = r[key]["ratio"]
            if lo <= x <= hi and r["tier"] == PAPER_TIER:
                ax.plot(x, yi, "D", ms=6, mec="k", mfc="tab:blue")
            elif lo <= x <= hi:
                ax.plot(x, yi, "o" if r["held"] else "s", ms=6, mec="k",
                        mfc="k" if r["own"] else "w")
            else:  # an arrow at the edge, with the value
                edge, marker, ha = (lo, "<", "left") if x < lo else (hi, ">", "right")
                ax.plot(edge, yi, marker, ms=7, color="tab:red", clip_on=False)
                ax.annotate(f"{x:.2f}", (edge, yi), xytext=(8 if x < lo else -8, 0),
                            textcoords="offset points", ha=ha, va="center", fontsize=7,
                            color="tab:red")
        for yi, (above, below) in zip(y[1:], zip(rows, rows[1:], strict=False), strict=False):
            if above["mode"] != below["mode"]:
                ax.axhline(yi + 0.5, color="0.6", lw=0.6)
        ax.set_xlim(lo, hi)
        ax.set_xlabel(f"$\\langle\\tilde {name}_b\\rangle / \\langle\\tilde {name}_s\\rangle$")
        ax.grid(axis="x", color="0.9", lw=0.5)
    axes[0].set_yticks(y, [r["label"] for r in rows], fontsize=8)
    axes[0].set_title(f"grey: 1 $\\pm$ {BAND:g}; filled: the tier's pair; circle: beds held at "
                      "rest, square: as built; blue diamond: paper tier; red: off the axis, "
                      "with its value", fontsize=8)
    fig.savefig(path, dpi=130)


def plot(ctx) -> Section:
    """Draw ``figures/dem_overview.png`` (``dem_overview_<tier>.png`` off the quick tier) and return
    its report section."""
    rows, missing = _read(ctx)
    if not rows:
        return Section("", "Not available: " + "; ".join(missing) + ". Produce them with "
                       f"`python -m replication figure all --tier {ctx.tier}`.", ())
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = tier_figure(ctx.fig_dir, "dem_overview", ctx.tier)
    _draw(rows, path)
    lead = (f"the paper tier's own pairs (tier `{PAPER_TIER}`, every seed) where committed, "
            "then " if ctx.tier == "quick" else "")
    md = [f"Every DEM pair of tier `{ctx.tier}` that the pipeline makes: {lead}each mode's own "
          "pair, then its variants; what a row was run with is read from its dataset's spec. "
          f"Within the claim: |ratio - 1| <= {BAND:g}. Hub gap: {HUB_GAP_WORDS}. Reproduce: "
          f"`python -m replication figure dem_overview --tier {ctx.tier}` (draws from the "
          f"datasets; `figure all` makes them). The columns and why both measures: {DOCS}.", ""]
    if missing:
        md += ["Missing: " + "; ".join(missing) + ".", ""]
    md += overview_table(rows) + ["", inside_line(rows, BAND)]
    return Section("", "\n".join(md), (path,))


def datasets(ctx) -> list:
    """The step's 'produce': the datasets are made by the other DEM steps; list those there."""
    return [p for mode, kw in pairs(ctx.tier)
            if (p := dataset_path(ctx.data_dir, mode, ctx.tier, **kw)).is_file()]
