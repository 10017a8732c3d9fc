"""The table that opens ``figures/REPORT.md``: each of the paper's claims beside what this
package measured.

One builder per claim, registered with :func:`claim` in the paper's order.  A builder reads
committed datasets only (through :class:`Sources`) and returns the measured text and the
verdict; a builder whose dataset is missing raises :class:`Missing` (``Sources.read`` does
that for it), and its row then says which dataset is missing and what produces it.  Adding a
claim, for instance for another tier or engine, is one more decorated function.

Verdicts (:data:`VERDICTS`, :func:`interval_verdict`) compare a measured value's interval
(its 95 % interval, or ``m +- 2 se`` by :func:`verdict`) with a band ``tol`` about the
prediction: *holds* when the interval lies inside the band, *misses* when it lies wholly
outside, *not resolved* otherwise (it straddles the band's edge, is unbounded, or is not
there).
"""
from __future__ import annotations

import math

import numpy as np

from replication.runs import xi_ladder
from replication.vocabulary import PAPER_STIFFNESS

from . import dem_rows
from .claim_base import (  # noqa: F401 - the face of the claims table
    BAND,
    CLAIMS,
    VERDICTS,
    Claim,
    Missing,
    Sources,
    _at_tier,
    claim,
    contains_verdict,
    interval_verdict,
    markdown,
    rows,
    verdict,
)
from .dem_rows import mode_slopes, seed_pairs  # noqa: F401 - named by the report and tests

# ---------------------------------------------------------------- the paper's claims, in order


@claim("Table I's big and small wheels are scaled twins (the same dimensionless inputs)",
       "Table I; Sec. Experiments", "python -m replication check-tables")
def _table1(src):
    from replication.tables.consistency import table1_rows, table1_worst_group_diff

    worst_ratio = max(abs(r.rel_diff) for r in table1_rows(src.tables))
    worst_group = max(table1_worst_group_diff(src.tables).values())
    return (f"largest difference of a mass or speed ratio from the scaling's: "
            f"{100 * worst_ratio:.2f} %; of a dimensionless input over the 36 combinations: "
            f"{100 * worst_group:.2f} % (the table's rounding)",
            "holds" if worst_group <= BAND else "misses")


@claim("All six best-fit slopes of <P~_b> against <P~_s> and <V~_b> against <V~_s> are within "
       "3 % of 1", "Fig. 4; Sec. Experiments", "python -m replication figure 4")
def _fig4(src):
    ds = src.read("fig4_table1_rft.nc")
    slopes = ds["slope"].values.ravel()
    text = f"RFT model: slopes {slopes.min():.4f} to {slopes.max():.4f}"
    spread = slopes
    try:
        xi = src.read("rft_xi_sensitivity.nc")
        spread = np.concatenate([slopes, xi["slope"].values.ravel()])
        f = xi["xi_factor"].values
        text += f"; {spread.min():.4f} to {spread.max():.4f} for xi from {f.min():g} to {f.max():g} x"
    except Missing:
        text += " (xi sensitivity not in the data folder)"
    tol = float(src.tables.claims.slope_tolerance)
    return text, "holds" if np.all(np.abs(spread - 1) <= tol) else "misses"


@claim("The dimensional powers of the two Pair C pairs differ by a factor of 2.45",
       "Fig. 5; Sec. Experiments", "python -m replication figure 5")
def _fig5(src):
    ds = src.read("fig5_pairC_cycles.nc")
    paper = float(src.tables.claims.fig5_power_ratio)
    ratios = [float(r) for r in ds["power_ratio"].values]
    dev = max(abs(r / paper - 1) for r in ratios)
    return (f"RFT model: {', '.join(f'{r:.3f}' for r in ratios)} (largest difference from "
            f"{paper:g}: {100 * dev:.2f} %)", "holds" if dev <= BAND else "misses")


