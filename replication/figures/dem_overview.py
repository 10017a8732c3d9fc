"""Every DEM pair of a tier at a glance: the big/small ratios of the steady means against the
3 % band, one row per pair (the tier's own, its seeds, stiffnesses, run lengths and pulls).
At the quick tier the paper tier's own pairs (LAMMPS at the paper's stiffness, every seed)
lead each mode's rows wherever their datasets are committed: they are the replication.

Reads the datasets of every pair of ``replication.dem.variants.STUDIES`` (the table decides
the rows); runs nothing.  What a row varies and how its beds were made is read from the dataset's own spec, so a
row says what was run, not what the tables say now.  A ratio of means is ill-conditioned where
a mean is small against its curve's swing (walking's power, trudging's velocity), so the
difference of the means over the small curve's RMS is given beside the power's ratio.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset, spec_of
from replication.dem.agreement import CLAIM_TOLERANCE, agreement
from replication.dem.knobs import dataset_path
from replication.dem.variants import overview
from replication.figures import subplots, tier_figure
from replication.figures.dem_pair_figure import HUB_GAP_WORDS, hub_gap
from replication.vocabulary import MODES, PAPER_TIER

#: [-] the claim's band about 1
BAND = CLAIM_TOLERANCE

#: [-] the figure's ratio axis; a ratio outside it is drawn at the edge as an open marker
RATIO_AXIS = (0.0, 2.5)


def pairs(tier: str) -> list[tuple[str, dict]]:
    """``[(mode, dataset_path keywords)]`` of every pair the pipeline makes at ``tier``, each
    once (``replication.dem.variants.overview``): per mode its own pair, then the variants of
    each study."""
    return [(v.mode, v.kw) for v in overview(tier)]


def describe(ds) -> dict:
    """What a pair's dataset was run with, from its spec (the small test's; both tests share
    these): stiffness factor, bed depth [L], whether its beds were held at rest, bed seed, run
    length [t_tilde] and pull F_d / (M g)."""
    small = spec_of(ds)["runs"]["small"]
    bed = small["bed"]
    return {"f": bed["contact"]["stiffness_factor"], "depth_L": bed["depth_L"],
            "held": bed.get("rest_hold") is not None, "seed": bed["seed"],
            "duration": small["duration_t_tilde"],
            "pull": float(ds.attrs.get("drawbar_ratio", 0.0))}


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
        a = agreement(ds)
        d = describe(ds)
        label = _label(mode, d) + (f" ({tier})" if tier != ctx.tier else "")
        rows.append({"mode": mode, "tier": tier, "dataset": path.name,
                     "own": not kw or tier != ctx.tier, **d,
                     "half_turns": a["half_turns"], "P": a["P_tilde"], "V": a["V_tilde"],
                     "hub_gap": hub_gap(ds), "label": label})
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
    lead = (f"the paper tier's own pairs (LAMMPS at the paper's stiffness, tier `{PAPER_TIER}`, "
            "every seed) where committed, then " if ctx.tier == "quick" else "")
    md = [f"Every DEM pair of tier `{ctx.tier}` that the pipeline makes, in one table: {lead}the "
          "figure's own pair of each mode first, then the same pair on beds of another seed, at "
          "another contact stiffness f = k / k_paper, over a longer run and pulled back by "
          "F_d = F~ M g (the sections below give each). What a row was run with is read from "
          "its dataset's spec. Means over each run's steady window (`replication.dem.agreement`);"
          f" within the claim: |ratio - 1| <= {BAND:g}. The power's mean is a small difference "
          "of large swings in walking, and so is trudging's velocity, so their ratios are "
          "ill-conditioned there: (<X~>_b - <X~>_s) / RMS_s says how far apart the means are "
          f"in units of the small test's curve. Hub gap: {HUB_GAP_WORDS}. "
          "Reproduce: `python -m replication figure dem_overview --tier "
          f"{ctx.tier}` (draws from the datasets; `figure all` makes them).", ""]
    if missing:
        md += ["Missing: " + "; ".join(missing) + ".", ""]
    md += ["| mode | tier | dataset | f | bed depth [L] | beds | seed | run t~ | pull F~ | "
           "half turns | P~ big/small | (<P~>_b - <P~>_s) / RMS_s | V~ big/small | "
           "(<V~>_b - <V~>_s) / RMS_s | hub gap |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        md.append(f"| {r['mode']} | {r['tier']} | `{r['dataset']}` | {r['f']:g} | {r['depth_L']:g} | "
                  f"{'held' if r['held'] else 'as built'} | {r['seed']} | {r['duration']:g} | "
                  f"{r['pull']:g} | {r['half_turns']} | {r['P']['ratio']:.3f} | "
                  f"{r['P']['mean_diff_over_rms']:+.3f} | {r['V']['ratio']:.3f} | "
                  f"{r['V']['mean_diff_over_rms']:+.3f} | {r['hub_gap']} |")
    inside = [r["label"] for r in rows
              if abs(r["P"]["ratio"] - 1) <= BAND and abs(r["V"]["ratio"] - 1) <= BAND]
    md += ["", "Within the band in both power and velocity: "
           + ("; ".join(inside) if inside else "none") + "."]
    return Section("", "\n".join(md), (path,))


def datasets(ctx) -> list:
    """The step's 'produce': the datasets are made by the other DEM steps; list those there."""
    return [p for mode, kw in pairs(ctx.tier)
            if (p := dataset_path(ctx.data_dir, mode, ctx.tier, **kw)).is_file()]
