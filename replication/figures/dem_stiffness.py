"""The DEM pairs against contact stiffness: the tier's pair beside the same pair at another f.

Reads ``data/dem_<mode>_<tier>.nc`` (Figs. 6-8) and ``dem_<mode>_f<f>_<tier>.nc`` (made by
:mod:`replication.runs.dem_pairs`, the study ``stiffness``); runs nothing.  Per mode and f: the
steady means and big/small ratios (``replication.dem.agreement``), the largest gap between the
two P~ curves over the sixths of the half turn (``agreement.phase_means``), and the overlaps f
allows in both tests (``replication.dem.overlap``).
"""
from __future__ import annotations

from replication.context import Section
from replication.dem import overlap
from replication.dem.agreement import phase_means
from replication.figures.dem_pair_figure import HUB_GAP_WORDS, hub_gap
from replication.figures.dem_study import StudyFigure

#: Short words of the bed fields a stiffness variant may change, for legends and the table.
BED_WORDS = {"bed_depth_L": lambda v: f"{v:g} L beds",
             "rest_hold": lambda v: f"beds held {v:g} units" if v else "beds as built"}


def label(kw: dict) -> str:
    """A pair's name in the legends and the table: its f, then the bed fields it changes
    (``BED_WORDS``; a hold in units of sqrt(2 r_min / g))."""
    beds = [words(kw[name]) for name, words in BED_WORDS.items() if kw.get(name) is not None]
    return ", ".join([f"f = {kw['stiffness_factor']:g}", *beds])


def _widest_phase(ds) -> dict:
    """The sixth of the half turn where the two P~ curves are furthest apart."""
    return max(phase_means(ds, 6), key=lambda r: abs(r["dP_over_rms"]))


def _intro(ctx, command: str, names: str) -> str:
    return (f"Each pair again with both tests and their beds at another contact stiffness "
            f"f = k / k_paper, everything else equal unless the row names its beds (a hold in "
            f"units of sqrt(2 r_min / g)) (`replication.runs.dem_pairs`, tier `{ctx.tier}`; the "
            f"tier's own f comes first); datasets "
            f"`dem_<mode>_f<f>[_d<depth>][_hold<h> or _asbuilt]_{ctx.tier}.nc`. "
            f"Reproduce: `{command}`. Means over each run's steady window "
            "(`replication.dem.agreement`); widest phase: the sixth of the half turn with the "
            "largest |<P~>_b - <P~>_s| / RMS_s (`agreement.phase_means`); overlaps: estimates "
            "from the inputs (`replication.dem.overlap`), in grain diameters, small / big; "
            f"hub gap: {HUB_GAP_WORDS}.")


def _table(ctx, sets, agr) -> list[str]:
    md = ["| mode | f | P~ big/small | (<P~>_b - <P~>_s) / RMS_s | widest phase: t~, gap / RMS_s "
          "| V~ big/small | V~ smoothed RMS diff | hub gap | overlap: bar's weight | "
          "overlap: tip impact |", "|---|---|---|---|---|---|---|---|---|---|"]
    for mode, by_f in agr.items():
        for v, a in by_f.items():
            P, V = a["P_tilde"], a["V_tilde"]
            w = _widest_phase(sets[mode][v])
            est = {s: overlap.estimates(r) for s, r in v.specs(ctx.tables, ctx.tier).items()}
            md.append(
                f"| {mode} | {label(v.kw).removeprefix('f = ')} | {P['ratio']:.3f} | "
                f"{P['mean_diff_over_rms']:+.3f} | "
                f"{w['start']:.1f}-{w['end']:.1f}, {w['dP_over_rms']:+.2f} | {V['ratio']:.3f} | "
                f"{V['smoothed_rms_rel']:.3f} | {hub_gap(sets[mode][v])} | "
                f"{est['small']['bar_static']:.2%} / "
                f"{est['big']['bar_static']:.2%} | {est['small']['impact']:.2%} / "
                f"{est['big']['impact']:.2%} |")
    return md


FIGURE = StudyFigure(
    "stiffness", lambda v: label(v.kw),
    "DEM pairs at two contact stiffnesses f = k / k_paper (steady windows start at the grey "
    "lines)", _intro, _table)


def plot(ctx) -> Section:
    """Draw ``figures/dem_stiffness.png`` and return its report section."""
    return FIGURE.section(ctx)
