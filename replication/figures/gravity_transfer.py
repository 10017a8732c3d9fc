"""Low-gravity prediction from Earth: errors of the reduced-weight test and of the paper's scaling.

Reads ``data/gravity_transfer_rft.nc`` (made by :mod:`replication.runs.gravity_transfer`); the
table of every prediction's errors is :func:`replication.report.rft_tables.gravity_lines`.
"""

from __future__ import annotations

import numpy as np

from replication.context import RunContext, Section
from replication.datasets import read_dataset
from replication.figures import subplots
from replication.report.rft_tables import gravity_cases, gravity_lines
from replication.runs.gravity_transfer import OUTPUT

COMMAND = "python -m replication figure gravity"
DOCS = "docs/reading_the_report.md#eq-8-earth-tests-of-low-gravity-wheels"

QUANTITIES = (("sinkage", "sinkage"), ("P", r"$\langle P\rangle$"), ("V", r"$\langle V\rangle$"))
METHOD_STYLE = {"reduced_weight": ("tab:orange", "reduced weight (same wheel, M g matched)"),
                "scaled_twin": ("tab:green", "paper's scaling (Earth twin)")}


def plot(ctx: RunContext) -> Section:
    """Draw ``figures/gravity_transfer.png`` and tabulate every prediction error."""
    ds = read_dataset(ctx.data_dir / OUTPUT)
    cases = gravity_cases(ds)
    x = np.arange(len(cases))
    fig, axes = subplots(1, 3, figsize=(11, 3.8), constrained_layout=True, sharey=True)
    for ax, (name, label) in zip(axes, QUANTITIES, strict=True):
        for k, (method, (colour, text)) in enumerate(METHOD_STYLE.items()):
            err = [100 * float(ds[f"{name}_error"].sel({"wheel": w, "gravity": g, "method": method}))
                   for w, g in cases]
            ax.bar(x + (k - 0.5) * 0.38, err, 0.38, color=colour, label=text)
            ax.plot(x + (k - 0.5) * 0.38, err, "o", color=colour, ms=4)  # visible at zero too
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xticks(x, [f"{w.split(' (')[0]}\n{g}" for w, g in cases], fontsize=7)
        ax.set_title(f"{label}: prediction / target - 1", fontsize=9)
        ax.grid(axis="y", alpha=0.3)
    axes[0].set_ylabel("error [%]")
    axes[0].legend(fontsize=7)
    out = ctx.fig_dir / "gravity_transfer.png"
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=130)

    lines = [f"Earth tests at g = {ds.attrs['earth_gravity']} m/s^2 of targets whose grains are "
             "weakened by Eq. 7 (xi proportional to g), RFT model throughout. The two methods, the "
             f"errors and `valid`: {DOCS}.", "", *gravity_lines(ds), "",
             f"Reproduce: `{COMMAND}`."]
    return Section("", "\n".join(lines), (out,))
