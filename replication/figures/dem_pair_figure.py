"""Figs. 6-8: one DEM pair (small red, big blue) from ``data/dem_<mode>_<tier>.nc``.

Panels: (a) both systems at a common t_tilde, grains and bar drawn in units of L about the
hub, so their geometric similarity can be judged; (b) P_tilde and (c) V_tilde against t_tilde,
with the RFT prediction of both tests as a third pair of (dashed) curves when the tier's
``data/rft_dem_pairs[_<tier>].nc`` is there (xi calibrated at each test's gravity).  At the
paper tier the quick tier's pair (YADE, softened contacts) is drawn beside it in pale lines, and
the quick report shows the paper tier's figure first wherever its dataset is committed.
Reads datasets only (made by :mod:`replication.runs.dem_pairs` and
:mod:`replication.runs.rft_dem_pairs`); never runs an engine.  The section's tables and lines
are :mod:`replication.report.dem_pair`'s.  The studies' figures, each pair beside its
variants, are drawn by :mod:`replication.figures.dem_study`.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, engine_of, read_dataset
from replication.dem.agreement import agreement
from replication.dem.knobs import dataset_path
from replication.dem.pair_summary import stiffness, stored_runs
from replication.dem.replicates import seed_pairs
from replication.report.dem_pair import (
    DOCS,
    HUB_GAP_WORDS,
    agreement_table,
    beds_line,
    beside_line,
    floor_line,
    hub_gap,
    mode_slopes_line,
    overlap_line,
    phase_table,
    runs_line,
    seed_lines,
    window_line,
)
from replication.runs import rft_dem_pairs
from replication.vocabulary import MODES, PAPER_TIER

#: What other modules take from here: the two tests' colours and the hub gap column.
__all__ = ["COLOURS", "HUB_GAP_WORDS", "draw", "hub_gap", "plot", "section"]

COLOURS = {"small": "tab:red", "big": "tab:blue"}
WINDOW_L = (-1.5, 2.0)  # panel (a): x range about the hub, in units of L


def _snapshot(ax, ds, size, j):
    L = float(ds["L"].sel(size=size))
    gx = ds["snap_grain_x"].sel(size=size).values[j]
    gz = ds["snap_grain_z"].sel(size=size).values[j]
    gr = ds["snap_grain_r"].sel(size=size).values[j]
    wx = ds["snap_wheel_x"].sel(size=size).values[j]
    wz = ds["snap_wheel_z"].sel(size=size).values[j]
    ok = np.isfinite(gx)
    hub = np.nanmean(wx)
    x = (gx[ok] - hub) / L
    z = gz[ok] / L
    d = 2 * gr[ok] / L
    ax.add_collection(EllipseCollection(d, d, 0.0, units="xy", offsets=np.c_[x, z],
                                        offset_transform=ax.transData, facecolor="0.75",
                                        edgecolor="0.45", linewidths=0.2))
    okw = np.isfinite(wx)
    dw = np.full(okw.sum(), float(ds.attrs.get("wheel_sphere_diameter", 0.8e-3)) / L)
    ax.add_collection(EllipseCollection(dw, dw, 0.0, units="xy",
                                        offset_transform=ax.transData,
                                        offsets=np.c_[(wx[okw] - hub) / L, wz[okw] / L],
                                        facecolor=COLOURS[size], edgecolor="k", linewidths=0.2))
    ax.set_xlim(*WINDOW_L)
    ax.set_ylim(-0.85, 0.75)
    ax.set_aspect("equal")
    t = float(ds["snapshot_time"].sel(size=size).values[j])
    tt = t * np.sqrt(float(ds["g"].sel(size=size)) / L)
    ax.set_title(f"{size}: L = {1e3 * L:.1f} mm, g = {float(ds['g'].sel(size=size)):.1f} "
                 f"m/s$^2$, $\\tilde t$ = {tt:.2f}", fontsize=9)
    ax.set_ylabel("z / L")


def _rft_curves(data_dir, mode, tier="quick"):
    """{size: (t_tilde, P_tilde, V_tilde)} of the tier's RFT prediction with calibrated xi
    (``rft_dem_pairs[_<tier>].nc``), or {}."""
    if data_dir is None:
        return {}
    try:
        rft = read_dataset(rft_dem_pairs.dataset_path(data_dir, tier))
    except DatasetError:
        return {}
    out = {}
    for size in ("small", "big"):
        sel = rft.sel(mode=mode, size=size, xi_model="calibrated")
        t = sel["t_tilde"].values
        ok = np.isfinite(t)
        out[size] = (t[ok], sel["P_tilde"].values[ok], sel["V_tilde"].values[ok])
    return out


def draw(ds, path, mode, fig_label, data_dir=None, beside=None):
    """Draw the pair ``ds`` to ``path``; ``beside``: another tier's pair of the same mode, drawn
    in pale lines in panels (b) and (c); return ``agreement(ds)``."""
    fig = Figure(figsize=(11, 6.5), constrained_layout=True)
    gs = fig.add_gridspec(2, 2)
    snaps = ds["snapshot"].values
    j = len(snaps) - 2 if len(snaps) > 1 else 0  # 3/4 of the run: mid-stride, not the last sample
    for row, size in enumerate(("small", "big")):
        ax = fig.add_subplot(gs[row, 0])
        _snapshot(ax, ds, size, j)
        if row == 1:
            ax.set_xlabel("(x - x_hub) / L")
    fig.text(0.01, 0.98, "(a)", fontsize=11, va="top")
    agr = agreement(ds)
    rft = _rft_curves(data_dir, mode, ds.attrs.get("tier", "quick"))
    for row, (name, label, tag) in enumerate((("P_tilde", r"$\tilde P$", "(b)"),
                                              ("V_tilde", r"$\tilde V$", "(c)"))):
        ax = fig.add_subplot(gs[row, 1])
        for size in ("small", "big"):
            t = ds["t_tilde"].sel(size=size).values
            ax.plot(t, ds[name].sel(size=size).values, color=COLOURS[size], lw=0.8,
                    label=f"{size}")
        t_end = float(np.nanmax(ds["t_tilde"].values))
        if beside is not None:
            for size in ("small", "big"):
                tb = beside["t_tilde"].sel(size=size).values
                keep = tb <= t_end
                ax.plot(tb[keep], beside[name].sel(size=size).values[keep], lw=0.6, alpha=0.45,
                        color=COLOURS[size], label=f"{size}, tier {beside.attrs.get('tier', '?')} "
                        f"({engine_of(beside)}, f = {stiffness(beside):g})")
        for size, (t, P, V) in rft.items():
            keep = t <= t_end
            ax.plot(t[keep], (P if name == "P_tilde" else V)[keep], ls="--", lw=0.9,
                    color=COLOURS[size], alpha=0.8, label=f"RFT {size}")
        ax.axvspan(*agr["window"], color="0.9", zorder=0, label="steady window")
        ax.set_ylabel(label)
        ax.set_xlabel(r"$\tilde t$")
        ax.set_title(f"{tag} ratio big/small of means = {agr[name]['ratio']:.3f}", fontsize=9)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"Fig. {fig_label}: {mode}, DEM ({engine_of(ds)}, f = {stiffness(ds):g}), "
                 f"tier {ds.attrs.get('tier', '?')}: "
                 f"rho~ = {float(ds['rho_tilde'].sel(size='small')):.3g}, "
                 f"g~ = {float(ds['g_tilde'].sel(size='small')):.3g}")
    fig.savefig(path, dpi=130)
    return agr


#: The tier a non-quick pair is drawn beside (the cheap tier ``nox -s figures`` recomputes).
BESIDE_TIER = "quick"


def _beside(ctx, mode: str):
    """The quick tier's pair of ``mode``, drawn beside another tier's; ``None`` at the quick
    tier itself or without its dataset."""
    if ctx.tier == BESIDE_TIER:
        return None
    try:
        return read_dataset(dataset_path(ctx.data_dir, mode, BESIDE_TIER))
    except DatasetError:
        return None


def section(ctx, mode: str, fig_label: str) -> Section:
    """Draw ``fig<label>.png`` (``fig<label>_<tier>.png`` beyond the quick tier) from
    ``dem_<mode>_<tier>.nc`` and return its report section."""
    title = f"Fig. {fig_label}: {mode} (DEM)"
    path_ds = dataset_path(ctx.data_dir, mode, ctx.tier)
    command = f"python -m replication figure {fig_label} --tier {ctx.tier}"
    try:
        ds = read_dataset(path_ds)
    except DatasetError as err:
        return Section(title, f"Not available: {err}. Produce it with `{command}`.", ())
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / (f"fig{fig_label}.png" if ctx.tier == "quick"
                          else f"fig{fig_label}_{ctx.tier}.png")
    beside = _beside(ctx, mode)
    agr = draw(ds, path, mode, fig_label, ctx.data_dir, beside)
    md = [f"DEM ({ds.attrs.get('source', '?')}), tier `{ctx.tier}`; dataset `{path_ds.name}`. "
          f"Reproduce: `{command}`. How to read the measures below: {DOCS}.", "",
          window_line(agr), "", *agreement_table(agr), "", runs_line(ds), "",
          overlap_line(stored_runs(ds)), "", beds_line(ds), "",
          floor_line(ds), "", *phase_table(ds, agr), "",
          *seed_lines(seed_pairs(ctx.data_dir, mode, ctx.tier))]
    if beside is not None:
        md += ["", beside_line(beside, f"dem_{mode}_{BESIDE_TIER}.nc", agreement(beside))]
    return Section(title, "\n".join(md), (path,))


def plot(ctx, mode: str, figure: str) -> Section:
    """Draw ``fig<figure>.png`` of ``mode``'s pair and return its report section; the last of
    the modes (skipping, Fig. 8) adds the slopes across the modes.

    At the quick tier, a committed paper-tier pair of ``mode`` comes first (drawn with the
    quick pair beside it), and the quick tier's own section follows it."""
    sec = _with_slopes(ctx, mode, section(ctx, mode, figure))
    if ctx.tier != BESIDE_TIER or not dataset_path(ctx.data_dir, mode, PAPER_TIER).is_file():
        return sec
    paper = dataclasses.replace(ctx, tier=PAPER_TIER)
    first = _with_slopes(paper, mode, section(paper, mode, figure))
    return Section(sec.title, f"### At the paper's stiffness (tier `{PAPER_TIER}`)\n\n"
                   f"{first.markdown}\n\n### The quick tier (tier `{ctx.tier}`)\n\n"
                   f"{sec.markdown}", first.figures + sec.figures)


def _with_slopes(ctx, mode: str, sec: Section) -> Section:
    """``sec`` with the slopes across the modes appended after the last mode (Fig. 8)."""
    if mode != MODES[-1]:
        return sec
    return Section(sec.title, sec.markdown + "\n\n" + mode_slopes(ctx), sec.figures)


def mode_slopes(ctx) -> str:
    """Slopes through the origin of <X_b> against <X_s> across the three modes, with their
    95 % intervals over every seed's half turns (markdown)."""
    by_mode = {}
    for mode in MODES:
        try:
            by_mode[mode] = seed_pairs(ctx.data_dir, mode, ctx.tier)
        except DatasetError:
            pass
    return mode_slopes_line(by_mode)
