"""One figure and report section per DEM study: each pair of the study beside the tier's own.

A study is a row of ``replication.dem.variants.STUDIES`` (its variants and the knob it
compares) and an entry of ``replication.report.studies.REPORTS`` (its title, a pair's label,
the figure's title, its table and its layout).  :func:`plot` reads the datasets of every pair
the study makes (``replication.runs.dem_pairs.produce_study``), draws ``figures/dem_<study>.png``
in the layout the entry names (:data:`DRAWS`: P~ and V~ of each mode's pairs,
``draw_variants``, or the pulled pair against F~, ``draw_pulls``) and returns the section, or
what is missing and the command that makes it.  Reads datasets only; runs nothing.
"""
from __future__ import annotations

import dataclasses
from pathlib import Path

from matplotlib.figure import Figure

from replication.context import Section
from replication.datasets import DatasetError, read_dataset
from replication.dem import knobs
from replication.dem.agreement import agreement
from replication.dem.pair_summary import stored_runs
from replication.dem.variants import Study, Variant
from replication.figures import subplots
from replication.figures.dem_pair_figure import COLOURS
from replication.report import study_tables
from replication.report.studies import report_of

#: One line style per pair of a study's figure, the tier's own pair first (solid).
VARIANT_LINESTYLES = ("-", "--", ":", "-.", (0, (5, 1, 1, 1, 1, 1)))


def compared(ctx, study: Study, v: Variant, ds=None) -> Variant:
    """``v`` with the knob ``study`` compares set: to the tier's own value where ``v`` leaves
    it (``Knob.read`` of its small test), so that every pair has a value to be named by.

    The value is read from the small run that ``ds`` (``v``'s dataset) stores
    (``pair_summary.stored_runs``: what the pair was run with); only a pair with no dataset to
    read (``ds`` None: one named in the missing list) takes it from today's tables."""
    if v.get(study.compares) is not None:
        return v
    small = (v.specs(ctx.tables, ctx.tier) if ds is None else stored_runs(ds))["small"]
    own = knobs.BY_NAME[study.compares].read(small)
    return Variant.of(v.mode, **v.kw, **{study.compares: own})


def read_variants(paths: dict, name) -> tuple[dict, list[str]]:
    """({key: dataset}, [what is missing]) for {key: dataset path}; ``name``: key -> its
    text in the missing list (e.g. "walking seed 2")."""
    out, missing = {}, []
    for key, path in paths.items():
        try:
            out[key] = read_dataset(path)
        except DatasetError as err:
            # the file name alone: REPORT.md must not depend on where the data folder is
            missing.append(f"{name(key)}: `{Path(path).name}`: {err.reason}")
    return out, missing


def variant_sets(by_mode: dict) -> tuple[dict, dict, list[str]]:
    """(sets, agreements, missing) from {mode: read_variants(...)}: a mode enters the sets
    only with two of its pairs or more."""
    sets, agr, missing = {}, {}, []
    for mode, (got, miss) in by_mode.items():
        missing += miss
        if len(got) > 1:
            sets[mode] = got
            agr[mode] = {k: agreement(ds) for k, ds in got.items()}
    return sets, agr, missing


def unavailable(missing: list[str], command: str) -> Section:
    """The report section of a study with nothing to draw: what is missing, and the command
    that produces it."""
    return Section("", "Not available: " + "; ".join(missing)
                   + f". Produce them with `{command}`.", ())


