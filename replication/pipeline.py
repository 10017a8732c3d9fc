"""The figures of the paper, each as a step that produces datasets and a step that draws them.

A step's ``produce`` runs engines (or reuses their finished datasets by spec hash) and returns
dataset paths; its ``plot`` reads datasets only and returns a report :class:`~.context.Section`.
Both are the functions themselves, so importing this module imports every figure module (and
matplotlib with them): the command line imports it only in the commands that draw or check
datasets (``replication.cli``).  The DEM studies' steps (``dem_<study>``, or the one a study's
row names, e.g. ``drawbar_dem``) are not written here: one comes from each entry of
``replication.report.studies.REPORTS``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .context import RunContext, Section
from .datasets import write_text_atomic
from .figures import (
    cross_engine,
    dem_overview,
    dem_pair_figure,
    dem_phase,
    dem_study,
    drawbar,
    fidelity,
    fig4,
    fig5,
    movie,
    rft_dem,
    rft_numerics,
)
from .figures import dem_extremes as extremes_figure
from .figures import gravity_transfer as gravity_figure
from .figures import xi_ladder as xi_ladder_figure
from .report import studies
from .runs import (
    dem_cross_engine,
    dem_extremes,
    dem_fidelity,
    dem_pairs,
    drawbar_rft,
    gravity_transfer,
    pairc_cycles,
    rft_dem_pairs,
    table1_rft,
    xi_ladder,
    xi_measurement,
)
from .tables.consistency import report_markdown
from .vocabulary import MODES


@dataclass(frozen=True)
class Step:
    """One paper figure: what produces its datasets and what draws it.

    Attributes
    ----------
    figure : str
        The step's key (``replication figure KEY``) and its report section's.
    title : str
        Its report section's title (written here alone).
    produce : callable
        ``(ctx, **produce_kwargs) -> [dataset path, ...]``: runs or reuses.
    plot : callable
        ``(ctx, **plot_kwargs) -> Section``: reads datasets only.
    produce_kwargs, plot_kwargs : dict
    in_all : bool
        Drawn by ``figure all`` (and so in REPORT.md); False for what is asked for by name.
    """

    figure: str
    title: str
    produce: Callable[..., list]
    plot: Callable[..., Section]
    produce_kwargs: dict = field(default_factory=dict)
    plot_kwargs: dict = field(default_factory=dict)
    in_all: bool = True

    def run_produce(self, ctx: RunContext) -> list[Path]:
        """Produce (or reuse) the datasets this figure reads."""
        return list(self.produce(ctx, **self.produce_kwargs))

    def run_plot(self, ctx: RunContext) -> Section:
        """Draw the figure from its datasets and return its report section, keyed and titled
        by the step."""
        return dataclasses.replace(self.plot(ctx, **self.plot_kwargs),
                                   key=self.figure, title=self.title)


def study_steps(reports) -> dict[str, Step]:
    """``{step: Step}`` of the DEM studies ``reports`` (entries of
    ``replication.report.studies.REPORTS``): each produced by the one producer and drawn by
    the one study figure."""
    return {r.step: Step(r.step, r.title, dem_pairs.produce_study, dem_study.plot,
                         {"study": r.name}, plot_kwargs={"study": r.name}) for r in reports}


STEPS: dict[str, Step] = {
    "4": Step("4", "Fig. 4: Table I pairs, big against small (RFT)", table1_rft.produce,
              fig4.plot),
    "5": Step("5", "Fig. 5: Pair C power over one cycle (RFT)", pairc_cycles.produce, fig5.plot),
    **{n: Step(n, f"Fig. {n}: {mode} (DEM)", dem_pairs.produce, dem_pair_figure.plot,
               {"mode": mode}, plot_kwargs={"mode": mode, "figure": n})
       for n, mode in (("6", "walking"), ("7", "trudging"), ("8", "skipping"))},
    "dem_phase": Step("dem_phase", "Figs. 6-8 over the seeds: the phase-averaged curves",
                      dem_phase.datasets, dem_phase.plot),
    "dem_overview": Step("dem_overview", "Every DEM pair of the tier at a glance",
                         dem_overview.datasets, dem_overview.plot),
    **study_steps(studies.REPORTS),
    "engines": Step("engines", "The paper's engine: LAMMPS against YADE from one bed",
                    dem_cross_engine.produce, cross_engine.plot),
    "xi": Step("xi", "Eq. 7: xi of the DEM grains against gravity",
               xi_measurement.produce, rft_dem.plot_xi),
    "xi_ladder": Step("xi_ladder", "Eq. 7 at the paper's stiffness: the xi plate in LAMMPS",
                      xi_ladder.produce, xi_ladder_figure.plot, in_all=False),
    "rft_dem": Step("rft_dem", "RFT against DEM for the bar-wheel pairs",
                    rft_dem_pairs.produce, rft_dem.plot_pairs),
    "rft_numerics": Step("rft_numerics", "RFT: convergence, error against run time, stability",
                         rft_numerics.datasets, rft_numerics.plot),
    "fidelity": Step("fidelity", "DEM: error against run time (the fidelity ladder)",
                     dem_fidelity.produce, fidelity.plot),
    "extremes": Step("extremes", "DEM: stiff and extreme cases",
                     dem_extremes.produce, extremes_figure.plot),
    "drawbar": Step("drawbar", "Eq. 9: drawbar-pull scaling (RFT)",
                    drawbar_rft.produce, drawbar.plot),
    **{f"movie_{mode}": Step(f"movie_{mode}", f"Movie: the {mode} pair side by side (DEM)",
                             dem_pairs.produce_first_seed, movie.plot, {"mode": mode},
                             plot_kwargs={"mode": mode}, in_all=False)
       for mode in MODES},
    "gravity": Step("gravity", "Eq. 8: Earth tests of low-gravity wheels (RFT)",
                    gravity_transfer.produce, gravity_figure.plot),
}


#: The title of the report's section on the tables (the one section that is not a step's).
TABLES_TITLE = "Table I and the DEM pairs: the paper's numbers against its scaling"


def tables_section(ctx: RunContext) -> Section:
    """The report section on how exactly the paper's numbers satisfy the scaling."""
    return Section(TABLES_TITLE, report_markdown(ctx.tables), key="tables")


def claims_table(ctx: RunContext) -> tuple[list[str], str | None]:
    """The claims table's Markdown lines from the datasets, and why it could not be built
    (``None`` when it was).

    Built before any figure is drawn, so that a claim that cannot be measured stops nothing
    half-way: a ``ValueError`` of a measurement (an interval of fewer than two samples) gives
    a one-line table saying so, and the reason is listed as missing.
    """
    from .report import claims

    try:
        return claims.markdown(claims.Sources(ctx.data_dir, ctx.tables, ctx.tier)), None
    except ValueError as exc:
        reason = f"claims table at tier {ctx.tier}: not built ({exc})"
        return [f"The claims table could not be built: {exc}."], reason


def write_report(ctx: RunContext, sections: list[Section], missing: list[str],
                 claims: list[str]) -> Path:
    """Write ``figures/REPORT.md`` (atomically): the claims table (:func:`claims_table`), then
    the sections where the template (``replication.report.template``) places them."""
    from .report import template

    text = template.render(tier=ctx.tier, claims=claims, sections=sections,
                           missing=missing, fig_dir=ctx.fig_dir)
    return write_text_atomic(ctx.fig_dir / "REPORT.md", text)
