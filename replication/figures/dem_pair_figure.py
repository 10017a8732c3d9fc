"""Figs. 6-8: one DEM pair (small red, big blue) from ``data/dem_<mode>_<tier>.nc``.

Panels: (a) both systems at a common t_tilde, grains and bar drawn in units of L about the
hub, so their geometric similarity can be judged; (b) P_tilde and (c) V_tilde against t_tilde,
with the RFT prediction of both tests as a third pair of (dashed) curves when the tier's
``data/rft_dem_pairs[_<tier>].nc`` is there (xi calibrated at each test's gravity).  At the
paper tier the quick tier's pair (YADE, softened contacts) is drawn beside it in pale lines, and
the quick report shows the paper tier's figure first wherever its dataset is committed.
Reads datasets only (made by :mod:`replication.runs.dem_pairs` and
:mod:`replication.runs.rft_dem_pairs`); never runs an engine.  The studies' figures, each pair
beside its variants, are drawn by :mod:`replication.figures.dem_study`.
"""
from __future__ import annotations

import dataclasses

import numpy as np
from matplotlib.collections import EllipseCollection
from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, engine_of, read_dataset, spec_of
from replication.dem.agreement import agreement, phase_means
from replication.dem.knobs import dataset_path
from replication.runs import rft_dem_pairs
from replication.vocabulary import MODES, PAPER_TIER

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


