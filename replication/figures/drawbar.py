"""Drawbar-pull scaling (Eq. 9): <P~> and <V~> against F_d/(M g) for a wheel and its twin.

Reads ``data/drawbar_scaling.nc`` (made by :mod:`replication.runs.drawbar_rft`); runs nothing.
"""

from __future__ import annotations

import numpy as np

from replication.context import RunContext, Section
from replication.datasets import read_dataset
from replication.dem.variants import STUDIES
from replication.figures import subplots
from replication.runs.drawbar_rft import OUTPUT

TOLERANCE = 0.005  # the 0.5 % agreement between twin and base curves


def plot(ctx: RunContext) -> Section:
    """Draw ``figures/drawbar_scaling.png`` and report the twin's agreement."""
    ds = read_dataset(ctx.data_dir / OUTPUT)
    pull = ds["pull"].values
    fig, axes = subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
    for ax, name, label in ((axes[0], "P_tilde_mean", r"$\langle\tilde P\rangle$"),
                            (axes[1], "V_tilde_mean", r"$\langle\tilde V\rangle$")):
        base, twin = ds[name].sel(size="base").values, ds[name].sel(size="twin").values
        ax.plot(pull, base, "-o", color="tab:red", label="base (Pair B small, lab)")
        ax.plot(pull, twin, "s", mfc="none", color="tab:blue", ms=9,
                label="twin (q, r, s) = (1/6, 2, 3)")
        ax.set_xlabel(r"$F_d / (M g)$")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Drawbar-pull scaling, Eq. (9), RFT", fontsize=10)
    out = ctx.fig_dir / "drawbar_scaling.png"
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)

    worst_p = float(np.abs(ds["P_tilde_rel_diff"]).max())
    worst_v = float(np.abs(ds["V_tilde_rel_diff"]).max())
    verdict = "within" if max(worst_p, worst_v) <= TOLERANCE else "OUTSIDE"
    lines = [
        f"Base: {ds.attrs['base_test']}; twin (q, r, s) = ({ds.attrs['twin_q']:.4g}, "
        f"{ds.attrs['twin_r']:.4g}, {ds.attrs['twin_s']:.4g}) with F_d' = s q F_d and xi' = q xi. "
        f"Stall pull of the base wheel: F_d/(M g) = {ds.attrs['stall_pull']:.3f} (bisection; past "
        "it the rate-independent medium cannot hold the wheel); the sweep stops at 95 % of it.",
        "",
        f"Largest |twin/base - 1| over the sweep: <P~> {worst_p:.2e}, <V~> {worst_v:.2e} "
        f"({verdict} the 0.5 % target). RFT validity warnings: {ds.attrs['validity_warnings']}.",
        "",
        "| F_d/(M g) | <P~> base | <P~> twin | <V~> base | <V~> twin |",
        "|---|---|---|---|---|",
    ]
    for k, f in enumerate(pull):
        p = ds["P_tilde_mean"].isel(pull=k).values
        v = ds["V_tilde_mean"].isel(pull=k).values
        lines.append(f"| {f:.3f} | {p[0]:.5f} | {p[1]:.5f} | {v[0]:.5f} | {v[1]:.5f} |")
    lines += ["", "The RFT model is exactly invariant under the scaling, so this checks that the "
              "implementation carries every unit of g, L, M, D, omega, xi and F_d consistently. "
              "The DEM half of this check (the trudging pair at F~ = "
              + " and ".join(f"{r:g}" for r in STUDIES["drawbar"].values("quick", "trudging"))
              + ", `replication.runs.dem_pairs`) is the section \"drawbar-pull scaling in "
              "DEM\" below.",
              "", "Reproduce: `python -m replication figure drawbar`."]
    return Section("", "\n".join(lines), (out,))
