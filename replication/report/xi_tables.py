"""The report tables and facts of xi against gravity (Eq. 7: the YADE calibration and the LAMMPS
ladder) and of RFT against the DEM pairs.

Each function takes a dataset already read (``xi_calibration[_<tier>].nc``,
``xi_ladder_<tier>.nc``, ``rft_dem_pairs[_<tier>].nc``) and returns Markdown lines; the DEM
side's intervals are ``replication.dem.pair_summary.steady_intervals``'.  What the sections
measure: ``docs/reading_the_report.md``.
"""
from __future__ import annotations

import numpy as np

from replication.vocabulary import MODES, SIZES

from .markdown import table


def xi_runs_table(ds) -> list[str]:
    """Every plate run of ``xi_calibration.nc``: its case, bed and fitted xi."""
    rows = []
    for i in range(ds.sizes["run"]):
        v = {k: ds[k].values[i] for k in ("case", "g", "seed", "bed_length_L", "bed_depth_L",
                                          "speed_factor", "stiffness_factor", "n_grains", "xi",
                                          "xi_over_rho_g", "xi_slope", "linearity")}
        rows.append((v["case"], f"{float(v['g']):g}", int(v["seed"]),
                     f"{float(v['bed_length_L']):g} x {float(v['bed_depth_L']):g}",
                     f"{float(v['speed_factor']):g}", f"{float(v['stiffness_factor']):g}",
                     int(v["n_grains"]), f"{float(v['xi']):.4g}", f"{float(v['xi_over_rho_g']):.4g}",
                     f"{float(v['xi_slope']):.4g}", f"{float(v['linearity']):.3f}"))
    return table(("case", "g [m/s^2]", "seed", "bed [L]", "v / sqrt(gL)", "k factor", "grains",
                  "xi [N/m^3]", "xi/(rho g) [1/m]", "free slope [N/m^3]", "linearity"), rows)


def xi_means_table(ds) -> list[str]:
    """The seed means of xi per gravity and their ratio to the reference gravity's."""
    rows = [(f"{g:g}", int(ds["n_seeds"].values[j]),
             f"{ds['xi_mean'].values[j]:.4g} +- {ds['xi_sem_pooled'].values[j]:.2g}",
             f"{ds['ratio_to_ref'].values[j]:.3f} +- {ds['ratio_to_ref_err'].values[j]:.3f}",
             f"{ds['ratio_predicted'].values[j]:.3f}")
            for j, g in enumerate(ds["gravity"].values)]
    return table(("g [m/s^2]", "seeds", "xi mean +- s.e. (pooled) [N/m^3]", "xi(g)/xi(9.8)",
                  "Eq. 7"), rows)


def xi_checks_line(ds) -> str:
    """The checks against the main runs (speed, bed size, stiffness, ratios) as recorded."""
    return (f"Checks against the main run of the same g and seed. Half speed: "
            f"{ds.attrs['speed_check']}. Wider bed: {ds.attrs['wide_check']}. Deeper bed: "
            f"{ds.attrs['deep_check']}. Stiffer contacts: "
            f"{ds.attrs.get('stiffness_check', 'not run')}. Linearity tolerance "
            f"{ds.attrs['linearity_tolerance']}. Seed scatter pooled over the gravities: "
            f"{float(ds.attrs['seed_relative_sd_pooled']):.3f} of the mean per run. "
            f"Ratio checks: {ds.attrs.get('ratio_checks', 'none')}.")


def ladder_table(ds) -> list[str]:
    """Per stiffness and gravity of ``xi_ladder_<tier>.nc``: the seed means of xi and the
    ratio to the reference gravity's with its 95 % interval."""
    rows = []
    for i, f in enumerate(ds["stiffness"].values):
        for j, g in enumerate(ds["gravity"].values):
            rows.append((f"{f:g}", f"{g:g}", int(ds["n_seeds"].values[i, j]),
                         f"{ds['xi_mean'].values[i, j]:.4g}",
                         f"{ds['xi_seed_relative_sd'].values[i, j]:.3f}",
                         f"{ds['ratio_to_ref'].values[i, j]:.3f} "
                         f"[{ds['ratio_low'].values[i, j]:.3f}, "
                         f"{ds['ratio_high'].values[i, j]:.3f}]",
                         f"{ds['ratio_predicted'].values[j]:.3f}"))
    return table(("f", "g [m/s^2]", "seeds", "xi mean [N/m^3]", "seed sd / mean",
                  "xi(g)/xi(9.8), 95 % interval", "Eq. 7"), rows)


#: The words of a ladder's three-valued verdicts (1, 0, -1).
WITHIN = {1: "yes", 0: "no", -1: "not all run"}


def ladder_checks_line(ds) -> str:
    """The bed-size checks of the ladder against its main runs, and the plates' linearity."""
    checks = "; ".join(
        f"{name} at g = {g:g}: "
        + (f"{100 * ds['size_check_rel'].values[i, j]:+.1f} % (seeds: "
           f"{100 * ds['size_check_seed_sd'].values[j]:.1f} %)"
           if np.isfinite(ds["size_check_rel"].values[i, j]) else "not run")
        for i, name in enumerate(ds["size_check"].values)
        for j, g in enumerate(ds["check_gravity"].values))
    within = WITHIN[int(ds.attrs["size_checks_within_seed_scatter"])]
    return (f"Bed-size checks (seed 1, against the main run of the same g): {checks}. "
            f"Every check within the seed scatter: {within}. Linearity: "
            f"{np.nanmin(ds['linearity'].values):.2f} to {np.nanmax(ds['linearity'].values):.2f}.")


