"""The figures of the paper, each as a step that produces datasets and a step that draws them.

A step's ``produce`` runs engines (or reuses their finished datasets by spec hash) and returns
dataset paths; its ``plot`` reads datasets only and returns a report :class:`~.context.Section`.
Both are named as ``"module:function"`` and imported when the step runs, so that a command
imports only the figures it draws (a figure module pulls in matplotlib and its study's code).
"""

from __future__ import annotations

import dataclasses
import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from .context import RunContext, Section
from .datasets import write_text_atomic
from .tables.consistency import report_markdown
from .vocabulary import MODES


@dataclass(frozen=True)
class Step:
    """One paper figure: what produces its datasets and what draws it."""

    figure: str
    title: str
    produce: str
    plot: str
    produce_kwargs: dict = field(default_factory=dict)
    plot_kwargs: dict = field(default_factory=dict)
    #: drawn by ``figure all`` (and so in REPORT.md); False for what is asked for by name
    in_all: bool = True

    def _resolve(self, target: str) -> Callable:
        module_name, func_name = target.split(":")
        return getattr(importlib.import_module(module_name), func_name)

    def run_produce(self, ctx: RunContext) -> list[Path]:
        """Produce (or reuse) the datasets this figure reads."""
        return list(self._resolve(self.produce)(ctx, **self.produce_kwargs))

    def run_plot(self, ctx: RunContext) -> Section:
        """Draw the figure from its datasets and return its report section, keyed and titled
        by the step (a step's title is written here alone)."""
        return dataclasses.replace(self._resolve(self.plot)(ctx, **self.plot_kwargs),
                                   key=self.figure, title=self.title)


STEPS: dict[str, Step] = {
    "4": Step("4", "Fig. 4: Table I pairs, big against small (RFT)",
              "replication.runs.table1_rft:produce", "replication.figures.fig4:plot"),
    "5": Step("5", "Fig. 5: Pair C power over one cycle (RFT)",
              "replication.runs.pairc_cycles:produce", "replication.figures.fig5:plot"),
    **{n: Step(n, f"Fig. {n}: {mode} (DEM)", "replication.runs.dem_pairs:produce",
               "replication.figures.dem_pair_figure:plot", {"mode": mode},
               plot_kwargs={"mode": mode, "figure": n})
       for n, mode in (("6", "walking"), ("7", "trudging"), ("8", "skipping"))},
    "dem_phase": Step("dem_phase", "Figs. 6-8 over the seeds: the phase-averaged curves",
                      "replication.figures.dem_phase:datasets", "replication.figures.dem_phase:plot"),
    "dem_overview": Step("dem_overview", "Every DEM pair of the tier at a glance",
                         "replication.figures.dem_overview:datasets",
                         "replication.figures.dem_overview:plot"),
    "dem_seeds": Step("dem_seeds", "Run-to-run noise: a second bed seed",
                      "replication.runs.dem_pairs:produce_study", "replication.figures.dem_seeds:plot",
                      {"study": "seeds"}),
    "dem_stiffness": Step("dem_stiffness", "Contact stiffness",
                          "replication.runs.dem_pairs:produce_study",
                          "replication.figures.dem_stiffness:plot", {"study": "stiffness"}),
    "dem_duration": Step("dem_duration", "Run length: the scatter of a half turn's mean",
                         "replication.runs.dem_pairs:produce_study",
                         "replication.figures.dem_duration:plot", {"study": "duration"}),
    "dem_depth": Step("dem_depth", "Bed depth: does the floor carry the trudging bar?",
                      "replication.runs.dem_pairs:produce_study",
                      "replication.figures.dem_depth:plot", {"study": "depth"}),
    "dem_twin": Step("dem_twin", "What parts the paper's pairs: the exact twin and the law-similar pair",
                     "replication.runs.dem_pairs:produce_study",
                     "replication.figures.dem_twin:plot", {"study": "twin"}),
    "engines": Step("engines", "The paper's engine: LAMMPS against YADE from one bed",
                    "replication.runs.dem_cross_engine:produce",
                    "replication.figures.cross_engine:plot"),
    "xi": Step("xi", "Eq. 7: xi of the DEM grains against gravity",
               "replication.runs.xi_measurement:produce", "replication.figures.rft_dem:plot_xi"),
    "xi_ladder": Step("xi_ladder", "Eq. 7 at the paper's stiffness: the xi plate in LAMMPS",
                      "replication.runs.xi_ladder:produce", "replication.figures.xi_ladder:plot", in_all=False),
    "rft_dem": Step("rft_dem", "RFT against DEM for the bar-wheel pairs",
                    "replication.runs.rft_dem_pairs:produce",
                    "replication.figures.rft_dem:plot_pairs"),
    "rft_numerics": Step("rft_numerics", "RFT: convergence, error against run time, stability",
                         "replication.figures.rft_numerics:datasets",
                         "replication.figures.rft_numerics:plot"),
    "fidelity": Step("fidelity", "DEM: error against run time (the fidelity ladder)",
                     "replication.runs.dem_fidelity:produce", "replication.figures.fidelity:plot"),
    "extremes": Step("extremes", "DEM: stiff and extreme cases",
                     "replication.runs.dem_extremes:produce", "replication.figures.dem_extremes:plot"),
    "drawbar": Step("drawbar", "Eq. 9: drawbar-pull scaling (RFT)",
                    "replication.runs.drawbar_rft:produce", "replication.figures.drawbar:plot"),
    "drawbar_dem": Step("drawbar_dem", "Eq. 9 in DEM: the trudging pair pulled back",
                        "replication.runs.dem_pairs:produce_study",
                        "replication.figures.dem_drawbar:plot", {"study": "drawbar"}),
    **{f"movie_{mode}": Step(f"movie_{mode}", f"Movie: the {mode} pair side by side (DEM)",
                             "replication.runs.dem_pairs:produce_first_seed",
                             "replication.figures.movie:plot", {"mode": mode},
                             plot_kwargs={"mode": mode}, in_all=False)
       for mode in MODES},
    "gravity": Step("gravity", "Eq. 8: Earth tests of low-gravity wheels (RFT)",
                    "replication.runs.gravity_transfer:produce",
                    "replication.figures.gravity_transfer:plot"),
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
