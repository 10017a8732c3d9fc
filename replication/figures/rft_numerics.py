"""The RFT scheme's numerics: convergence in step and element length, error against run time,
and a stability sweep over the dimensionless inputs.

Reads ``rft_convergence.nc`` and ``rft_stability.nc`` (made with Fig. 4's datasets by
:mod:`replication.runs.table1_rft`); draws nothing and runs nothing.  Reproduce:
``python -m replication figure 4``.
"""
from __future__ import annotations

import numpy as np

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.report.markdown import table

FILES = ("rft_convergence.nc", "rft_stability.nc")


def datasets(ctx) -> list:
    """The datasets this section reads, as Fig. 4's step made them (nothing is produced here)."""
    return [ctx.data_dir / f for f in FILES if (ctx.data_dir / f).is_file()]


def convergence_markdown(conv) -> list[str]:
    """The convergence table and the error-against-run-time table of ``rft_convergence.nc``."""
    rows = []
    for name, label in (("delta_dt", "step halved"), ("delta_elements", "element length halved")):
        d = conv[name].max("run")
        rows.append((label, f"{100 * float(d.sel(quantity='P_tilde')):.3f} %",
                     f"{100 * float(d.sel(quantity='V_tilde')):.3f} %"))
    lines = ["Convergence at the default settings (every run: largest |relative change| of "
             "its mean):", ""] + table(("change", "<P~>", "<V~>"), rows)
    lines += ["", f"Error against a refined reference (steps x{conv.attrs['reference_step_factor']:g}, "
              f"{conv.attrs['reference_elements_per_L']} elements per L; "
              f"{conv.attrs.get('reference_cpu_time_s', float('nan')):.1f} s CPU) over "
              f"{conv.attrs['n_runs']} runs; CPU and wall time of the whole batch on one core "
              "(the machine is shared, so wall time varies with its load):", ""]
    rows = []
    for k in conv["setting"].values:
        s = conv.sel(setting=k)
        cpu = float(s["cpu_time"]) if "cpu_time" in s else float("nan")
        rows.append((f"{int(s['steps_per_period_lug'])}, {int(s['steps_per_period_cylinder'])}",
                     int(s["elements_per_L"]), f"{cpu:.2f}", f"{float(s['wall_time']):.2f}",
                     f"{100 * float(s['error_vs_reference'].sel(quantity='P_tilde')):.3f} %",
                     f"{100 * float(s['error_vs_reference'].sel(quantity='V_tilde')):.3f} %"))
    lines += table(("steps/period (lug, cylinder)", "elements per L", "CPU time [s]",
                    "wall time [s]", "max error <P~>", "max error <V~>"), rows)
    return lines + [""]


def stability_markdown(st) -> list[str]:
    """What the stability sweep of ``rft_stability.nc`` found, as a list."""
    rho = ", ".join(f"{v:g}" for v in st["rho_tilde"].values)
    gt = ", ".join(f"{v:g}" for v in st["g_tilde"].values)
    n = st["finite"].size
    ok_energy = bool((st["mechanical_energy_gain"] <= st["motor_work"]
                      + 1e-3 * abs(st["motor_work"])).all())
    airborne = float(st["airborne_fraction"].max()) if "airborne_fraction" in st else float("nan")
    lines = [f"Stability sweep (dataset `data/rft_stability.nc`): lug and cylinder, "
             f"rho~ = xi D L^2/(M g) in {{{rho}}} x g~ = g/(L omega^2) in {{{gt}}} ({n} runs).", "",
             f"- finite results: {int(st['finite'].sum())} of {n}; Newton failures left: "
             f"{int(st['newton_failures'].sum())}; runs whose step was halved after a failed "
             f"solve: {int((st['step_refinements'] > 0).sum())}",
             f"- sand dissipation > 0 in every run: {bool((st['sand_dissipation'] > 0).all())}; "
             f"mechanical energy gained never exceeds the motor's work: {ok_energy}; largest "
             f"energy-identity residual (trapezoidal quadrature of the stored steps): "
             f"{100 * float(st['energy_balance_error'].max()):.2f} %",
             f"- largest fraction of the averaging window spent off the sand: {airborne:.3f}",
             "- flagged (valid = 0, RFTValidityWarning 'hub sank below the free surface'):"]
    for sh in st["shape"].values:
        bad = st["valid"].sel(shape=sh).values == 0
        rhos = sorted({float(st["rho_tilde"].values[i]) for i, j in zip(*np.nonzero(bad),
                                                                           strict=True)})
        lines.append(f"  - {sh}: rho~ in {rhos or 'none'}")
    return lines + [""]


def plot(ctx) -> Section:
    """The section: the convergence tables, then the stability sweep."""
    lines = []
    try:
        lines += ["Dataset `data/rft_convergence.nc`.", ""]
        lines += convergence_markdown(read_dataset(ctx.data_dir / "rft_convergence.nc"))
    except DatasetError as exc:
        lines += [f"Convergence study not available: {exc}", ""]
    try:
        lines += stability_markdown(read_dataset(ctx.data_dir / "rft_stability.nc"))
    except DatasetError as exc:
        lines += [f"Stability sweep not available: {exc}", ""]
    return Section("", "\n".join(lines))
