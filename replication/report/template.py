"""The shape of ``figures/REPORT.md`` and its prose.

The report opens with the claims table (:mod:`replication.report.claims`), then one section per
figure in the paper's order, then the appendices: the numerics (error against run time,
stability, extremes) and the studies.  Each section's numbers and tables come from the step
that drew it (``replication.pipeline.STEPS``, matched by ``Section.key``); its title, where it
sits in the paper and what it shows are written here, except for the DEM studies, whose prose is
each study's notes file and whose place (appendix B, or after a part of the body) its entry
declares (``replication.report.studies``).  A section whose key this template does
not know yet (a new step) goes to a last part, "Other sections", under its own title, so a new
step shows up before its prose is written.
"""
from __future__ import annotations

import dataclasses
import textwrap
from dataclasses import dataclass
from pathlib import Path

from . import studies


@dataclass(frozen=True)
class Part:
    """One section of the report: the step's key, its number in an appendix ("" in the body)
    and the prose above its numbers; its title is the step's (``Section.title``)."""

    key: str
    number: str = ""
    intro: str = ""


#: the figures and equations, in the paper's order; a declared study whose entry names one of
#: these (``StudyReport.after``) follows it (:func:`body_parts`)
BODY = (
    Part("tables", "",
         "Paper: Table I, the captions of Figs. 6-8 and the text of Fig. 5. How exactly the "
         "printed, rounded numbers satisfy the scaling they claim. Reproduce: "
         "`python -m replication check-tables`."),
    Part("4", "",
         "Paper: Sec. Experiments, Fig. 4: the best-fit slopes of all six datasets within 3 % "
         "of 1. Here the 72 Table I runs in the RFT model, big against small wheel; slopes are "
         "least squares through the origin. Reproduce: `python -m replication figure 4`."),
    Part("5", "",
         "Paper: Sec. Experiments, Fig. 5: the dimensional powers of two Pair C pairs differ by "
         "a factor of 2.45 while P~(t~) collapses. The paper does not say which two pairs; here "
         "the two corners of the table, the last 90 degree cycle of each run (lug wheels, RFT). "
         "Reproduce: `python -m replication figure 5`."),
    Part("xi", "",
         "Paper: Sec. Potential Extraplanetary Applications, Eq. 7, xi = rho g xi_hat. The "
         "paper derives it and does not measure it; here xi is calibrated by plate penetration "
         "in the DEM grains at three gravities. Reproduce: `python -m replication figure xi`."),
    Part("gravity", "",
         "Paper: Sec. Potential Extraplanetary Applications, the scaling across gravities "
         "(q, r, s). A Table I wheel in Mars or Moon gravity, predicted from Earth tests: the "
         "paper's twin against the common reduced-weight test. Reproduce: "
         "`python -m replication figure gravity`."),
    Part("6", "",
         "Paper: Fig. 6, rho~ = 44.4, g~ = 14.8: the big test (4 g, 4/3 L, 16/9 M, sqrt(3) "
         "omega) and the small give the same P~(t~) and V~(t~). Reproduce: "
         "`python -m replication figure 6`."),
    Part("7", "",
         "Paper: Fig. 7, rho~ = 4.44, g~ = 14.8, the walking pair ten times heavier. "
         "Reproduce: `python -m replication figure 7`."),
    Part("8", "",
         "Paper: Fig. 8, rho~ = 13.4, g~ = 0.148; the paper sees acceleration up to t~ = 15, "
         "so the steady window starts there. Reproduce: `python -m replication figure 8`."),
    Part("dem_phase", "",
         "Paper: Figs. 6-8 and their text (\"strong overlap\" of the big and small curves). "
         "The time-resolved form of the claim: where over the half turn the curves part, "
         "against the spread between seeds."),
    Part("drawbar", "",
         "Paper: Discussion, Eq. 9, proposed and not tested there: with F_d' = s q F_d the twin "
         "obeys the same scaling. Reproduce: `python -m replication figure drawbar`."),
)

#: appendix A: how good the numbers are and what they cost
NUMERICS = (
    Part("rft_numerics", "A.1",
         "The RFT scheme: BDF2 with Newton's method on the hub velocity (analytic Jacobian, "
         "line search); direction and leading-edge rule smoothed over v_reg = 1e-3 omega L. "
         "Made with Fig. 4's datasets: `python -m replication figure 4`."),
    Part("fidelity", "A.2",
         "Each rung is one choice of the quick tier's scene changed (stiffness, bed depth, "
         "window, seed, rest hold), run over the first t~ and compared with the stiffest rung; "
         "how the tiers were chosen from it is in `docs/decisions.md`."),
    Part("extremes", "A.3",
         "Cases far from the tiers (10x the paper's stiffness, the Moon twin, a heavier "
         "trudging, a faster skipping bar), checked for a finite result and no energy created."),
)

