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
from replication.figures.dem_pair_figure import (
    hub_gap,
    tier_and_variants,
    unavailable,
    variant_figure,
)
from replication.runs import dem_stiffness

TITLE = "DEM pairs against contact stiffness (the tier's f and another, issue 4)"


def _datasets(ctx, mode, factors) -> tuple[dict, list[str]]:
    """({f: dataset} with the tier's own f first, [what is missing])."""
    own = tiers.tier_of(ctx.tables, ctx.tier, mode).stiffness_factor
    return tier_and_variants(ctx, mode, own, factors, "stiffness_factor",
                             lambda f: f"{mode} f = {f:g}")


def _widest_phase(ds) -> dict:
    """The sixth of the half turn where the two P~ curves are furthest apart."""
    return max(phase_means(ds, 6), key=lambda r: abs(r["dP_over_rms"]))


def plot(ctx) -> Section:
    """Draw ``figures/dem_stiffness.png`` and return its report section."""
    command = f"python -m replication figure dem_stiffness --tier {ctx.tier}"
    variants = dem_stiffness.variants(ctx.tier)
    if not variants:
        return Section(TITLE, f"No stiffness variants are defined for tier `{ctx.tier}` "
                       "(`replication.runs.dem_stiffness.VARIANTS`).", ())
    sets, agr, missing, path = variant_figure(
        ctx, {m: _datasets(ctx, m, fs) for m, fs in variants.items()}, "dem_stiffness.png",
        lambda f: f"f = {f:g}",
        "DEM pairs at two contact stiffnesses f = k / k_paper (steady windows start at the grey "
        "lines)")
    if path is None:
        return unavailable(TITLE, missing, command)
    md = [f"Each pair again with both tests and their beds at another contact stiffness "
          f"f = k / k_paper, everything else equal (`replication.runs.dem_stiffness`, tier "
          f"`{ctx.tier}`; the tier's own f comes first); datasets `dem_<mode>_f<f>_{ctx.tier}.nc`. "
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
        for f, a in by_f.items():
            P, V = a["P_tilde"], a["V_tilde"]
            w = _widest_phase(sets[mode][f])
            est = {s: overlap.estimates(r) for s, r in tiers.run_specs(
                ctx.tables, mode, ctx.tier, stiffness_factor=f).items()}
            md.append(
                f"| {mode} | {f:g} | {P['ratio']:.3f} | {P['mean_diff_over_rms']:+.3f} | "
                f"{w['start']:.1f}-{w['end']:.1f}, {w['dP_over_rms']:+.2f} | {V['ratio']:.3f} | "
                f"{V['smoothed_rms_rel']:.3f} | {hub_gap(sets[mode][f])} | "
                f"{est['small']['bar_static']:.2%} / "
                f"{est['big']['bar_static']:.2%} | {est['small']['impact']:.2%} / "
                f"{est['big']['impact']:.2%} |")
    return Section(TITLE, "\n".join(md), (path,))