@claim("xi = rho g xi_hat: xi proportional to g, so xi(39.2)/xi(9.8) = 4",
       "Eq. 7; Sec. Potential Extraplanetary Applications", "python -m replication figure xi")
def _eq7(src):
    name = "xi_calibration.nc" if src.tier == "quick" else f"xi_calibration_{src.tier}.nc"
    ds = src.read(name)
    g = list(ds["gravity"].values)
    j = min(range(len(g)), key=lambda i: abs(g[i] - 39.2))
    r, e = float(ds["ratio_to_ref"].values[j]), float(ds["ratio_to_ref_err"].values[j])
    f = float(ds["stiffness_factor"].values[0])
    text = f"YADE plates at f = {f:g}: {r:.2f} +- {e:.2f} (s.e.)"
    soft = verdict(r / 4.0, e / 4.0, tol=0.0)
    lim = ds.attrs.get("ladder_ratio_stiff_limit")
    if lim is None:
        return text, f"{soft} at f = {f:g}"
    lim, lim_e = float(lim), float(ds.attrs["ladder_ratio_stiff_limit_err"])
    text += f"; extrapolated to rigid grains over the stiffness ladder: {lim:.2f} +- {lim_e:.2f}"
    rigid = "consistent" if abs(lim - 4.0) <= 2 * lim_e else "inconsistent"
    return text, f"{soft} at f = {f:g}; {rigid} with 4 in the rigid limit"


def _ladder_intervals(ds, i: int) -> dict:
    """``{g: Interval}`` of xi(g)/xi(9.8) at the ladder's stiffness index ``i``."""
    from replication.dem.statistics import Interval

    g_ref = float(ds.attrs["reference_gravity_m_s2"])
    j_ref = int(np.argmin(np.abs(ds["gravity"].values - g_ref)))
    return {g: Interval(*(float(ds[k].values[i, j]) for k in (
                "ratio_to_ref", "ratio_low", "ratio_high", "ratio_dof")),
                n=(int(ds["n_seeds"].values[i, j_ref]), int(ds["n_seeds"].values[i, j])))
            for j, g in enumerate(float(v) for v in ds["gravity"].values) if j != j_ref}


def eq7_ladder(src: Sources) -> tuple[dict, object, dict]:
    """``({g: Interval}, dataset, {g: (plates held, plates wanted)})``: xi(g)/xi(9.8) at the
    paper's stiffness on the LAMMPS xi ladder (``replication.runs.xi_ladder``), its 95 %
    interval over the seeds, for each g but 9.8 whose plates are all held; the third dict
    names the gravities still short of their plates.  :class:`Missing` without the tier's
    dataset, before the ladder reaches f = 1 (the message then gives the stiffest rung so far)
    or while its g = 9.8 plates at f = 1 are short."""
    ds = src.read(f"xi_ladder_{src.tier}.nc")
    i = int(np.argmax(ds["stiffness"].values))
    f = float(ds["stiffness"].values[i])
    g_ref = float(ds.attrs["reference_gravity_m_s2"])
    if not np.isclose(f, PAPER_STIFFNESS):
        so_far = "; ".join(f"xi({g:g})/xi({g_ref:g}) {iv.text()}"
                           for g, iv in sorted(_ladder_intervals(ds, i).items(), reverse=True))
        raise Missing(f"dataset `xi_ladder_{src.tier}.nc` reaches f = {f:g} so far ({so_far}, "
                      f"95 %); its f = {PAPER_STIFFNESS:g} rung is not done")
    count = {g: xi_ladder.plates_done(ds, f, g) for g in xi_ladder.GRAVITIES}
    short = {g: n for g, n in count.items() if n[0] < n[1]}
    ref = next(g for g in count if np.isclose(g, g_ref))
    if ref in short:
        raise Missing(f"dataset `xi_ladder_{src.tier}.nc` holds {short[ref][0]} of the "
                      f"{short[ref][1]} plates at g = {g_ref:g} of its f = {f:g} rung")
    found = {g: iv for g, iv in _ladder_intervals(ds, i).items()
             if not any(np.isclose(g, x) for x in short)}
    return found, ds, short


