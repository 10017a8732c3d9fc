"""What the report says of each DEM study, beside its row of ``replication.dem.variants.STUDIES``.

A study's row there holds what it runs (its variants, the knob it compares, its tiers, its
step); its :class:`StudyReport` here holds what its report section shows: the title, a pair's
label, the figure's title, the table function (:mod:`replication.report.study_tables`), the
figure's layout and where its part goes.  Its prose is its notes file,
``docs/studies/<name>.md``.  From these alone come the study's pipeline step
(``replication.pipeline.STEPS``: ``dem_<name>`` unless its row names another), its figure and
section (``replication.figures.dem_study.plot``) and its part of the report, in appendix B or
after the body part its entry names (``replication.report.template``).  A new study is its row,
one entry of :data:`REPORTS` and its notes file.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from replication.dem.variants import STUDIES, Study, Variant
from replication.resources import shipped_file

from . import study_tables as t

#: The folder of the studies' notes, from the top of the checkout (shipped with a wheel).
NOTES_DIR = "docs/studies"


def read_notes(relative: str) -> str:
    """The text of a notes file (``relative`` to the top of the checkout), without its
    trailing blank lines."""
    return shipped_file(relative).read_text(encoding="utf-8").rstrip()


@dataclass(frozen=True)
class StudyReport:
    """What the report section of one study shows.

    Attributes
    ----------
    name : str
        The study's key in ``STUDIES``; its figure is ``figures/dem_<name>.png``.
    title : str
        The section's title (and its step's).
    label : callable
        A pair (a :class:`Variant` with the compared knob set) -> its name in the legends, the
        table and the missing list, e.g. "seed 2".
    figure_title : str
        The figure's title.
    table : callable
        (ctx, sets, agreements) -> the section's lines after its opening text
        (:mod:`replication.report.study_tables`).
    draw : str
        The figure's layout: a key of ``replication.figures.dem_study.DRAWS`` ("variants": each
        mode's pairs over t~; "pulls": a pulled pair per column, then its means against F~).
    after : str
        The key of the report's body part its part follows ("": its part is in appendix B).
    """

    name: str
    title: str
    label: Callable[[Variant], str]
    figure_title: str
    table: Callable[..., list]
    draw: str = "variants"
    after: str = ""

    @property
    def study(self) -> Study:
        return STUDIES[self.name]

    @property
    def step(self) -> str:
        """Its pipeline step."""
        return self.study.step

    @property
    def notes(self) -> str:
        """Its notes file, from the top of the checkout."""
        return f"{NOTES_DIR}/{self.name}.md"

    def notes_text(self) -> str:
        """The prose its report section opens with."""
        return read_notes(self.notes)


#: The studies drawn by the one study figure, those of appendix B in its order.
REPORTS: tuple[StudyReport, ...] = (
    StudyReport("seeds", "Run-to-run noise: a second bed seed", t.seed_label,
                "DEM pairs on beds of two seeds", t.seeds),
    StudyReport("stiffness", "Contact stiffness", t.stiffness_label,
                "DEM pairs at two contact stiffnesses f = k / k_paper", t.stiffness),
    StudyReport("duration", "Run length: the scatter of a half turn's mean", t.duration_label,
                "DEM pairs over the tier's run length and longer", t.duration),
    StudyReport("drawbar", "Eq. 9 in DEM: the trudging pair pulled back", t.drawbar_label,
                "Trudging pair pulled back by F_d = F~ M g, DEM (YADE)", t.drawbar,
                draw="pulls", after="drawbar"),
    StudyReport("depth", "Bed depth: does the floor carry the trudging bar?", t.depth_label,
                "The trudging pair on beds of two depths", t.depth),
    StudyReport("twin", "What parts the paper's pairs: the exact twin and the law-similar pair",
                t.twin_label, "DEM pairs against their twins", t.twin),
)


def report_of(name: str) -> StudyReport:
    """The entry of :data:`REPORTS` of the study ``name``."""
    for r in REPORTS:
        if r.name == name:
            return r
    raise KeyError(f"study {name!r}: not in replication.report.studies.REPORTS "
                   f"({', '.join(r.name for r in REPORTS)})")