def _stiffness(ds) -> float:
    """The contact stiffness factor f (k used / k paper) of a pair dataset, from its spec."""
    return float(spec_of(ds)["runs"]["small"]["bed"]["contact"]["stiffness_factor"])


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
                        f"({engine_of(beside)}, f = {_stiffness(beside):g})")
        for size, (t, P, V) in rft.items():
            keep = t <= t_end
            ax.plot(t[keep], (P if name == "P_tilde" else V)[keep], ls="--", lw=0.9,
                    color=COLOURS[size], alpha=0.8, label=f"RFT {size}")
        ax.axvspan(*agr["window"], color="0.9", zorder=0, label="steady window")
        ax.set_ylabel(label)
        ax.set_xlabel(r"$\tilde t$")
        ax.set_title(f"{tag} ratio big/small of means = {agr[name]['ratio']:.3f}", fontsize=9)
        ax.legend(fontsize=8, loc="best")
    fig.suptitle(f"Fig. {fig_label}: {mode}, DEM ({engine_of(ds)}, f = {_stiffness(ds):g}), "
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
    P, V = agr["P_tilde"], agr["V_tilde"]
    stop = (ds.attrs.get("stop_reason_small"), ds.attrs.get("stop_reason_big"))
    md = [
        f"DEM ({ds.attrs.get('source', '?')}), tier `{ctx.tier}`; dataset `{path_ds.name}`. "
        f"Reproduce: `{command}`.", "",
        f"Steady window t~ in [{agr['window'][0]:.2f}, {agr['window'][1]:.2f}]: the last "
        f"{agr['half_turns']} whole half turn(s) of the bar (T_half = pi sqrt(g~) = "
        f"{agr['T_half']:.3f}) after the transient (see `replication.dem.agreement`).", "",
        "| quantity | <.>_small | <.>_big | big / small | (<.>_b - <.>_s) / RMS_s | "
        "RMS diff / RMS_s (raw) | same, smoothed over T_half |",
        "|---|---|---|---|---|---|---|",
        f"| P~ | {P['small']:.4g} | {P['big']:.4g} | {P['ratio']:.4f} | "
        f"{P['mean_diff_over_rms']:+.3f} | {P['rms_rel']:.3f} | {P['smoothed_rms_rel']:.3f} |",
        f"| V~ | {V['small']:.4g} | {V['big']:.4g} | {V['ratio']:.4f} | "
        f"{V['mean_diff_over_rms']:+.3f} | {V['rms_rel']:.3f} | {V['smoothed_rms_rel']:.3f} |", "",
        f"Runs stopped by: {stop[0]} (small), {stop[1]} (big); grains removed (left the domain): "
        f"{int(ds['removed_grains'].sel(size='small'))} / {int(ds['removed_grains'].sel(size='big'))}; "
        f"run wall time {float(ds['run_wall_time'].sel(size='small')) / 60:.1f} / "
        f"{float(ds['run_wall_time'].sel(size='big')) / 60:.1f} min.", "",
        _overlap_line(ctx, mode), "",
        _beds_line(ds), "",
        floor_line(ds), "",
        *_phase_table(ds, agr), "",
        *_seed_lines(ctx, mode),
    ]
    if beside is not None:
        b = agreement(beside)
        md += ["", f"Pale lines: the quick tier's pair ({engine_of(beside)}, f = "
               f"{_stiffness(beside):g}; `dem_{mode}_{BESIDE_TIER}.nc`), big/small of the steady "
               f"means P~ {b['P_tilde']['ratio']:.4f}, V~ {b['V_tilde']['ratio']:.4f} over its "
               f"last {b['half_turns']} half turn(s)."]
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


def _phase_table(ds, agr) -> list[str]:
    """Report lines: where in the half turn the two curves part (``agreement.phase_means``)."""
    parts = 6
    md = [f"Where the curves part: means over sixths of the half turn in the steady window "
          f"({agr['half_turns']} half turn(s) folded onto one; "
          "`replication.dem.agreement.phase_means`); t~ is the part's first occurrence, z/L "
          "the hub's height over the initial surface in units of L.", "",
          "| t~ | <P~>_s | <P~>_b | (<P~>_b - <P~>_s) / RMS_s | <V~>_s | <V~>_b | z/L s | z/L b |",
          "|---|---|---|---|---|---|---|---|"]
    for r in phase_means(ds, parts):
        md.append(f"| {r['start']:.2f}-{r['end']:.2f} | {r['P_tilde_small']:.4f} | "
                  f"{r['P_tilde_big']:.4f} | {r['dP_over_rms']:+.2f} | {r['V_tilde_small']:.4f} | "
                  f"{r['V_tilde_big']:.4f} | {r['z_over_L_small']:.3f} | {r['z_over_L_big']:.3f} |")
    return md


#: Where each engine holds a bed at rest: a step of its own in YADE, the builder's last phase in
#: LAMMPS.
HOLD_SCRIPTS = {"yade": "`yade_scripts/rest_bed.py`",
                "lammps": "the hold phase of `lammps_scripts/build_bed.py`"}


def _beds_line(ds) -> str:
    """How the pair's beds were accepted as settled, from the dataset's own spec."""
    runs = spec_of(ds)["runs"]
    holds = [runs[size]["bed"].get("rest_hold") for size in ("small", "big")]
    if holds == [None, None]:
        return ("Beds: as built, accepted at the builder's first undamped check below the "
                "criterion; a bed can pass it at a lull and then collapse "
                "(docs/known_problems.md).")
    text = " / ".join("none" if h is None else f"{h:g}" for h in holds)
    script = HOLD_SCRIPTS.get(engine_of(ds, "yade").lower(), HOLD_SCRIPTS["yade"])
    return (f"Beds: held at rest, small / big {text} sqrt(2 r_min / g): run undamped at the "
            "run's step with every grain below v_tol at every check for that time, settled "
            f"again with damping first where they were not ({script}).")


def floor_line(ds) -> str:
    """How close the bar comes to its bed's floor in both tests (``replication.dem.clearance``)."""
    from replication.dem import clearance

    c = clearance.floor_clearance(ds)
    s, b = c["small"], c["big"]
    text = (f"Bar over the bed's floor in the steady window (`replication.dem.clearance`), small / "
            f"big: lowest point z/L {s.lowest_L:.3f} / {b.lowest_L:.3f} over a floor at "
            f"{s.floor_L:.3f} / {b.floor_L:.3f}; smallest gap {s.gap_grains:.2f} / "
            f"{b.gap_grains:.2f} mean grain diameters, under {clearance.NEAR_FLOOR_GRAINS:g} for "
            f"{s.near_fraction:.0%} / {b.near_fraction:.0%} of the window.")
    if min(s.gap_grains, b.gap_grains) < clearance.NEAR_FLOOR_GRAINS:
        text += (" **The bar reaches the floor**: the bed's floor, not only its grains, bears "
                 "it, unlike the granular half-space the paper's scaling assumes "
                 "(docs/known_problems.md).")
    return text


def _overlap_line(ctx, mode: str) -> str:
    """The contact overlaps this tier's stiffness allows in both tests (``replication.dem.overlap``)."""
    from replication.dem import overlap, tiers

    runs = tiers.run_specs(ctx.tables, mode, ctx.tier)
    est = {s: overlap.estimates(r) for s, r in runs.items()}
    f = runs["small"].bed.contact.stiffness_factor
    return (f"Overlap / grain diameter allowed by the tier's stiffness (f = {f:g}; estimates from the "
            "inputs, `replication.dem.overlap`), small / big: bed floor "
            f"{est['small']['bed']:.2%} / {est['big']['bed']:.2%}, bar's weight on two contacts "
            f"{est['small']['bar_static']:.2%} / {est['big']['bar_static']:.2%}, tip impact "
            f"{est['small']['impact']:.2%} / {est['big']['impact']:.2%}. The paper's scaling "
            "assumes rigid grains; an overlap that differs between the two tests breaks the "
            "similarity the pair relies on.")


def _seed_lines(ctx, mode: str) -> list[str]:
    """Report lines: the big/small ratios with 95 % intervals over every seed's half turns,
    and, with two seeds or more, where the phase-averaged curves part against the seeds'
    spread (``replication.dem.statistics``)."""
    from replication.dem import statistics
    from replication.dem.replicates import seed_pairs

    sets = seed_pairs(ctx.data_dir, mode, ctx.tier)
    try:
        iv = statistics.pair_intervals(sets)
    except ValueError as exc:
        return [f"Intervals over seeds and half turns: none ({exc})."]
    md = [f"Over {len(sets)} seed(s) (seeds "
          f"{', '.join(str(spec_of(d)['runs']['small']['bed']['seed']) for d in sets)}; the longest "
          "pair of each), one sample per steady half turn, big/small with its 95 % interval "
          f"(Fieller, t-based; `replication.dem.statistics`): P~ {iv['P_tilde'].text()}, "
          f"V~ {iv['V_tilde'].text()}."]
    if len(sets) < 2:
        return md
    md += ["", "Phase-averaged curves over the seeds (twelfths of the half turn; mean of the "
           "seeds' phase means, +- their seed-to-seed s.d.); parting: (big - small) over the "
           "pooled seed s.d.", "",
           "| phase | P~ s | P~ b | P~ parting | V~ s | V~ b | V~ parting |",
           "|---|---|---|---|---|---|---|"]
    for r in statistics.phase_curves(sets, 12):
        md.append(f"| {r['phase']:.2f} | {r['P_tilde_small']:.4f} +- {r['P_tilde_small_sd']:.4f} "
                  f"| {r['P_tilde_big']:.4f} +- {r['P_tilde_big_sd']:.4f} | "
                  f"{r['P_tilde_parting']:+.2f} | {r['V_tilde_small']:.4f} +- "
                  f"{r['V_tilde_small_sd']:.4f} | {r['V_tilde_big']:.4f} +- "
                  f"{r['V_tilde_big_sd']:.4f} | {r['V_tilde_parting']:+.2f} |")
    return md


def mode_slopes(ctx) -> str:
    """Slopes through the origin of <X_b> against <X_s> across the three modes, with their
    95 % intervals over every seed's half turns (markdown)."""
    from replication.dem import statistics
    from replication.dem.replicates import seed_pairs

    by_mode = {}
    for mode in MODES:
        try:
            by_mode[mode] = seed_pairs(ctx.data_dir, mode, ctx.tier)
        except DatasetError:
            pass
    if len(by_mode) < 2:
        return "Mode-level slopes: need at least two modes' datasets."
    try:
        found = statistics.mode_slopes(by_mode)
    except ValueError as exc:
        return f"Mode-level slopes: no interval ({exc})."
    return (f"Mode level (least squares through the origin of <X~_b> against <X~_s> across "
            f"{', '.join(by_mode)}, 95 % interval, delta method, t-based): "
            + "; ".join(f"{q}: {iv.text(4)}" for q, iv in found.items()) + ".")


#: What ``hub_gap`` gives, in the words of a report.
HUB_GAP_WORDS = ("z_b/L - z_s/L over the sixths of the half turn, lowest to highest (negative: "
                 "the big bar rides lower)")


def hub_gap(ds) -> str:
    """The big hub's height less the small one's, z/L, over the sixths of the half turn of the
    steady window (``agreement.phase_means``): "lowest to highest" as markdown text."""
    gaps = [r["z_over_L_big"] - r["z_over_L_small"] for r in phase_means(ds, 6)]
    return f"{min(gaps):+.3f} to {max(gaps):+.3f}"
