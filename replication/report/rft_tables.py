"""The report tables and facts of the RFT model's sections: Fig. 4 (Table I), Fig. 5 (Pair C),
the scheme's numerics, Eq. 9 (drawbar pull) and Eq. 8 (Earth tests of low-gravity wheels).

Each function takes a dataset already read (``fig4_table1_rft.nc``, ``rft_xi_sensitivity.nc``,
``fig5_pairC_cycles.nc``, ``rft_convergence.nc``, ``rft_stability.nc``, ``drawbar_scaling.nc``,
``gravity_transfer_rft.nc``) and returns Markdown lines; the reductions here are extrema, counts
and lookups over those datasets.  What the sections measure: ``docs/reading_the_report.md``.
"""
from __future__ import annotations

import numpy as np

from .markdown import table

#: [-] the issue's agreement between the drawbar twin's curves and the base wheel's
DRAWBAR_TOLERANCE = 0.005
#: The two Earth predictions of a low-gravity target (``gravity_transfer_rft.nc``'s methods).
GRAVITY_METHODS = ("reduced_weight", "scaled_twin")
#: The prediction errors of ``gravity_transfer_rft.nc``, by variable prefix.
GRAVITY_ERRORS = ("sinkage", "P", "V")


def drawbar_lines(ds) -> list[str]:
    """Eq. 9 in RFT: the base and twin wheels, their largest difference over the sweep of
    pulls and the table of both wheels' steady means."""
    worst_p = float(np.abs(ds["P_tilde_rel_diff"]).max())
    worst_v = float(np.abs(ds["V_tilde_rel_diff"]).max())
    verdict = "within" if max(worst_p, worst_v) <= DRAWBAR_TOLERANCE else "OUTSIDE"
    rows = []
    for k, f in enumerate(ds["pull"].values):
        p = ds["P_tilde_mean"].isel(pull=k).values
        v = ds["V_tilde_mean"].isel(pull=k).values
        rows.append((f"{f:.3f}", f"{p[0]:.5f}", f"{p[1]:.5f}", f"{v[0]:.5f}", f"{v[1]:.5f}"))
    return [
        f"Base: {ds.attrs['base_test']}; twin (q, r, s) = ({ds.attrs['twin_q']:.4g}, "
        f"{ds.attrs['twin_r']:.4g}, {ds.attrs['twin_s']:.4g}) with F_d' = s q F_d and xi' = q xi. "
        f"Stall pull of the base wheel: F_d/(M g) = {ds.attrs['stall_pull']:.3f} (bisection); "
        "the sweep stops at 95 % of it.", "",
        f"Largest |twin/base - 1| over the sweep: <P~> {worst_p:.2e}, <V~> {worst_v:.2e} "
        f"({verdict} the {100 * DRAWBAR_TOLERANCE:g} % target). RFT validity warnings: "
        f"{ds.attrs['validity_warnings']}.", "",
        *table(("F_d/(M g)", "<P~> base", "<P~> twin", "<V~> base", "<V~> twin"), rows)]


def gravity_cases(ds) -> list[tuple[str, str]]:
    """``[(wheel, gravity)]``: every target of ``gravity_transfer_rft.nc``."""
    return [(w, g) for w in ds["wheel"].values for g in ds["gravity"].values]


def gravity_lines(ds) -> list[str]:
    """Eq. 8: every Earth prediction's errors against its low-gravity target, and the largest
    error of the paper's scaling."""
    rows = []
    for w, g in gravity_cases(ds):
        for method in GRAVITY_METHODS:
            sel = {"wheel": w, "gravity": g, "method": method}
            rows.append((w, g, method,
                         *(f"{100 * float(ds[f'{n}_error'].sel(sel)):+.1f} %"
                           for n in GRAVITY_ERRORS),
                         f"{100 * float(ds['sinkage_underestimate'].sel(sel)):+.0f} %",
                         int(ds["valid"].sel(wheel=w, gravity=g).min())))
    worst_twin = max(float(np.abs(ds[f"{n}_error"].sel({"method": "scaled_twin"})).max())
                     for n in GRAVITY_ERRORS)
    return table(("wheel", "gravity", "method", "sinkage error", "<P> error", "<V> error",
                  "target / prediction - 1 (sinkage)", "valid"), rows) + [
        "", f"The paper's scaling reproduces every target to {worst_twin:.1e}."]


def _slope_table(slope, header: str) -> list[str]:
    cells = []
    for pair in slope["pair"].values:
        p = float(slope.sel(pair=pair, quantity="P_tilde"))
        v = float(slope.sel(pair=pair, quantity="V_tilde"))
        cells.append((pair, f"{p:.5f} (slope - 1 = {p - 1:+.1e})",
                      f"{v:.5f} (slope - 1 = {v - 1:+.1e})"))
    return [header, ""] + table(("pair", "slope <P~_b> vs <P~_s>", "slope <V~_b> vs <V~_s>"),
                                cells) + [""]


def table1_lines(ds) -> list[str]:
    """Fig. 4: the span and drift of the 72 runs' steady means, and the slopes of big against
    small per pair, from Table I as printed and from exactly scaled inputs."""
    P, V = ds["P_tilde_mean"].values, ds["V_tilde_mean"].values
    lines = [f"Means span <P~> {P.min():.4f} to {P.max():.4f} and <V~> {V.min():.4f} to "
             f"{V.max():.4f}; largest drift of a mean between the halves of its averaging window: "
             f"{100 * float(np.nanmax(ds['P_tilde_drift'].values)):.3f} % (P), "
             f"{100 * float(np.nanmax(ds['V_tilde_drift'].values)):.3f} % (V). Transient: lug runs "
             "average quarter turns 7-12 of 12, cylinder runs turns 2-3 of 3.", ""]
    lines += _slope_table(ds["slope"], "Table I inputs as printed:")
    return lines + _slope_table(ds["slope_exact"], "Big inputs recomputed to be exactly scaled "
                                "from the small ones (M_b = s M_s, omega_b = r^-1/2 omega_s with "
                                "s = D_b r^2 / D_s); isolates the table's rounding:")


