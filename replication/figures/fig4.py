"""Fig. 4 in the RFT model: <P_tilde_b> against <P_tilde_s> and <V_tilde_b> against <V_tilde_s>.

Reads ``fig4_table1_rft.nc``, ``rft_xi_sensitivity.nc`` and ``rft_convergence.nc`` (made by
:mod:`replication.runs.table1_rft`); never runs an engine. Draws ``fig4.png``: one column per
pair (A, B, C), power on top and velocity below, the three mass pairs as colours and the four
speed pairs as points, the line y = x and the least-squares slope through the origin.

Reproduce: ``python -m replication figure 4`` (``nox -s fig4``).
"""

from __future__ import annotations

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.figures import subplots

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


def _slope_table(slope, header):
    lines = ["| pair | slope <P~_b> vs <P~_s> | slope <V~_b> vs <V~_s> |", "|---|---|---|"]
    for pair in slope["pair"].values:
        p = float(slope.sel(pair=pair, quantity="P_tilde"))
        v = float(slope.sel(pair=pair, quantity="V_tilde"))
        lines.append(f"| {pair} | {p:.5f} (slope - 1 = {p - 1:+.1e}) | {v:.5f} "
                     f"(slope - 1 = {v - 1:+.1e}) |")
    return [header, ""] + lines + [""]


def convergence_markdown(conv):
    lines = ["Convergence at the default settings (every run: largest |relative change| of "
             "its mean):", "",
             "| change | <P~> | <V~> |", "|---|---|---|"]
    for name, label in (("delta_dt", "step halved"), ("delta_elements", "element length halved")):
        d = conv[name].max("run")
        lines.append(f"| {label} | {100 * float(d.sel(quantity='P_tilde')):.3f} % | "
                     f"{100 * float(d.sel(quantity='V_tilde')):.3f} % |")
    lines += ["", f"Error against a refined reference (steps x{conv.attrs['reference_step_factor']:g}, "
              f"{conv.attrs['reference_elements_per_L']} elements per L; "
              f"{conv.attrs.get('reference_cpu_time_s', float('nan')):.1f} s CPU) over "
              f"{conv.attrs['n_runs']} runs; CPU and wall time of the whole batch on one core "
              "(the machine is shared, so wall time varies with its load):", "",
              "| steps/period (lug, cylinder) | elements per L | CPU time [s] | wall time [s] "
              "| max error <P~> | max error <V~> |", "|---|---|---|---|---|---|"]
    for k in conv["setting"].values:
        s = conv.sel(setting=k)
        cpu = float(s["cpu_time"]) if "cpu_time" in s else float("nan")
        lines.append(f"| {int(s['steps_per_period_lug'])}, {int(s['steps_per_period_cylinder'])} "
                     f"| {int(s['elements_per_L'])} | {cpu:.2f} | {float(s['wall_time']):.2f} | "
                     f"{100 * float(s['error_vs_reference'].sel(quantity='P_tilde')):.3f} % | "
                     f"{100 * float(s['error_vs_reference'].sel(quantity='V_tilde')):.3f} % |")
    return lines + [""]


def _stability_markdown(st):
    rho = ", ".join(f"{v:g}" for v in st["rho_tilde"].values)
    gt = ", ".join(f"{v:g}" for v in st["g_tilde"].values)
    n = st["finite"].size
    ok_energy = bool((st["mechanical_energy_gain"] <= st["motor_work"]
                      + 1e-3 * abs(st["motor_work"])).all())
    lines = [f"Stability sweep (dataset `data/rft_stability.nc`, `{COMMAND}`): lug and cylinder, "
             f"rho~ = xi D L^2/(M g) in {{{rho}}} x g~ = g/(L omega^2) in {{{gt}}} ({n} runs).", "",
             f"- finite results: {int(st['finite'].sum())} of {n}; Newton failures left: "
             f"{int(st['newton_failures'].sum())}; runs whose step was halved after a failed "
             f"solve: {int((st['step_refinements'] > 0).sum())}",
             f"- sand dissipation > 0 in every run: {bool((st['sand_dissipation'] > 0).all())}; "
             f"mechanical energy gained never exceeds the motor's work: {ok_energy}; largest "
             f"energy-identity residual (trapezoidal quadrature of the stored steps): "
             f"{100 * float(st['energy_balance_error'].max()):.2f} %",
             f"- largest fraction of the averaging window spent off the sand (skipping): "
             f"{float(st['airborne_fraction'].max()) if 'airborne_fraction' in st else float('nan'):.3f}"
             " (rate-independent RFT forces lift neither wheel off the bed here, down to "
             "g~ = 0.1; the fast runs stay in contact and are integrated with the bobbing "
             "resolved)",
             "- flagged (valid = 0, RFTValidityWarning 'hub sank below the free surface'):"]
    for sh in st["shape"].values:
        bad = st["valid"].sel(shape=sh).values == 0
        rhos = sorted({float(st["rho_tilde"].values[i]) for i, j in zip(*np.nonzero(bad),
                                                                           strict=True)})
        lines.append(f"  - {sh}: rho~ in {rhos or 'none'}")
    return lines + [""]