def _eq7_ladder(src):
    found, ds, short = eq7_ladder(src)
    f = float(ds["stiffness"].values.max())
    g_ref = float(ds.attrs["reference_gravity_m_s2"])
    parts, verdicts = [], []
    for g in sorted({*found, *short}, reverse=True):
        label = f"xi({g:g})/xi({g_ref:g})"
        if g in found:
            parts.append(f"{label} {found[g].text()} (Eq. 7: {g / g_ref:.3g})")
            verdicts.append(f"{label} {contains_verdict(found[g], g / g_ref)}")
        else:
            parts.append(f"{label}: {short[g][0]} of its {short[g][1]} plates at g = {g:g} "
                         "so far")
            verdicts.append(f"{label} not measured")
    text = (f"LAMMPS plates at f = {f:g}, {len(xi_ladder.SEEDS)} seeds, 95 % "
            "interval: " + "; ".join(parts) + "; " + _size_checks(ds, verdicts))
    return text, ", ".join(verdicts)


def _size_checks(ds, verdicts: list) -> str:
    """The ladder's bed-size checks in words, each check's verdict added to ``verdicts``:
    seed 1's change of xi against the seeds' scatter, and over the seeds a check has run
    its seed mean against the main runs' and Eq. 7's ratio on its bed."""
    rel, scatter = ds["size_check_rel"].values, ds["size_check_seed_sd"].values
    if not np.isfinite(rel).all():
        return "the bed-size checks are not yet run"
    gs = ds["check_gravity"].values[::-1]
    at = " / ".join(f"{g:g}" for g in gs)
    parts = [f"bed-size checks at g = {at} (seed 1): the seeds scatter by "
             + " / ".join(f"{100 * x:.1f}" for x in scatter[::-1]) + " %"]
    for i, name in enumerate(ds["size_check"].values):
        row = ds.isel(size_check=i, check_gravity=slice(None, None, -1))
        moved = " / ".join(f"{100 * x:+.1f}" for x in rel[i, ::-1])
        beyond = bool(np.any(np.abs(rel[i]) >= scatter))
        text = f"the {name} bed moves xi by {moved} %"
        n = row["size_check_n_seeds"].values if "size_check_n_seeds" in row else [1]
        if min(n) > 1 and np.isfinite(row["size_check_to_main_low"].values).all():
            to_main = [_size_interval(row, "size_check_to_main", k) for k in range(len(gs))]
            j, g_ref = int(np.argmax(gs)), float(ds.attrs["reference_gravity_m_s2"])
            eq7 = _size_interval(row, "size_check_ratio_to_ref", j)
            label = f"xi({gs[j]:g})/xi({g_ref:g})"
            text += (f"; over {min(n)} seeds its xi is "
                     + " / ".join(iv.text() for iv in to_main)
                     + f" of the main runs', and on it {label} = {eq7.text()}")
            verdicts += [f"the {name} bed {'lowers' if iv.high < 1 else 'raises'} xi at "
                         f"g = {g:g}" for g, iv in zip(gs, to_main, strict=True)
                         if not iv.contains(1.0)]
            verdicts.append(f"{label} on the {name} bed "
                            f"{contains_verdict(eq7, gs[j] / g_ref)}")
        elif beyond:
            verdicts.append(f"the {name} bed moves xi beyond the seeds' scatter (one seed)")
        parts.append(text)
    return "; ".join(parts)


def _size_interval(row, key: str, k: int):
    """The size-check variable ``key`` and its ``_low``/``_high`` interval at gravity index
    ``k`` of ``row`` (one check), as an :class:`~replication.dem.statistics.Interval`."""
    from replication.dem.statistics import Interval

    value, low, high = (float(row[f"{key}{e}"].values[k]) for e in ("", "_low", "_high"))
    return Interval(value, low, high, math.nan, n=(int(row["size_check_n_seeds"].values[k]),))


