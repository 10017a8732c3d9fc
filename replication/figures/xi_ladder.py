"""Eq. 7 at the paper's stiffness: xi(g)/xi(9.8) against the contact stiffness, in LAMMPS.

Reads ``xi_ladder_<tier>.nc`` (:mod:`replication.runs.xi_ladder`) only.  Draws
``xi_ladder.png``: per gravity, the ratio of the seed means with its 95 % interval over the
seeds against f, beside Eq. 7's g / 9.8 (Slonaker et al. 2017, xi = rho g xi_hat).
Reproduce: ``python -m replication figure xi_ladder --tier paper``.
"""
from __future__ import annotations

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.figures import subplots
from replication.runs.xi_ladder import dataset_path

COMMAND = "python -m replication figure xi_ladder --tier {tier}"


def _draw(ds, path):
    fig, axes = subplots(1, 2, figsize=(11, 4.2))
    f = ds["stiffness"].values
    g_ref = float(ds.attrs["reference_gravity_m_s2"])
    others = [j for j, g in enumerate(ds["gravity"].values) if g != g_ref]
    for ax, j in zip(axes, others, strict=True):
        g = float(ds["gravity"].values[j])
        r = ds["ratio_to_ref"].values[:, j]
        lo, hi = ds["ratio_low"].values[:, j], ds["ratio_high"].values[:, j]
        ax.errorbar(f, r, yerr=[r - lo, hi - r], fmt="o", color="k", capsize=3,
                    label="seed means, 95 % interval")
        ax.axhline(float(ds["ratio_predicted"].values[j]), color="k", ls="--", lw=1,
                   label=f"Eq. 7: {g / g_ref:.3g}")
        ax.set_xscale("log")
        ax.set_xlabel("f = k used / k paper")
        ax.set_ylabel(rf"$\xi({g:g}) / \xi({g_ref:g})$")
        ax.legend(fontsize=8)
    fig.suptitle("xi plate in LAMMPS: the gravity ratio as the contacts stiffen")
    fig.savefig(path, dpi=130)


def markdown(ds) -> str:
    """The section's text: the table per stiffness and gravity, and the size checks."""
    lines = ["| f | g [m/s^2] | seeds | xi mean [N/m^3] | seed sd / mean | xi(g)/xi(9.8), "
             "95 % interval | Eq. 7 |", "|---|---|---|---|---|---|---|"]
    for i, f in enumerate(ds["stiffness"].values):
        for j, g in enumerate(ds["gravity"].values):
            lines.append(
                f"| {f:g} | {g:g} | {int(ds['n_seeds'].values[i, j])} | "
                f"{ds['xi_mean'].values[i, j]:.4g} | {ds['xi_seed_relative_sd'].values[i, j]:.3f} "
                f"| {ds['ratio_to_ref'].values[i, j]:.3f} [{ds['ratio_low'].values[i, j]:.3f}, "
                f"{ds['ratio_high'].values[i, j]:.3f}] | {ds['ratio_predicted'].values[j]:.3f} |")
    checks = "; ".join(
        f"{name} at g = {g:g}: "
        + (f"{100 * ds['size_check_rel'].values[i, j]:+.1f} % (seeds: "
           f"{100 * ds['size_check_seed_sd'].values[j]:.1f} %)"
           if np.isfinite(ds["size_check_rel"].values[i, j]) else "not run")
        for i, name in enumerate(ds["size_check"].values)
        for j, g in enumerate(ds["check_gravity"].values))
    within = {1: "yes", 0: "no", -1: "not all run"}[int(ds.attrs["size_checks_within_seed_scatter"])]
    lines += ["", f"Bed-size checks (seed 1, against the main run of the same g): {checks}. "
              f"Every check within the seed scatter: {within}. Linearity (largest bin-mean "
              f"deviation from a free line, relative to it at the deepest point): "
              f"{np.nanmin(ds['linearity'].values):.2f} to {np.nanmax(ds['linearity'].values):.2f}.",
              *_seed_mean_lines(ds), "", _cross_engine_line(ds)]
    return "\n".join(lines)


def _seed_mean_lines(ds) -> list[str]:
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


def _iv(row, key: str, j: int) -> str:
    v, lo, hi = (float(row[f"{key}{e}"].values[j]) for e in ("", "_low", "_high"))
    return f"{v:.3f} [{lo:.3f}, {hi:.3f}]"


def _cross_engine_line(ds) -> str:
    """YADE's plate against LAMMPS's on the same beds, or that it is not run yet."""
    n = int(ds.attrs.get("cross_engine_beds", 0))
    if not n:
        return "Cross-engine check (YADE's plate on the LAMMPS beds): not run yet."
    per = "; ".join(
        f"g = {g:g}: " + ", ".join(f"{100 * v:+.1f}" for v in ds["cross_engine_rel"].values[j])
        + f" % (seeds' sd {100 * ds['cross_engine_seed_sd'].values[j]:.1f} %)"
        for j, g in enumerate(ds["cross_gravity"].values))
    within = {1: "yes", 0: "no", -1: "not all run"}[
        int(ds.attrs["cross_engine_within_seed_scatter"])]
    return (f"Cross-engine check, YADE's plate on the same LAMMPS beds, xi_YADE / xi_LAMMPS - 1 "
            f"per seed: {per}; mean over {n} beds {100 * ds.attrs['cross_engine_mean_rel']:+.1f} % "
            f"[{100 * ds.attrs['cross_engine_low']:+.1f}, {100 * ds.attrs['cross_engine_high']:+.1f}] "
            f"(95 %). Mean within the seed scatter: {within}.")


def plot(ctx) -> Section:
    """The ladder's section, or a line saying what produces it."""
    try:
        ds = read_dataset(dataset_path(ctx.data_dir, ctx.tier))
    except DatasetError as exc:
        return Section("", f"Not available: {exc} Produce it with "
                              f"`{COMMAND.format(tier='paper')}`.")
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / "xi_ladder.png"
    _draw(ds, path)
    return Section("", markdown(ds), (path,))
