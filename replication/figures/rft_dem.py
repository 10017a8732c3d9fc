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
curves; ``rft_dem_<mode>_<tier>.png`` beyond the quick tier).  At the quick tier, the paper
tier's RFT pairs (xi from the LAMMPS ladder at the paper's stiffness, against the paper-tier
DEM pairs) come first wherever ``rft_dem_pairs_paper.nc`` is committed.  Reproduce:
``python -m replication figure rft_dem [--tier paper]``.
"""
from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError, read_dataset, spec_of
from replication.dem.knobs import dataset_path
from replication.figures import subplots
from replication.vocabulary import MODES, PAPER_TIER, SIZES

COMMAND = "python -m replication figure rft_dem"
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
    lines = [f"Tier `{ds.attrs['tier']}`: the contact law and time-step rule of the DEM "
             f"bar-wheel runs; the stiffness factor of each run is in the table (pinned per tier "
             f"in `replication.runs.xi_calibration.STIFFNESS_FACTOR`: a kinematic plate "
             f"stick-slips at stiffer contacts). Plate: L = {ds.attrs['plate_length_m'] * 1e3:g} mm "
             f"of 0.8 mm spheres, D = {ds.attrs['plate_width_m'] * 1e3:g} mm; xi = least-squares "
             f"slope through the origin (RFT's sigma = xi depth) of F_z/(L D) against depth over "
             f"{ds.attrs['fit_range_L']} L "
             f"({' - '.join(f'{float(v) * 1e3:.2f}' for v in ds.attrs['fit_range_m'].split())} mm).",
             "", "| case | g [m/s^2] | seed | bed [L] | v / sqrt(gL) | k factor | grains | "
             "xi [N/m^3] | xi/(rho g) [1/m] | free slope [N/m^3] | linearity |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for i in range(ds.sizes["run"]):
        lines.append(
            f"| {ds['case'].values[i]} | {float(ds['g'].values[i]):g} | {int(ds['seed'].values[i])} | "
            f"{float(ds['bed_length_L'].values[i]):g} x {float(ds['bed_depth_L'].values[i]):g} | "
            f"{float(ds['speed_factor'].values[i]):g} | "
            f"{float(ds['stiffness_factor'].values[i]):g} | {int(ds['n_grains'].values[i])} | "
            f"{float(ds['xi'].values[i]):.4g} | {float(ds['xi_over_rho_g'].values[i]):.4g} | "
            f"{float(ds['xi_slope'].values[i]):.4g} | {float(ds['linearity'].values[i]):.3f} |")
    lines += ["", "| g [m/s^2] | seeds | xi mean +- s.e. (pooled) [N/m^3] | xi(g)/xi(9.8) | Eq. 7 |",
              "|---|---|---|---|---|"]
    for j, g in enumerate(ds["gravity"].values):
        lines.append(f"| {g:g} | {int(ds['n_seeds'].values[j])} | {ds['xi_mean'].values[j]:.4g} +- "
                     f"{ds['xi_sem_pooled'].values[j]:.2g} | {ds['ratio_to_ref'].values[j]:.3f} +- "
                     f"{ds['ratio_to_ref_err'].values[j]:.3f} | {ds['ratio_predicted'].values[j]:.3f} |")
    lines += ["", f"Checks against the main run of the same g and seed. Half speed: "
              f"{ds.attrs['speed_check']}. Wider bed: {ds.attrs['wide_check']}. Deeper bed: "
              f"{ds.attrs['deep_check']}. Stiffer contacts: "
              f"{ds.attrs.get('stiffness_check', 'not run')}. Linearity tolerance "
              f"{ds.attrs['linearity_tolerance']} (largest bin-mean deviation from a free line, "
              f"relative to the line at the deepest point). Seed scatter pooled over the "
              f"gravities: {float(ds.attrs['seed_relative_sd_pooled']):.3f} of the mean per run. "
              f"Ratio checks: {ds.attrs.get('ratio_checks', 'none')}.", "",
              f"Stiffness ladder (`STIFFNESS_LADDER`; right panel): "
              f"{ds.attrs.get('ladder', 'not run')}. To first order in the overlap (~ m g / k) "
              "xi(g, f) = xi_inf(g) (1 + c g / f), so the ratio would be linear in 1/f with "
              "the ratio of rigid grains, the subject of Eq. 7, as its intercept; where the "
              "measured points curve (their steps grow as 1/f halves) the contacts are not yet "
              "in that regime and the intercept is a guide, not a limit."]
    return "\n".join(lines)


def _dem_pairs(data_dir, mode: str, tier: str):
    """(seeds' pairs, {quantity: {"small"|"big"|"ratio": Interval}}) of ``mode`` at ``tier``:
    every committed seed's pair (``replication.dem.replicates``), one sample per steady half
    turn, the means with their t-based 95 % intervals and the big/small ratio with Fieller's;
    ``([], None)`` without the tier's own pair; unbounded intervals where the seeds hold a
    single half turn in all."""
    from replication.dem import statistics
    from replication.dem.replicates import seed_pairs

    try:
        sets = seed_pairs(data_dir, mode, tier)
    except DatasetError:
        return [], None
    found = {}
    for q in ("P_tilde", "V_tilde"):
        small, big = statistics.half_turn_samples(sets, q)
        try:
            found[q] = {"small": statistics.mean_interval(small),
                        "big": statistics.mean_interval(big),
                        "ratio": statistics.ratio_interval(small, big)}
        except ValueError:  # one half turn in all: a mean, no interval
            found[q] = {k: statistics.Interval(v, -math.inf, math.inf, math.nan, (small.size,))
                        for k, v in (("small", small.mean()), ("big", big.mean()),
                                     ("ratio", big.mean() / small.mean()))}
    return sets, found


def _inside(interval, value: float) -> str:
    """*yes* or *no*: ``value`` in the bounded ``interval``; *unbounded* otherwise."""
    if not interval.bounded:
        return "unbounded"
    return "yes" if interval.contains(value) else "no"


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
             f"xi = the seed mean measured at the test's gravity by the "
             f"{rft.attrs.get('xi_source', 'YADE xi calibration')} (xi = "
             + ", ".join(f"{float(rft['xi'].sel(mode='walking', size=s, xi_model='calibrated')):.4g}"
                         f" N/m^3 at g = {float(rft['g'].sel(mode='walking', size=s, xi_model='calibrated')):g}"
                         for s in SIZES)
             + f"); steady means over the last {int(rft.attrs['periods']) // 2} of "
             f"{int(rft.attrs['periods'])} half turns.  DEM: every committed seed's pair, one "
             "sample per whole half turn after the transient (`replication.dem.agreement`), "
             "the means with their t-based 95 % intervals and big/small with Fieller's "
             "(`replication.dem.statistics`).  RFT big/small with xi calibrated at each "
             "gravity and with xi proportional to g (Eq. 7, from the g = 9.8 value); RFT's own "
             f"tolerance for big against small: {float(rft.attrs['rft_tolerance']):g}.  Last "
             "column: whether RFT's big/small (calibrated xi) lies in the DEM's interval.", "",
             "| mode | quantity | RFT small | RFT big | RFT big/small (calibrated xi) | "
             "RFT big/small (xi ~ g) | DEM small, 95 % | DEM big, 95 % | DEM big/small, 95 % | "
             "DEM seeds, half turns | RFT/DEM small | RFT/DEM big | RFT big/small in DEM's |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    absent = []
    for mode in MODES:
        sets, dem = _dem_pairs(ctx.data_dir, mode, ctx.tier)
        if dem is None:
            absent.append(str(dataset_path(ctx.data_dir, mode, ctx.tier)))
        path = ctx.fig_dir / (f"rft_dem_{mode}.png" if ctx.tier == "quick"
                              else f"rft_dem_{mode}_{ctx.tier}.png")
        _draw_pair(rft, sets[0] if sets else None, mode, path)
        figs.append(path)
        for q in ("P_tilde", "V_tilde"):
            m = rft[f"{q}_mean"].sel(mode=mode)
            rs, rb = (float(m.sel(size=s, xi_model="calibrated")) for s in SIZES)
            prop = m.sel(xi_model="proportional")
            ratio_p = float(prop.sel(size="big")) / float(prop.sel(size="small"))
            if dem is not None:
                d = dem[q]
                dem_cells = (f"{d['small'].text(4)} | {d['big'].text(4)} | {d['ratio'].text()} | "
                             f"{len(sets)}, {d['small'].n[0]} | "
                             f"{rs / d['small'].value:.3g} | {rb / d['big'].value:.3g} | "
                             f"{_inside(d['ratio'], rb / rs)}")
            else:
                dem_cells = "- | - | - | - | - | - | -"
            parts.append(f"| {mode} | <{q}> | {rs:.4g} | {rb:.4g} | {rb / rs:.4f} | "
                         f"{ratio_p:.4f} | {dem_cells} |")
    if absent:
        parts += ["", "DEM datasets absent at this tier (RFT drawn alone): "
                  + ", ".join(f"`{a}`" for a in absent) + "; produce them with "
                  f"`python -m replication figure 6 --tier {ctx.tier}` (7, 8)."]
    parts += ["", "RFT keeps no grain inertia and no memory of ruts: a skipping bar, which "
              "throws grains and lands in its own ejecta, is where RFT and DEM are expected "
              "to part."]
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
