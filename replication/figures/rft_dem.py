"""RFT cross-check of the DEM: xi against g, and RFT against DEM for the three bar-wheel pairs.

Reads datasets only, never runs an engine:

- ``xi_calibration.nc`` (:mod:`replication.runs.xi_calibration`): per-seed xi against g with the
  seed means, and the line xi = (xi(9.8) / 9.8) g of the paper's Eq. 7 (xi = rho g xi_hat);
  the force-depth curves with their fitted lines;
- ``rft_dem_pairs.nc`` (:mod:`replication.runs.rft_dem_pairs`): RFT P_tilde, V_tilde;
- ``dem_<mode>_<tier>.nc`` (:mod:`replication.runs.dem_pairs`, format in
  :mod:`replication.dem.assemble`) and its other seeds' pairs (:mod:`replication.dem.replicates`)
  when present: the DEM curves of the tier's seed, and the steady means over every seed's whole
  half turns after the transient with their 95 % intervals (:mod:`replication.dem.statistics`).

Draws ``xi_vs_g.png`` and ``rft_dem_<mode>.png`` (the DEM pair with RFT as a third pair of
curves; ``rft_dem_<mode>_<tier>.png`` beyond the quick tier); the tables are
:mod:`replication.report.xi_tables`'.  At the quick tier, the paper tier's RFT pairs (xi from
the LAMMPS ladder at the paper's stiffness, against the paper-tier DEM pairs) come first
wherever ``rft_dem_pairs_paper.nc`` is committed.  Reproduce:
``python -m replication figure rft_dem [--tier paper]``.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError, read_dataset, spec_of
from replication.dem.knobs import dataset_path
from replication.dem.pair_summary import steady_intervals
from replication.dem.replicates import seed_pairs
from replication.figures import subplots
from replication.report.xi_tables import (
    rft_dem_table,
    rft_xi_text,
    xi_checks_line,
    xi_means_table,
    xi_runs_table,
)
from replication.vocabulary import MODES, PAPER_TIER, SIZES

COMMAND = "python -m replication figure rft_dem"
XI_DOCS = "docs/reading_the_report.md#eq-7-xi-against-gravity"
DOCS = "docs/reading_the_report.md#rft-against-dem"
COLOURS = {"small": "tab:red", "big": "tab:blue"}
#: Paper's prediction of xi(g) / xi(9.8) (Eq. 7): g / 9.8.
PAPER_RATIOS = {39.2: 4.0, 1.62: 0.165}


def _path(data_dir, stem, tier):
    return Path(data_dir) / (f"{stem}.nc" if tier == "quick" else f"{stem}_{tier}.nc")


def _draw_ladder(ds, ax):
    """xi(39.2)/xi(9.8) against 1/f (the stiffness ladder) with its weighted line to 1/f = 0."""
    inv_f = 1.0 / ds["ladder_stiffness"].values
    ratio, err = ds["ladder_ratio"].values, ds["ladder_ratio_err"].values
    a, a_err = (float(ds.attrs[k]) for k in ("ladder_ratio_stiff_limit",
                                              "ladder_ratio_stiff_limit_err"))
    ax.errorbar(inv_f, ratio, yerr=err, fmt="o", color="k", capsize=3,
                label="seed mean +- 1 sigma")
    x = np.array([0.0, 1.05 * inv_f.max()])
    b = float(ds.attrs["ladder_ratio_slope_per_inverse_f"])
    ax.plot(x, a + b * x, "k:", lw=1, label="weighted line in 1/f")
    ax.errorbar([0.0], [a], yerr=[a_err], fmt="D", color="tab:green", capsize=3,
                label=f"1/f -> 0: {a:.2f} +- {a_err:.2f}")
    ax.axhline(float(ds.attrs["ladder_ratio_predicted"]), color="k", ls="--", lw=1,
               label="Eq. 7")
    g_hi, g_lo = ds["ladder_gravity"].values[::-1]
    ax.set_xlabel("1 / f  (f = k used / k paper)")
    ax.set_ylabel(rf"$\xi({g_hi:g}) / \xi({g_lo:g})$")
    ax.set_title("stiffness ladder: the ratio as contacts stiffen", fontsize=9)
    ax.legend(fontsize=7)


def _draw_xi(ds, path):
    ladder = "ladder_ratio" in ds
    fig, axes = subplots(1, 3 if ladder else 2, figsize=(16 if ladder else 11, 4.2),
                             constrained_layout=True)
    a0, a1 = axes[:2]
    if ladder:
        _draw_ladder(ds, axes[2])
    main = ds["case"].values == "main"
    a0.plot(ds["g"].values[main], ds["xi"].values[main], "o", mfc="none", label="seeds")
    for case, marker, label in (("slow", "v", "slow"), ("wide", ">", "wide"), ("deep", "^", "deep"),
                                ("stiff", "d", "stiffer contacts")):
        sel = ds["case"].values == case
        if sel.any():
            a0.plot(ds["g"].values[sel], ds["xi"].values[sel], marker, ms=5, alpha=0.7,
                    label=f"check: {label}")
    a0.errorbar(ds["gravity"].values, ds["xi_mean"].values, yerr=ds["xi_sem_pooled"].values, fmt="s",
                color="k", capsize=3, label="seed mean +- s.e.")
    g_ref = float(ds.attrs["reference_gravity_m_s2"])
    k = int(np.argmin(abs(ds["gravity"].values - g_ref)))
    gg = np.linspace(0, 1.05 * ds["gravity"].values.max(), 50)
    a0.plot(gg, ds["xi_mean"].values[k] / g_ref * gg, "k--", lw=1,
            label=r"Eq. 7: $\xi \propto g$ (through $g$ = 9.8)")
    a0.set_xlabel("g [m s$^{-2}$]")
    a0.set_ylabel(r"$\xi$ [N m$^{-3}$]")
    a0.legend(fontsize=8)
    a0.set_title("xi of the DEM grains (vertical plate penetration)")
    lo, hi = (float(v) for v in ds.attrs["fit_range_m"].split())
    for i in np.where(main)[0]:
        d = ds["depth"].values[i]
        p = ds["pressure"].values[i]
        g = float(ds["g"].values[i])
        line, = a1.plot(d * 1e3, p / g, lw=0.7, alpha=0.7,
                        label=f"g={g:g}, seed {int(ds['seed'].values[i])}")
        x = np.array([lo, hi])
        a1.plot(x * 1e3, float(ds["xi"].values[i]) * x / g,
                color=line.get_color(), lw=2)
    a1.axvspan(lo * 1e3, hi * 1e3, color="0.9", zorder=0)
    a1.set_xlabel("plate depth [mm]")
    a1.set_ylabel(r"$F_z / (L D g)$ [kg m$^{-3}$]")
    a1.set_title("F_z/(L D g) against depth; thick: xi depth, fitted range shaded", fontsize=9)
    a1.legend(fontsize=7, ncol=2)
    fig.savefig(path, dpi=130)


def _xi_markdown(ds):
    fit = " - ".join(f"{float(v) * 1e3:.2f}" for v in ds.attrs["fit_range_m"].split())
    lines = [f"Tier `{ds.attrs['tier']}`: the contact law and time-step rule of the DEM "
             "bar-wheel runs, at the stiffness factor of each run in the table (pinned per tier "
             "in `replication.runs.xi_calibration.STIFFNESS_FACTOR`). Plate: L = "
             f"{ds.attrs['plate_length_m'] * 1e3:g} mm of 0.8 mm spheres, D = "
             f"{ds.attrs['plate_width_m'] * 1e3:g} mm; xi = least-squares slope through the origin "
             f"of F_z/(L D) against depth over {ds.attrs['fit_range_L']} L ({fit} mm). The fit, "
             f"the checks and the ladder: {XI_DOCS}.", "", *xi_runs_table(ds), "",
             *xi_means_table(ds), "", xi_checks_line(ds), "",
             f"Stiffness ladder (`STIFFNESS_LADDER`; right panel): "
             f"{ds.attrs.get('ladder', 'not run')}."]
    return "\n".join(lines)


def _dem_pairs(data_dir, mode: str, tier: str):
    """(seeds' pairs, ``pair_summary.steady_intervals``) of ``mode`` at ``tier``; ``([], None)``
    without the tier's own pair."""
    try:
        sets = seed_pairs(data_dir, mode, tier)
    except DatasetError:
        return [], None
    return sets, steady_intervals(sets)


def _draw_pair(rft, dem, mode, path):
    fig, axes = subplots(2, 1, figsize=(7, 6), sharex=True, constrained_layout=True)
    for ax, q in zip(axes, ("P_tilde", "V_tilde"), strict=True):
        for s in SIZES:
            r = rft.sel(mode=mode, size=s, xi_model="calibrated")
            ax.plot(r["t_tilde"].values, r[q].values, color=COLOURS[s], ls="--", lw=1,
                    label=f"RFT {s}")
            if dem is not None:
                seed = spec_of(dem)["runs"][s]["bed"]["seed"]
                ax.plot(dem["t_tilde"].sel(size=s).values, dem[q].sel(size=s).values,
                        color=COLOURS[s], lw=0.8, alpha=0.8, label=f"DEM {s}, seed {seed}")
        ax.set_ylabel(q.replace("_tilde", "~"))
        ax.legend(fontsize=7, ncol=2)
    axes[1].set_xlabel("t~ = t sqrt(g/L)")
    if dem is not None:
        axes[1].set_xlim(0, float(np.nanmax(dem["t_tilde"].values)))
    fig.suptitle(f"{mode}: RFT (calibrated xi) " + ("and DEM" if dem is not None else
                                                    "(DEM dataset absent)"))
    fig.savefig(path, dpi=130)


def _xi_part(ctx):
    """(markdown parts, figures) of the xi calibration, or a one-line note when it is absent."""
    try:
        xi = read_dataset(_path(ctx.data_dir, "xi_calibration", ctx.tier))
    except DatasetError as exc:
        return [f"xi calibration not available: {exc} Produce it with "
                f"`python -m replication figure xi --tier {ctx.tier}`."], []
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    p = ctx.fig_dir / "xi_vs_g.png"
    _draw_xi(xi, p)
    return ["### xi of the DEM grains against gravity", "", _xi_markdown(xi), ""], [p]


def _pairs_part(ctx):
    """(markdown parts, figures) of RFT against DEM per mode."""
    command = COMMAND + ("" if ctx.tier == "quick" else f" --tier {ctx.tier}")
    try:
        rft = read_dataset(_path(ctx.data_dir, "rft_dem_pairs", ctx.tier))
    except DatasetError as exc:
        return [f"RFT pair predictions not available: {exc} Produce them with `{command}`."], []
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    figs = []
    parts = [f"### RFT against DEM, per mode (tier `{ctx.tier}`)", "",
             f"RFT: `rft_model.simulate`, bar of L and D = {float(rft.attrs['D_m']) * 1e3:g} mm, "
             "xi = the seed mean measured at the test's gravity by the "
             f"{rft.attrs.get('xi_source', 'YADE xi calibration')} (xi = {rft_xi_text(rft)}); "
             f"steady means over the last {int(rft.attrs['periods']) // 2} of "
             f"{int(rft.attrs['periods'])} half turns; RFT's own tolerance for big against "
             f"small: {float(rft.attrs['rft_tolerance']):g}. DEM: every committed seed's pair, "
             f"95 % intervals (`replication.dem.statistics`). The columns: {DOCS}.", ""]
    absent, dem = [], {}
    for mode in MODES:
        sets, found = dem[mode] = _dem_pairs(ctx.data_dir, mode, ctx.tier)
        if found is None:
            absent.append(str(dataset_path(ctx.data_dir, mode, ctx.tier)))
        path = ctx.fig_dir / (f"rft_dem_{mode}.png" if ctx.tier == "quick"
                              else f"rft_dem_{mode}_{ctx.tier}.png")
        _draw_pair(rft, sets[0] if sets else None, mode, path)
        figs.append(path)
    parts += rft_dem_table(rft, dem)
    if absent:
        parts += ["", "DEM datasets absent at this tier (RFT drawn alone): "
                  + ", ".join(f"`{a}`" for a in absent) + "; produce them with "
                  f"`python -m replication figure 6 --tier {ctx.tier}` (7, 8)."]
    return parts, figs


def _body(parts: list[str]) -> list[str]:
    """A part without its own heading, for a section of its own (the section is the heading)."""
    return parts[2:] if parts and parts[0].startswith("### ") else parts


def plot_xi(ctx) -> Section:
    """Report section of the xi calibration alone (xi against g, force-depth curves); at the
    quick tier, followed by the paper tier's LAMMPS ladder (``replication.figures.xi_ladder``)
    wherever its dataset is committed.  At a tier that measures xi on the ladder
    (``replication.runs.xi_measurement``), the ladder's section."""
    from replication.figures import xi_ladder
    from replication.runs.xi_ladder import dataset_path
    from replication.runs.xi_measurement import by_ladder

    if by_ladder(ctx.tables, ctx.tier):
        return xi_ladder.plot(ctx)
    parts, figs = _xi_part(ctx)
    parts = _body(parts)
    if ctx.tier == "quick" and dataset_path(ctx.data_dir, PAPER_TIER).is_file():
        ladder = xi_ladder.plot(dataclasses.replace(ctx, tier=PAPER_TIER))
        parts += ["", f"### The xi ladder at the paper's stiffness (tier `{PAPER_TIER}`)", "",
                  ladder.markdown]
        figs = list(figs) + list(ladder.figures)
    return Section("", "\n".join(parts), tuple(figs))


def plot_pairs(ctx) -> Section:
    """Report section of RFT against DEM for the three pairs alone; at the quick tier, the
    paper tier's first wherever its RFT pairs are committed."""
    parts, figs = _pairs_part(ctx)
    if ctx.tier == "quick" and _path(ctx.data_dir, "rft_dem_pairs", PAPER_TIER).is_file():
        first, first_figs = _pairs_part(dataclasses.replace(ctx, tier=PAPER_TIER))
        parts, figs = first + [""] + parts, first_figs + figs
    else:
        parts = _body(parts)
    return Section("", "\n".join(parts), tuple(figs))


def plot(ctx) -> Section:
    """Both parts in one section (xi against g, then RFT against DEM); never fails on a
    missing dataset, says so instead."""
    p1, f1 = _xi_part(ctx)
    p2, f2 = _pairs_part(ctx)
    return Section("", "\n".join(p1 + [""] + p2),
                   tuple(f1 + f2))
