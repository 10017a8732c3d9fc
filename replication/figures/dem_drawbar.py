"""DEM drawbar-pull scaling (Eq. 9): the trudging pair at several F_d / (M g).

Reads ``data/dem_trudging_<tier>.nc`` (F~ = 0, Fig. 7) and ``dem_trudging_pull<F~>_<tier>.nc``
(made by :mod:`replication.runs.dem_drawbar`); runs nothing.  Columns: one pull each; rows:
P~ and V~ against t~, small red, big blue, the steady window shaded; right: the steady means
against F~, where the paper's scaling puts small and big on one point at every pull.
"""
from __future__ import annotations

from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import tiers
from replication.dem.agreement import agreement, slope_through_origin
from replication.dem.knobs import dataset_path
from replication.dem.variants import STUDIES
from replication.figures.dem_pair_figure import COLOURS

TITLE = "Beyond the paper: drawbar-pull scaling in DEM (Eq. 9)"
STUDY = STUDIES["drawbar"]


def _datasets(ctx) -> tuple[dict, list[str]]:
    """({F~: dataset}, [what is missing])."""
    out, missing = {}, []
    (mode,) = STUDY.modes(ctx.tier) or ("trudging",)
    for r in (0.0, *STUDY.values(ctx.tier, mode)):
        path = dataset_path(ctx.data_dir, mode, ctx.tier, drawbar_ratio=r)
        try:
            out[r] = read_dataset(path)
        except DatasetError as err:
            missing.append(f"F~ = {r:g}: {err}")
    return out, missing


def draw(sets: dict, path) -> dict:
    """Draw the figure; return ``{F~: agreement}``."""
    pulls = sorted(sets)
    fig = Figure(figsize=(3.2 * len(pulls) + 3.6, 6.0), constrained_layout=True)
    gs = fig.add_gridspec(2, len(pulls) + 1)
    agr = {r: agreement(sets[r]) for r in pulls}
    for col, r in enumerate(pulls):
        ds = sets[r]
        for row, (name, label) in enumerate((("P_tilde", r"$\tilde P$"),
                                             ("V_tilde", r"$\tilde V$"))):
            ax = fig.add_subplot(gs[row, col])
            for size in ("small", "big"):
                ax.plot(ds["t_tilde"].sel(size=size).values, ds[name].sel(size=size).values,
                        color=COLOURS[size], lw=0.7, label=size)
            ax.axvspan(*agr[r]["window"], color="0.9", zorder=0)
            ax.set_xlabel(r"$\tilde t$")
            if col == 0:
                ax.set_ylabel(label)
            ax.set_title(f"F~ = {r:g}: big/small of means {agr[r][name]['ratio']:.3f}", fontsize=9)
            if row == 0 and col == 0:
                ax.legend(fontsize=8)
    for row, (name, label) in enumerate((("P_tilde", r"$\langle\tilde P\rangle$"),
                                         ("V_tilde", r"$\langle\tilde V\rangle$"))):
        ax = fig.add_subplot(gs[row, len(pulls)])
        ax.plot(pulls, [agr[r][name]["small"] for r in pulls], "-o", color=COLOURS["small"],
                label="small")
        ax.plot(pulls, [agr[r][name]["big"] for r in pulls], "s", mfc="none", ms=9,
                color=COLOURS["big"], label="big")
        ax.set_xlabel(r"$F_d / (M g)$")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        if row == 0:
            ax.legend(fontsize=8)
    tier = sets[pulls[0]].attrs.get("tier", "?")
    fig.suptitle(f"Trudging pair pulled back by F_d = F~ M g, DEM (YADE), tier {tier}",
                 fontsize=10)
    fig.savefig(path, dpi=130)
    return agr


def plot(ctx) -> Section:
    """Draw ``figures/dem_drawbar.png`` and return its report section."""
    command = f"python -m replication figure drawbar_dem --tier {ctx.tier}"
    sets, missing = _datasets(ctx)
    pulled = [r for r in sets if r > 0]
    if not pulled:
        return Section(TITLE, "Not available: " + "; ".join(missing)
                       + f". Produce them with `{command}`.", ())
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / "dem_drawbar.png"
    agr = draw(sets, path)
    base, mode = {}, "trudging"
    f = tiers.run_specs(ctx.tables, mode, ctx.tier)["small"].bed.contact.stiffness_factor
    pair = "the trudging pair of Fig. 7"
    tag = dataset_path("", mode, ctx.tier, drawbar_ratio=1.0).name.replace(
        "pull1", "pull<F~>")
    md = [
        f"{pair[0].upper()}{pair[1:]} with a constant backward pull F_d = F~ M g on the hub, the "
        f"same F~ in both tests (Eq. 9: F_d' = s q F_d), everything else as in "
        f"{'that pair' if base else 'Fig. 7'} "
        f"(`yade_scripts/drawbar_wheel.py`), tier `{ctx.tier}` (f = {f:g}); datasets "
        f"`{tag}`. Reproduce: `{command}`. Steady windows and "
        "measures as for Figs. 6-8 (`replication.dem.agreement`).", "",
    ]
    if missing:
        md += ["Missing: " + "; ".join(missing) + ".", ""]
    md += ["| F~ | <P~>_s | <P~>_b | P~ big/small | P~ smoothed RMS diff | <V~>_s | <V~>_b | "
           "V~ big/small | V~ smoothed RMS diff | run wall [min] (s / b) |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(sets):
        a, ds = agr[r], sets[r]
        P, V = a["P_tilde"], a["V_tilde"]
        wall = ds["run_wall_time"].values / 60
        md.append(f"| {r:g} | {P['small']:.4g} | {P['big']:.4g} | {P['ratio']:.4f} | "
                  f"{P['smoothed_rms_rel']:.3f} | {V['small']:.4g} | {V['big']:.4g} | "
                  f"{V['ratio']:.4f} | {V['smoothed_rms_rel']:.3f} | {wall[0]:.1f} / {wall[1]:.1f} |")
    slopes = []
    for name in ("P_tilde", "V_tilde"):
        s = [agr[r][name]["small"] for r in sorted(sets)]
        b = [agr[r][name]["big"] for r in sorted(sets)]
        slopes.append(f"{name} {slope_through_origin(s, b):.4f}")
    md += ["", "Across the pulls (least squares through the origin of <X~_b> against <X~_s>): "
           + "; ".join(slopes) + "."]
    return Section(TITLE, "\n".join(md), (path,))
