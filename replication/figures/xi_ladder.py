"""Eq. 7 at the paper's stiffness: xi(g)/xi(9.8) against the contact stiffness, in LAMMPS.

Reads ``xi_ladder_<tier>.nc`` (:mod:`replication.runs.xi_ladder`) only.  Draws
``xi_ladder.png``: per gravity, the ratio of the seed means with its 95 % interval over the
seeds against f, beside Eq. 7's g / 9.8 (Slonaker et al. 2017, xi = rho g xi_hat); the tables
and checks are :mod:`replication.report.xi_tables`'.
Reproduce: ``python -m replication figure xi_ladder --tier paper``.
"""
from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.figures import subplots
from replication.report.xi_tables import (
    ladder_checks_line,
    ladder_cross_engine_line,
    ladder_seed_mean_lines,
    ladder_table,
)
from replication.runs.xi_ladder import dataset_path

COMMAND = "python -m replication figure xi_ladder --tier {tier}"
DOCS = "docs/reading_the_report.md#eq-7-xi-against-gravity"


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
    return "\n".join([*ladder_table(ds), "", ladder_checks_line(ds), *ladder_seed_mean_lines(ds),
                      "", ladder_cross_engine_line(ds), "",
                      f"Linearity and the checks: {DOCS}; the ladder: docs/xi_ladder.md."])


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
