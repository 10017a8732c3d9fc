"""DEM drawbar-pull scaling (Eq. 9): the trudging pair at several F_d / (M g).

Reads ``data/dem_trudging_<tier>.nc`` (F~ = 0, Fig. 7) and ``dem_trudging_pull<F~>_<tier>.nc``
(made by :mod:`replication.runs.dem_pairs`, the study ``drawbar``); runs nothing.  Columns: one
pull each; rows: P~ and V~ against t~, small red, big blue, the steady window shaded; right: the
steady means against F~, where the paper's scaling puts small and big on one point at every
pull.
"""
from __future__ import annotations

from matplotlib.figure import Figure

from replication.context import Section
from replication.dem.knobs import dataset_path
from replication.dem.pair_summary import stored_runs
from replication.figures.dem_pair_figure import COLOURS
from replication.figures.dem_study import StudyFigure
from replication.report.dem_pair import DOCS as PAIR_DOCS
from replication.report.dem_tables import pulled_table


def _pulls(sets: dict, agr: dict) -> tuple[str, list, dict, dict]:
    """(mode, [F~ ascending], {F~: dataset}, {F~: agreement}) of the study's one mode."""
    ((mode, got),) = sets.items()
    by_pull = {v.get("drawbar_ratio"): v for v in got}
    pulls = sorted(by_pull)
    return (mode, pulls, {r: got[by_pull[r]] for r in pulls},
            {r: agr[mode][by_pull[r]] for r in pulls})


def draw(sets: dict, agr: dict, path, label, title: str) -> None:
    """Draw the figure (``StudyFigure.draw``): a column of P~ and V~ per pull, then the steady
    means against F~."""
    _, pulls, sets, agr = _pulls(sets, agr)
    fig = Figure(figsize=(3.2 * len(pulls) + 3.6, 6.0), constrained_layout=True)
    gs = fig.add_gridspec(2, len(pulls) + 1)
    for col, r in enumerate(pulls):
        ds = sets[r]
        for row, (name, ylabel) in enumerate((("P_tilde", r"$\tilde P$"),
                                              ("V_tilde", r"$\tilde V$"))):
            ax = fig.add_subplot(gs[row, col])
            for size in ("small", "big"):
                ax.plot(ds["t_tilde"].sel(size=size).values, ds[name].sel(size=size).values,
                        color=COLOURS[size], lw=0.7, label=size)
            ax.axvspan(*agr[r]["window"], color="0.9", zorder=0)
            ax.set_xlabel(r"$\tilde t$")
            if col == 0:
                ax.set_ylabel(ylabel)
            ax.set_title(f"F~ = {r:g}: big/small of means {agr[r][name]['ratio']:.3f}", fontsize=9)
            if row == 0 and col == 0:
                ax.legend(fontsize=8)
    for row, (name, ylabel) in enumerate((("P_tilde", r"$\langle\tilde P\rangle$"),
                                          ("V_tilde", r"$\langle\tilde V\rangle$"))):
        ax = fig.add_subplot(gs[row, len(pulls)])
        ax.plot(pulls, [agr[r][name]["small"] for r in pulls], "-o", color=COLOURS["small"],
                label="small")
        ax.plot(pulls, [agr[r][name]["big"] for r in pulls], "s", mfc="none", ms=9,
                color=COLOURS["big"], label="big")
        ax.set_xlabel(r"$F_d / (M g)$")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        if row == 0:
            ax.legend(fontsize=8)
    tier = sets[pulls[0]].attrs.get("tier", "?")
    fig.suptitle(f"{title}, tier {tier}", fontsize=10)
    fig.savefig(path, dpi=130)


def _intro(ctx, command: str, names: str, sets: dict) -> str:
    """The section's opening text; f is the one the first pair drawn was run with (its
    dataset's stored spec, ``pair_summary.stored_runs``): the tier's own trudging pair, or where
    its dataset is missing a pulled one (a pull leaves f as it is)."""
    own = next(iter(sets["trudging"].values()))
    f = stored_runs(own)["small"].bed.contact.stiffness_factor
    tag = dataset_path("", "trudging", ctx.tier, drawbar_ratio=1.0).name.replace(
        "pull1", "pull<F~>")
    return (f"Everything but the pull as in Fig. 7 (`yade_scripts/drawbar_wheel.py`), tier "
            f"`{ctx.tier}` (f = {f:g}); datasets `{tag}`. Reproduce: `{command}`. Steady windows "
            f"and measures as for Figs. 6-8 (`replication.dem.agreement`; {PAIR_DOCS}).")


def _table(ctx, sets, agr) -> list[str]:
    """The study's table (``StudyFigure.table``): per pull, the steady means, ratios and
    discrepancies, then the slopes across the pulls."""
    _, pulls, sets, agr = _pulls(sets, agr)
    return pulled_table(pulls, sets, agr)


FIGURE = StudyFigure("drawbar", lambda v: f"F~ = {v.get('drawbar_ratio'):g}",
                     "Trudging pair pulled back by F_d = F~ M g, DEM (YADE)", _intro, _table,
                     draw=draw)


def plot(ctx) -> Section:
    """Draw ``figures/dem_drawbar.png`` and return its report section."""
    return FIGURE.section(ctx)
