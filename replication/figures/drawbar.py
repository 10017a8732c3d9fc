"""Drawbar-pull scaling (Eq. 9): <P~> and <V~> against F_d/(M g) for a wheel and its twin.

Reads ``data/drawbar_scaling.nc`` (made by :mod:`replication.runs.drawbar_rft`); runs nothing.
The section's facts and table are :func:`replication.report.rft_tables.drawbar_lines`.
"""

from __future__ import annotations

from replication.context import RunContext, Section
from replication.datasets import read_dataset
from replication.figures import subplots
from replication.report.rft_tables import drawbar_lines
from replication.runs.drawbar_rft import OUTPUT

COMMAND = "python -m replication figure drawbar"
DOCS = "docs/reading_the_report.md#eq-9-in-rft"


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

    lines = [*drawbar_lines(ds), "", f"What this checks, and its DEM half: {DOCS}.", "",
             f"Reproduce: `{COMMAND}`."]
    return Section("", "\n".join(lines), (out,))