#: appendix B: the studies around the paper's pairs (what each showed: ``docs/studies.md``);
#: between the overview and the engines, one part per declared study
#: (``replication.report.studies.REPORTS``), its prose its notes file
OVERVIEW = Part("dem_overview", "",
                "Every pair the pipeline makes at this tier, in one table: the figures' own pairs "
                "and their variants (seed, stiffness, run length, pull).")
AFTER_STUDIES = (
    Part("engines", "", "The same scene in both engines from one settled bed."),
    Part("rft_dem", "", "RFT with xi calibrated in the DEM (Eq. 7 section) against the DEM pairs."),
)


def study_part(report) -> Part:
    """The part of a declared study (an entry of ``studies.REPORTS``): its intro, its notes."""
    return Part(report.step, "", report.notes_text())


def body_parts() -> tuple[Part, ...]:
    """The body: :data:`BODY`, each declared study whose entry names a part of it
    (``StudyReport.after``) right after that part."""
    keys = {p.key for p in BODY}
    stray = [r.name for r in studies.REPORTS if r.after and r.after not in keys]
    if stray:
        raise ValueError(f"studies {stray}: their parts follow no part of the report's body "
                         f"(StudyReport.after; the body's: {', '.join(sorted(keys))})")
    return tuple(q for p in BODY for q in (
        p, *(study_part(r) for r in studies.REPORTS if r.after == p.key)))


def studies_parts() -> tuple[Part, ...]:
    """Appendix B: the overview, each declared study not placed in the body (its intro: its
    notes file), the engines and RFT against the DEM, numbered in that order."""
    parts = (OVERVIEW, *(study_part(r) for r in studies.REPORTS if not r.after),
             *AFTER_STUDIES)
    return tuple(dataclasses.replace(p, number=f"B.{i}") for i, p in enumerate(parts, 1))


def parts() -> tuple:
    """``((heading, parts), ...)``: the report's body and appendices, in order."""
    return (("Figures, in the paper's order", body_parts()), ("Appendix A: numerics", NUMERICS),
            ("Appendix B: studies", studies_parts()))


def _image(fig: Path, fig_dir: Path, alt: str) -> str:
    rel = Path(fig).resolve()
    try:
        rel = rel.relative_to(fig_dir.resolve())
    except ValueError:
        pass
    return f"![{alt}]({rel})"


def _section(part: Part, section, fig_dir: Path) -> list[str]:
    title = f"{part.number} {section.title}".strip()
    lines = [f"## {title}", ""]
    if part.intro:
        lines += [part.intro, ""]
    lines += [section.markdown.rstrip(), ""]
    for fig in section.figures:
        lines += [_image(fig, fig_dir, title), ""]
    return lines


#: [characters] the width prose lines of the report are wrapped to (tables, headings, code and
#: images stay whole: Markdown renders a wrapped paragraph as the same paragraph).
WIDTH = 100


def wrapped(lines: list[str], width: int = WIDTH) -> list[str]:
    """``lines`` with every prose line longer than ``width`` wrapped at spaces, a list item's
    continuation indented under its text; table rows, headings, indented code and images as
    they are."""
    out, code = [], False
    for line in "\n".join(lines).split("\n"):
        if line.startswith("```"):
            code = not code
        whole = (code or len(line) <= width or line.startswith(("|", "#", "    ", "![", "```")))
        if whole:
            out.append(line)
            continue
        item = line[: len(line) - len(line.lstrip("- *0123456789."))]
        out += textwrap.wrap(line, width, subsequent_indent=" " * len(item),
                             break_long_words=False, break_on_hyphens=False)
    return out


def render(*, tier: str, claims: list[str], sections: list, missing: list[str],
           fig_dir: Path) -> str:
    """The report's text from the claims table, the steps' sections and what is missing."""
    lines = ["# Replication report: Slonaker et al., Phys. Rev. E 95, 052901 (2017)", "",
             f"Tier: `{tier}`. Every number below is read from the datasets in `data/`; "
             f"regenerate the report from them with `python -m replication report --tier {tier}` "
             f"(runs nothing), or everything with `nox -s figures`. Decisions, the studies' "
             "findings and known problems are in `docs/`.", "",
             "## The paper's claims", ""]
    lines += claims + [""]
    if missing:
        lines += ["**Not produced in this run:**", ""] + [f"- {m}" for m in missing] + [""]
    by_key = {s.key: s for s in sections}
    placed = set()
    for heading, group in parts():
        present = [p for p in group if p.key in by_key]
        if not present:
            continue
        lines += [f"# {heading}", ""]
        for part in present:
            lines += _section(part, by_key[part.key], fig_dir)
            placed.add(part.key)
    others = [s for s in sections if s.key not in placed]
    if others:
        lines += ["# Other sections", ""]
        for s in others:
            lines += _section(Part(s.key), s, fig_dir)
    return "\n".join(wrapped(lines))