def draw_variants(sets: dict, agr: dict, path, label, title: str) -> None:
    """Per mode (columns), P~ and V~ (rows) of a pair and its variants, one line style each.

    ``sets``: {mode: {key: dataset}}, ``agr``: {mode: {key: agreement(dataset)}}, ``label``:
    key -> its legend text (e.g. "seed 2", "f = 0.02"); the steady windows start at the grey
    lines, and the figure's title is ``title`` with a note saying so.
    """
    modes = list(sets)
    fig, axes = subplots(2, len(modes), figsize=(max(5.5 * len(modes), 8.0), 8.0), squeeze=False,
                         constrained_layout=True)
    for col, mode in enumerate(modes):
        for row, name in enumerate(("P_tilde", "V_tilde")):
            ax = axes[row, col]
            if len(sets[mode]) > len(VARIANT_LINESTYLES):
                raise ValueError(f"{mode}: {len(sets[mode])} pairs to draw, line styles for "
                                 f"{len(VARIANT_LINESTYLES)}; add styles to VARIANT_LINESTYLES")
            for (key, ds), ls in zip(sets[mode].items(), VARIANT_LINESTYLES, strict=False):
                for size in ("small", "big"):
                    ax.plot(ds["t_tilde"].sel(size=size).values, ds[name].sel(size=size).values,
                            color=COLOURS[size], ls=ls, lw=0.7, label=f"{size}, {label(key)}")
                ax.axvline(agr[mode][key]["window"][0], color="0.6", ls=ls, lw=0.7)
            ax.set_xlabel(r"$\tilde t$")
            ax.set_ylabel(r"$\tilde P$" if name == "P_tilde" else r"$\tilde V$")
            ax.set_title(f"{mode}, big/small:\n" + "\n".join(
                f"{label(k)}: {a[name]['ratio']:.3f}" for k, a in agr[mode].items()),
                fontsize=8)
            if row == 0:
                ax.legend(fontsize=7, ncol=2)
    fig.suptitle(f"{title} (steady windows start at the grey lines)", fontsize=10)
    fig.savefig(path, dpi=130)


def draw_pulls(sets: dict, agr: dict, path, label, title: str) -> None:
    """The pulled pair (the drawbar study's one mode): per pull F~ (columns, ascending) P~ and
    V~ (rows) against t~, small red, big blue, the steady window shaded; right: the steady
    means against F~, where the paper's scaling puts small and big on one point at every
    pull.  ``label`` is not needed (each column is titled by its F~)."""
    pulls, sets, agr = study_tables.pulls(sets, agr)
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


#: The study figure's layouts, by the name a study's entry gives (``StudyReport.draw``).
DRAWS = {"variants": draw_variants, "pulls": draw_pulls}


def read_pairs(ctx, report) -> dict:
    """{mode: ({pair: dataset}, [what is missing])} of the study ``report`` (an entry of
    ``REPORTS``) at ``ctx.tier``, each mode's own pair first, each pair keyed by
    :func:`compared` of its dataset."""
    s = report.study
    out = {}
    for mode, vs in s.by_mode(ctx.tier).items():
        paths = {v: v.path(ctx.data_dir, ctx.tier) for v in (Variant(mode), *vs)}
        got, missing = read_variants(
            paths, lambda v, m=mode: f"{m} {report.label(compared(ctx, s, v))}")
        out[mode] = ({compared(ctx, s, v, ds): ds for v, ds in got.items()}, missing)
    return out


def plot(ctx, study: str) -> Section:
    """Draw ``figures/dem_<study>.png`` and return its report section, as the study's entry of
    ``replication.report.studies.REPORTS`` declares it, from the datasets of the tier
    ``Study.shown_at`` names (another where the study does not run at ``ctx.tier`` and says
    whose datasets to show there).  The section opens with the generated facts alone (the
    tier, the datasets and the command); the prose is the study's notes file, which the
    report's template places above."""
    r = report_of(study)
    s = r.study
    ctx = dataclasses.replace(ctx, tier=s.shown_at(ctx.tier))
    command = f"python -m replication figure {s.step} --tier {ctx.tier}"
    if not s.at(ctx.tier):
        return Section("", f"No variants of the study `{s.name}` are defined for "
                       f"tier `{ctx.tier}` (`replication.dem.variants.STUDIES`).", ())
    sets, agr, missing = variant_sets(read_pairs(ctx, r))
    if not sets:
        return unavailable(missing, command)
    ctx.fig_dir.mkdir(parents=True, exist_ok=True)
    path = ctx.fig_dir / f"dem_{s.name}.png"
    DRAWS[r.draw](sets, agr, path, r.label, r.figure_title)
    names = ", ".join(f"`{v.path('', ctx.tier).name}`" for v in s.at(ctx.tier))
    md = [f"Tier `{ctx.tier}`; datasets {names} (`replication.runs.dem_pairs`). Reproduce: "
          f"`{command}`.", ""]
    if missing:
        md += ["Missing: " + "; ".join(missing) + ".", ""]
    md += r.table(ctx, sets, agr)
    return Section("", "\n".join(md), (path,))