def plot(ctx) -> Section:
    """Draw ``fig4.png`` from the datasets and return the report section."""
    ds = read_dataset(ctx.data_dir / "fig4_table1_rft.nc")
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / "fig4.png"
    _draw(ds, path)
    P = ds["P_tilde_mean"].values
    V = ds["V_tilde_mean"].values
    lines = [
        "RFT model (Li et al. 2013 generic coefficients, xi = "
        f"{float(ds.attrs['xi']):.3g} N/m^3) for all 72 Table I runs, big against small wheel; "
        "slopes are least squares through the origin. The paper's claim: all six within 3 % "
        f"of 1. Reproduce: `{COMMAND}` (dataset `data/fig4_table1_rft.nc`).", "",
        f"Means span <P~> {P.min():.4f} to {P.max():.4f} and <V~> {V.min():.4f} to {V.max():.4f}; "
        f"largest drift of a mean between the halves of its averaging window: "
        f"{100 * float(np.nanmax(ds['P_tilde_drift'].values)):.3f} % (P), "
        f"{100 * float(np.nanmax(ds['V_tilde_drift'].values)):.3f} % (V). Transient: lug runs "
        f"average quarter turns 7-12 of 12, cylinder runs turns 2-3 of 3.", "",
    ]
    lines += _slope_table(ds["slope"], "Table I inputs as printed:")
    lines += _slope_table(ds["slope_exact"], "Big inputs recomputed to be exactly scaled from "
                          "the small ones (M_b = s M_s, omega_b = r^-1/2 omega_s with "
                          "s = D_b r^2 / D_s); isolates the table's rounding:")
    try:
        xi = read_dataset(ctx.data_dir / "rft_xi_sensitivity.nc")
        lines += [f"Dependence on xi (dataset `data/rft_xi_sensitivity.nc`, `{COMMAND}`):", "",
                  "| xi [N/m^3] | A: P | A: V | B: P | B: V | C: P | C: V |",
                  "|---|---|---|---|---|---|---|"]
        for f in xi["xi_factor"].values:
            s = xi["slope"].sel(xi_factor=f)
            cells = " | ".join(f"{float(s.sel(pair=p, quantity=q)):.4f}"
                               for p in s["pair"].values for q in ("P_tilde", "V_tilde"))
            lines.append(f"| {float(xi['xi'].sel(xi_factor=f)):.3g} | {cells} |")
        lines.append("")
    except DatasetError as exc:
        lines += [f"xi study not available: {exc}", ""]
    try:
        conv = read_dataset(ctx.data_dir / "rft_convergence.nc")
        lines += [f"Numerics (dataset `data/rft_convergence.nc`, `{COMMAND}`). Scheme: BDF2 with "
                  "Newton's method on the hub velocity (analytic Jacobian, line search); "
                  "direction and leading-edge rule smoothed over v_reg = 1e-3 omega L.", ""]
        lines += convergence_markdown(conv)
    except DatasetError as exc:
        lines += [f"Convergence study not available: {exc}", ""]
    try:
        st = read_dataset(ctx.data_dir / "rft_stability.nc")
        lines += _stability_markdown(st)
    except DatasetError as exc:
        lines += [f"Stability sweep not available: {exc}", ""]
    cpu = float(ds.attrs.get("batch_cpu_time_s", float("nan")))
    lines += [f"Wall time of the 72-run batch: {float(ds.attrs['batch_wall_time_s']):.2f} s "
              f"({cpu:.2f} s CPU; one core of a shared machine, so wall times vary with its "
              "load; `nox -s bench` compares the batch with the per-run loop it replaces)."]
    return Section("Fig. 4: Table I pairs, big against small (RFT)", "\n".join(lines), (path,))
