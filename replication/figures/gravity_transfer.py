"""Low-gravity prediction from Earth: errors of the reduced-weight test and of the paper's scaling.

Reads ``data/gravity_transfer_rft.nc`` (made by :mod:`replication.runs.gravity_transfer`).
"""

from __future__ import annotations

import numpy as np

from replication.context import RunContext, Section
from replication.datasets import read_dataset
from replication.figures import subplots
from replication.runs.gravity_transfer import OUTPUT

QUANTITIES = (("sinkage", "sinkage"), ("P", r"$\langle P\rangle$"), ("V", r"$\langle V\rangle$"))
METHOD_STYLE = {"reduced_weight": ("tab:orange", "reduced weight (same wheel, M g matched)"),
                "scaled_twin": ("tab:green", "paper's scaling (Earth twin)")}


def plot(ctx: RunContext) -> Section:
    """Draw ``figures/gravity_transfer.png`` and tabulate every prediction error."""
    ds = read_dataset(ctx.data_dir / OUTPUT)
    cases = [(w, g) for w in ds["wheel"].values for g in ds["gravity"].values]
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

    lines = [
        f"Target: a Table I wheel in Mars or Moon gravity, its grains weakened accordingly "
        f"(Eq. 7, xi proportional to g). Earth tests at g = {ds.attrs['earth_gravity']} m/s^2: "
        "the reduced-weight test (the same wheel and speed, mass cut so M g matches the target's) "
        "and the paper's twin (the same wheel and mass, omega' = q^1/2 omega, outputs scaled back "
        "by q^3/2 and q^1/2). RFT model throughout.",
        "",
        "| wheel | gravity | method | sinkage error | <P> error | <V> error | target / prediction - 1 (sinkage) | valid |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for w, g in cases:
        for method in METHOD_STYLE:
            sel = {"wheel": w, "gravity": g, "method": method}
            lines.append(
                f"| {w} | {g} | {method} | {100 * float(ds['sinkage_error'].sel(sel)):+.1f} % | "
                f"{100 * float(ds['P_error'].sel(sel)):+.1f} % | "
                f"{100 * float(ds['V_error'].sel(sel)):+.1f} % | "
                f"{100 * float(ds['sinkage_underestimate'].sel(sel)):+.0f} % | "
                f"{int(ds['valid'].sel(wheel=w, gravity=g).min())} |")
    worst_twin = max(float(np.abs(ds[f"{n}_error"].sel({"method": "scaled_twin"})).max())
                     for n, _ in QUANTITIES)
    lines += [
        "",
        f"The paper's scaling reproduces every target to {worst_twin:.1e} (RFT obeys it exactly); "
        "the reduced-weight test underestimates sinkage in every case, because the target's "
        "weaker grains are missing from it. `valid` is 0 where the target's hub sank below the "
        "surface, outside what a flat-surface RFT describes; those numbers are indicative only.",
        "",
        "Reproduce: `python -m replication figure gravity`.",
    ]
    return Section("",
                   "\n".join(lines), (out,))