def xi_sensitivity_table(xi) -> list[str]:
    """Fig. 4's slopes at each xi of ``rft_xi_sensitivity.nc``."""
    rows = []
    for f in xi["xi_factor"].values:
        s = xi["slope"].sel(xi_factor=f)
        rows.append([f"{float(xi['xi'].sel(xi_factor=f)):.3g}"]
                    + [f"{float(s.sel(pair=p, quantity=q)):.4f}"
                       for p in s["pair"].values for q in ("P_tilde", "V_tilde")])
    return table(["xi [N/m^3]"] + [f"{p}: {q}" for p in xi["pair"].values for q in "PV"], rows)


def batch_time_line(ds) -> str:
    """The wall and CPU time of Fig. 4's batch of runs, as the dataset records them."""
    cpu = float(ds.attrs.get("batch_cpu_time_s", float("nan")))
    return (f"Wall time of the 72-run batch: {float(ds.attrs['batch_wall_time_s']):.2f} s "
            f"({cpu:.2f} s CPU; one core of a shared machine, so wall times vary with its "
            "load; `nox -s bench` compares the batch with the per-run loop it replaces).")


def pairc_table(ds) -> list[str]:
    """Fig. 5: the dimensional powers of each Pair C experiment pair, their ratio from the
    model and from the inputs, and the model's against the paper's ratio."""
    paper = float(ds.attrs["paper_power_ratio"])
    rows = []
    for pair in ds["experiment_pair"].values:
        s = ds.sel(experiment_pair=pair)
        ratio = float(s["power_ratio"])
        rows.append((pair, f"{float(s['P_mean'].sel(size='big')):.4f}",
                     f"{float(s['P_mean'].sel(size='small')):.4f}", f"{ratio:.4f}",
                     f"{float(s['power_ratio_scaling']):.4f}", f"{100 * (ratio / paper - 1):+.2f} %"))
    return table(("experiment pair", "<P_b> [W]", "<P_s> [W]", "<P_b>/<P_s> (model)",
                  "s r^1/2 (inputs)", f"against the paper's {paper}"), rows)


def convergence_lines(conv) -> list[str]:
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


#: [-] relative slack of the stability sweep's energy check (mechanical energy gained against
#: the motor's work)
ENERGY_SLACK = 1e-3


def stability_summary(st) -> dict:
    """What the sweep of ``rft_stability.nc`` found: ``runs``, ``finite``, ``newton_failures``,
    ``refined`` (runs whose step was halved), ``dissipative`` (sand dissipation > 0 in every
    run), ``energy_ok`` (mechanical energy gained never beyond the motor's work, to
    :data:`ENERGY_SLACK`), ``balance`` (largest energy-identity residual [-]), ``airborne``
    (largest fraction of the averaging window off the sand, NaN if not recorded) and
    ``flagged`` ({shape: sorted rho~ of its runs with valid = 0})."""
    flagged = {}
    for sh in st["shape"].values:
        bad = st["valid"].sel(shape=sh).values == 0
        flagged[str(sh)] = sorted({float(st["rho_tilde"].values[i])
                                   for i, j in zip(*np.nonzero(bad), strict=True)})
    return {"runs": st["finite"].size, "finite": int(st["finite"].sum()),
            "newton_failures": int(st["newton_failures"].sum()),
            "refined": int((st["step_refinements"] > 0).sum()),
            "dissipative": bool((st["sand_dissipation"] > 0).all()),
            "energy_ok": bool((st["mechanical_energy_gain"] <= st["motor_work"]
                               + ENERGY_SLACK * abs(st["motor_work"])).all()),
            "balance": float(st["energy_balance_error"].max()),
            "airborne": (float(st["airborne_fraction"].max()) if "airborne_fraction" in st
                         else float("nan")),
            "flagged": flagged}


def stability_lines(st) -> list[str]:
    """What the stability sweep of ``rft_stability.nc`` found, as a list."""
    rho = ", ".join(f"{v:g}" for v in st["rho_tilde"].values)
    gt = ", ".join(f"{v:g}" for v in st["g_tilde"].values)
    s = stability_summary(st)
    n = s["runs"]
    lines = [f"Stability sweep (dataset `data/rft_stability.nc`): lug and cylinder, "
             f"rho~ = xi D L^2/(M g) in {{{rho}}} x g~ = g/(L omega^2) in {{{gt}}} ({n} runs).", "",
             f"- finite results: {s['finite']} of {n}; Newton failures left: "
             f"{s['newton_failures']}; runs whose step was halved after a failed "
             f"solve: {s['refined']}",
             f"- sand dissipation > 0 in every run: {s['dissipative']}; "
             f"mechanical energy gained never exceeds the motor's work: {s['energy_ok']}; largest "
             f"energy-identity residual (trapezoidal quadrature of the stored steps): "
             f"{100 * s['balance']:.2f} %",
             f"- largest fraction of the averaging window spent off the sand: {s['airborne']:.3f}",
             "- flagged (valid = 0, RFTValidityWarning 'hub sank below the free surface'):"]
    lines += [f"  - {sh}: rho~ in {rhos or 'none'}" for sh, rhos in s["flagged"].items()]
    return lines + [""]
