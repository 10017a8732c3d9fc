"""Fig. 4 in the RFT model: <P_tilde_b> against <P_tilde_s> and <V_tilde_b> against <V_tilde_s>.

Reads ``fig4_table1_rft.nc`` and ``rft_xi_sensitivity.nc`` (made by
:mod:`replication.runs.table1_rft`); never runs an engine.  The tables are
:mod:`replication.report.rft_tables`'; the scheme's convergence and stability tables are drawn
by :mod:`replication.figures.rft_numerics`. Draws ``fig4.png``: one column per
pair (A, B, C), power on top and velocity below, the three mass pairs as colours and the four
speed pairs as points, the line y = x and the least-squares slope through the origin.

Reproduce: ``python -m replication figure 4`` (``nox -s fig4``).
"""

from __future__ import annotations

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.figures import subplots
from replication.report.rft_tables import batch_time_line, table1_lines, xi_sensitivity_table

COMMAND = "python -m replication figure 4"
MASS_COLOURS = ("tab:blue", "tab:orange", "tab:green")
SPEED_MARKERS = ("o", "s", "^", "D")


def _draw(ds, path):
    fig, axes = subplots(2, 3, figsize=(11, 7), constrained_layout=True)
    for col, pair in enumerate(ds["pair"].values):
        sub = ds.sel(pair=pair)
        for row, (name, label) in enumerate((("P_tilde_mean", r"\tilde P"),
                                             ("V_tilde_mean", r"\tilde V"))):
            ax = axes[row, col]
            big = sub[name].sel(size="big").values
            small = sub[name].sel(size="small").values
            for i, colour in enumerate(MASS_COLOURS):
                for j, marker in enumerate(SPEED_MARKERS):
                    ax.plot(small[i, j], big[i, j], marker=marker, color=colour, ls="none",
                            label=(f"mass pair {i + 1}" if j == 0 else None))
            hi = 1.1 * max(big.max(), small.max())
            ax.plot([0, hi], [0, hi], "k-", lw=1, label="y = x")
            q = "P_tilde" if row == 0 else "V_tilde"
            slope = float(sub["slope"].sel(quantity=q))
            ax.text(0.05, 0.92, f"slope = {slope:.4f}", transform=ax.transAxes)
            ax.set_xlim(0, hi)
            ax.set_ylim(0, hi)
            ax.set_xlabel(rf"$\langle {label}_s\rangle$")
            ax.set_ylabel(rf"$\langle {label}_b\rangle$")
            ax.set_title(f"Pair {pair}")
            if row == 0 and col == 0:
                ax.legend(loc="lower right", fontsize=8, title="markers: speed pairs 1-4",
                          title_fontsize=7)
    fig.suptitle(f"Table I in the RFT model (xi = {float(ds.attrs['xi']):.3g} N/m^3)")
    fig.savefig(path, dpi=130)


def plot(ctx) -> Section:
    """Draw ``fig4.png`` from the datasets and return the report section."""
    ds = read_dataset(ctx.data_dir / "fig4_table1_rft.nc")
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / "fig4.png"
    _draw(ds, path)
    lines = [f"RFT model (Li et al. 2013 generic coefficients, xi = {float(ds.attrs['xi']):.3g} "
             "N/m^3); dataset `data/fig4_table1_rft.nc`.", "", *table1_lines(ds)]
    try:
        xi = read_dataset(ctx.data_dir / "rft_xi_sensitivity.nc")
        lines += ["Dependence on xi (dataset `data/rft_xi_sensitivity.nc`):", "",
                  *xi_sensitivity_table(xi), ""]
    except DatasetError as exc:
        lines += [f"xi study not available: {exc}", ""]
    lines.append(batch_time_line(ds))
    return Section("", "\n".join(lines), (path,))
