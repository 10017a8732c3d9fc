"""The DEM pairs against contact stiffness: the tier's pair beside the same pair at another f.

Reads ``data/dem_<mode>_<tier>.nc`` (Figs. 6-8) and ``dem_<mode>_f<f>_<tier>.nc`` (made by
:mod:`replication.runs.dem_stiffness`); runs nothing.  Per mode and f: the steady means and
big/small ratios (``replication.dem.agreement``), the largest gap between the two P~ curves
over the sixths of the half turn (``agreement.phase_means``), and the overlaps f allows in
both tests (``replication.dem.overlap``).
"""
from __future__ import annotations

from replication.context import Section
from replication.dem import overlap, tiers
from replication.dem.agreement import phase_means
from replication.dem.knobs import dataset_path
from replication.dem.variants import STUDIES
from replication.figures.dem_pair_figure import (
    hub_gap,
    read_variants,
    unavailable,
    variant_figure,
)

TITLE = "DEM pairs against contact stiffness (the tier's f and another, issue 4)"


#: Short words of the bed fields a stiffness variant may change, for legends and the table.
BED_WORDS = {"bed_depth_L": lambda v: f"{v:g} L beds",
             "rest_hold": lambda v: f"beds held {v:g} units" if v else "beds as built"}


def label(kw: dict) -> str:
    """A pair's name in the legends and the table: its f, then the bed fields it changes
    (``BED_WORDS``; a hold in units of sqrt(2 r_min / g))."""
    beds = [words(kw[name]) for name, words in BED_WORDS.items() if kw.get(name) is not None]
    return ", ".join([f"f = {kw['stiffness_factor']:g}", *beds])


def _datasets(ctx, mode, entries) -> tuple[dict, dict, list[str]]:
    """({label: dataset}, {label: run_specs keywords}, [what is missing]), the tier's own pair
    first."""
    own = {"stiffness_factor": tiers.tier_of(ctx.tables, ctx.tier, mode).stiffness_factor}
    keywords = {label(own): {}, **{label(kw): kw for kw in entries}}
    got, missing = read_variants(
        {k: dataset_path(ctx.data_dir, mode, ctx.tier, **kw)
         for k, kw in keywords.items()}, lambda k: f"{mode} {k}")
    return got, keywords, missing


def _widest_phase(ds) -> dict:
    """The sixth of the half turn where the two P~ curves are furthest apart."""
    return max(phase_means(ds, 6), key=lambda r: abs(r["dP_over_rms"]))


def plot(ctx) -> Section:
    """Draw ``figures/dem_stiffness.png`` and return its report section."""
    command = f"python -m replication figure dem_stiffness --tier {ctx.tier}"
    variants = {m: [v.kw for v in vs] for m, vs in STUDIES["stiffness"].by_mode(ctx.tier).items()}
    if not variants:
        return Section(TITLE, f"No stiffness variants are defined for tier `{ctx.tier}` "
                       "(`replication.dem.variants.STUDIES`).", ())
    read = {m: _datasets(ctx, m, entries) for m, entries in variants.items()}
    sets, agr, missing, path = variant_figure(
        ctx, {m: (got, miss) for m, (got, _, miss) in read.items()}, "dem_stiffness.png",
        str, "DEM pairs at two contact stiffnesses f = k / k_paper (steady windows start at the "
        "grey lines)")
    if path is None:
        return unavailable(TITLE, missing, command)
    md = [f"Each pair again with both tests and their beds at another contact stiffness "
          f"f = k / k_paper, everything else equal unless the row names its beds (a hold in units "
          f"of sqrt(2 r_min / g)) "
          f"(`replication.runs.dem_stiffness`, tier `{ctx.tier}`; the tier's own f comes first); "
          f"datasets `dem_<mode>_f<f>[_d<depth>][_hold<h> or _asbuilt]_{ctx.tier}.nc`. "
          f"Reproduce: `{command}`. Means over each run's steady window "
          "(`replication.dem.agreement`); widest phase: the sixth of the half turn with the "
          "largest |<P~>_b - <P~>_s| / RMS_s (`agreement.phase_means`); overlaps: estimates from "
          "the inputs (`replication.dem.overlap`), in grain diameters, small / big; hub gap: "
          "z_b/L - z_s/L over the sixths of the half turn, lowest to highest (negative: the big "
          "bar rides lower).", ""]
    if missing:
        md += ["Missing: " + "; ".join(missing) + ".", ""]
    md += ["| mode | f | P~ big/small | (<P~>_b - <P~>_s) / RMS_s | widest phase: t~, gap / RMS_s "
           "| V~ big/small | V~ smoothed RMS diff | hub gap | overlap: bar's weight | "
           "overlap: tip impact |", "|---|---|---|---|---|---|---|---|---|---|"]
    for mode, by_f in agr.items():
        for key, a in by_f.items():
            P, V = a["P_tilde"], a["V_tilde"]
            w = _widest_phase(sets[mode][key])
            est = {s: overlap.estimates(r) for s, r in tiers.run_specs(
                ctx.tables, mode, ctx.tier, **read[mode][1][key]).items()}
            md.append(
                f"| {mode} | {key.removeprefix('f = ')} | {P['ratio']:.3f} | "
                f"{P['mean_diff_over_rms']:+.3f} | "
                f"{w['start']:.1f}-{w['end']:.1f}, {w['dP_over_rms']:+.2f} | {V['ratio']:.3f} | "
                f"{V['smoothed_rms_rel']:.3f} | {hub_gap(sets[mode][key])} | "
                f"{est['small']['bar_static']:.2%} / "
                f"{est['big']['bar_static']:.2%} | {est['small']['impact']:.2%} / "
                f"{est['big']['impact']:.2%} |")
    return Section(TITLE, "\n".join(md), (path,))
