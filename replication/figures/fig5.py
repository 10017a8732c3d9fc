"""Fig. 5 in the RFT model: P_tilde against t_tilde over one 90 degree cycle, Pair C.

Reads ``fig5_pairC_cycles.nc`` (made by :mod:`replication.runs.pairc_cycles`); never runs an
engine. Two experiment pairs, one solid and one dotted as in the paper; big and small wheels in
two colours. Writes ``fig5.png``; the table is
:func:`replication.report.rft_tables.pairc_table`.

Reproduce: ``python -m replication figure 5`` (``nox -s fig5``).
"""

from __future__ import annotations

from replication.context import Section
from replication.datasets import read_dataset
from replication.figures import subplots
from replication.report.rft_tables import pairc_table

COMMAND = "python -m replication figure 5"
STYLES = ("-", ":")
COLOURS = {"big": "tab:blue", "small": "tab:red"}
WIDTHS = {"big": 3.5, "small": 1.3}  # the big curve drawn wide underneath, so both show


def plot(ctx) -> Section:
    """Draw ``fig5.png`` from the dataset and return the report section."""
    ds = read_dataset(ctx.data_dir / "fig5_pairC_cycles.nc")
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / "fig5.png"
    fig, ax = subplots(figsize=(6.5, 4.2), constrained_layout=True)
    for k, pair in enumerate(ds["experiment_pair"].values):
        for size in ("big", "small"):
            s = ds.sel(experiment_pair=pair, size=size)
            ax.plot(s["t_tilde"], s["P_tilde"], STYLES[k], color=COLOURS[size],
                    lw=WIDTHS[size], alpha=0.6 if size == "big" else 1.0,
                    label=f"{pair}, {size}")
    ax.set_xlabel(r"$\tilde t = t\sqrt{g/L}$ (from the start of the cycle)")
    ax.set_ylabel(r"$\tilde P = P / (M g \sqrt{g L})$")
    ratios = ", ".join(f"{float(r):.3f}" for r in ds["power_ratio"].values)
    ax.set_title(f"Pair C, one 90 deg cycle; <P_b>/<P_s> = {ratios}")
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=130)
    lines = ["Dataset `data/fig5_pairC_cycles.nc`.", "", *pairc_table(ds)]
    return Section("", "\n".join(lines), (path,))