claim("The same at the paper's contact stiffness, in the paper's engine: xi(39.2)/xi(9.8) = 4 "
      "and xi(1.62)/xi(9.8) = 0.165", "Eq. 7 (LAMMPS plates on a stiffness ladder to f = 1)",
      "python -m replication figure xi_ladder --tier paper")(_at_tier("paper", _eq7_ladder))


@claim("An Earth test predicts a wheel in another gravity through the (q, r, s) twin",
       "Eq. 8; the text after it", "python -m replication figure gravity")
def _eq8(src):
    ds = src.read("gravity_transfer_rft.nc")
    twin = ds.sel({"method": "scaled_twin"})  # "method" is also a keyword of sel
    reduced = ds.sel({"method": "reduced_weight"})
    worst = max(float(np.abs(twin[v]).max()) for v in ("P_error", "V_error", "sinkage_error"))
    sink = np.abs(reduced["sinkage_error"].values)
    return (f"RFT model: twin within {worst:.1e} of the target; the reduced-weight test "
            f"instead misses sinkage by {100 * sink.min():.0f}-{100 * sink.max():.0f} %",
            "holds" if worst <= BAND else "misses")


for _fig, _mode in (("6", "walking"), ("7", "trudging"), ("8", "skipping")):
    claim(f"The {_mode} pair (4x the gravity) collapses: the same P~(t~) and V~(t~), so "
          "big/small = 1", f"Fig. {_fig}; Sec. Potential Extraplanetary Applications",
          f"python -m replication figure {_fig} --tier {{tier}}")(dem_rows.dem_pair(_mode))
    claim(f"The same at the paper's contact stiffness, in the paper's engine ({_mode})",
          f"Fig. {_fig}; Sec. Potential Extraplanetary Applications (the paper's LAMMPS runs)",
          f"replication launch --tier paper --modes {_mode} (then figure {_fig} --tier paper)"
          )(_at_tier("paper", dem_rows.dem_overlap(_mode)))

claim("Across the three modes, the best-fit slopes of <P~_b> against <P~_s> and of <V~_b> "
      "against <V~_s> are 1", "Figs. 6-8 together; the slopes of Fig. 4 for the DEM",
      "python -m replication figure dem_overview --tier {tier}")(dem_rows.dem_slopes)
claim("The same at the paper's contact stiffness, in the paper's engine (slopes)",
      "Figs. 6-8 together (the paper's LAMMPS runs)",
      "replication launch --tier paper (then figure dem_overview --tier paper)"
      )(_at_tier("paper", dem_rows.dem_slopes))


claim("A big test that is its small test with every DEM input rescaled reproduces it, "
      "at the paper's contact stiffness",
      "Figs. 6-8; beyond the paper: the exact twin, the harness's check",
      "replication launch --tier paper --set twin=exact"
      )(_at_tier("paper", dem_rows.dem_twin))


@claim("With a drawbar pull F_d' = s q F_d the twin's outputs scale as without it (proposed)",
       "Eq. 9 (RFT); Discussion", "python -m replication figure drawbar")
def _eq9_rft(src):
    ds = src.read("drawbar_scaling.nc")
    worst = max(float(np.abs(ds[v]).max()) for v in ("P_tilde_rel_diff", "V_tilde_rel_diff"))
    return (f"RFT model, a Pair B wheel and its (1/6, 2, 3) twin up to 95 % of the stall pull: "
            f"within {worst:.1e}", "holds" if worst <= BAND else "misses")


claim("The same, in DEM: the trudging pair pulled back by F_d = F~ M g",
      "Eq. 9 (DEM); Discussion, beyond the paper",
      "python -m replication figure drawbar_dem --tier {tier}")(dem_rows.eq9_dem)