def _iv(row, key: str, j: int) -> str:
    v, lo, hi = (float(row[f"{key}{e}"].values[j]) for e in ("", "_low", "_high"))
    return f"{v:.3f} [{lo:.3f}, {hi:.3f}]"


def ladder_seed_mean_lines(ds) -> list[str]:
    """Each size check run on more than one seed: its seed mean of xi against the main runs'
    and Eq. 7's ratio on its bed, with their intervals."""
    if "size_check_n_seeds" not in ds:
        return []
    out = []
    for i, name in enumerate(ds["size_check"].values):
        row = ds.isel(size_check=i)
        n = row["size_check_n_seeds"].values
        if min(n) < 2:
            continue
        parts = [f"g = {g:g}: xi {_iv(row, 'size_check_to_main', j)} of the main runs', "
                 f"xi(g)/xi(9.8) {_iv(row, 'size_check_ratio_to_ref', j)}"
                 for j, g in enumerate(row["check_gravity"].values)]
        out += ["", f"The {name} bed over {min(n)} seeds (95 % intervals): " + "; ".join(parts)
                + "."]
    return out


def ladder_cross_engine_line(ds) -> str:
    """YADE's plate against LAMMPS's on the same beds, or that it is not run yet."""
    n = int(ds.attrs.get("cross_engine_beds", 0))
    if not n:
        return "Cross-engine check (YADE's plate on the LAMMPS beds): not run yet."
    per = "; ".join(
        f"g = {g:g}: " + ", ".join(f"{100 * v:+.1f}" for v in ds["cross_engine_rel"].values[j])
        + f" % (seeds' sd {100 * ds['cross_engine_seed_sd'].values[j]:.1f} %)"
        for j, g in enumerate(ds["cross_gravity"].values))
    within = WITHIN[int(ds.attrs["cross_engine_within_seed_scatter"])]
    return (f"Cross-engine check, YADE's plate on the same LAMMPS beds, xi_YADE / xi_LAMMPS - 1 "
            f"per seed: {per}; mean over {n} beds {100 * ds.attrs['cross_engine_mean_rel']:+.1f} % "
            f"[{100 * ds.attrs['cross_engine_low']:+.1f}, {100 * ds.attrs['cross_engine_high']:+.1f}] "
            f"(95 %). Mean within the seed scatter: {within}.")


def _inside(interval, value: float) -> str:
    """*yes* or *no*: ``value`` in the bounded ``interval``; *unbounded* otherwise."""
    if not interval.bounded:
        return "unbounded"
    return "yes" if interval.contains(value) else "no"


def rft_xi_text(rft) -> str:
    """The calibrated xi of each test of ``rft_dem_pairs.nc``, with its gravity."""
    cal = {s: rft.sel(mode="walking", size=s, xi_model="calibrated") for s in SIZES}
    return ", ".join(f"{float(cal[s]['xi']):.4g} N/m^3 at g = {float(cal[s]['g']):g}"
                     for s in SIZES)


def rft_dem_table(rft, dem: dict) -> list[str]:
    """RFT's steady means and ratios beside the DEM's intervals, per mode and quantity.

    Parameters
    ----------
    rft : xarray.Dataset
        ``rft_dem_pairs[_<tier>].nc``.
    dem : dict
        ``{mode: (seed pairs, pair_summary.steady_intervals(seed pairs))}``; a mode without
        the tier's pair is ``([], None)``.
    """
    rows = []
    for mode in MODES:
        sets, found = dem[mode]
        for q in ("P_tilde", "V_tilde"):
            m = rft[f"{q}_mean"].sel(mode=mode)
            rs, rb = (float(m.sel(size=s, xi_model="calibrated")) for s in SIZES)
            prop = m.sel(xi_model="proportional")
            ratio_p = float(prop.sel(size="big")) / float(prop.sel(size="small"))
            if found is not None:
                d = found[q]
                dem_cells = (d["small"].text(4), d["big"].text(4), d["ratio"].text(),
                             f"{len(sets)}, {d['small'].n[0]}", f"{rs / d['small'].value:.3g}",
                             f"{rb / d['big'].value:.3g}", _inside(d["ratio"], rb / rs))
            else:
                dem_cells = ("-",) * 7
            rows.append((mode, f"<{q}>", f"{rs:.4g}", f"{rb:.4g}", f"{rb / rs:.4f}",
                         f"{ratio_p:.4f}", *dem_cells))
    return table(("mode", "quantity", "RFT small", "RFT big", "RFT big/small (calibrated xi)",
                  "RFT big/small (xi ~ g)", "DEM small, 95 %", "DEM big, 95 %",
                  "DEM big/small, 95 %", "DEM seeds, half turns", "RFT/DEM small",
                  "RFT/DEM big", "RFT big/small in DEM's"), rows)
