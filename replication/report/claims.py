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

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from replication.datasets import DatasetError, engine_of, read_dataset, spec_of
from replication.report.markdown import table
from replication.runs import xi_ladder
from replication.vocabulary import PAPER_STIFFNESS

#: what a verdict word means (printed under the table)
VERDICTS = {
    "holds": "the measured value's interval (its 95 % interval where one is given, else two "
             "standard errors either side) lies inside the claim's band",
    "misses": "that interval lies wholly outside the band",
    "not resolved": "the interval straddles the band's edge, is unbounded, or there is none",
    "consistent": "a claim without a band (Eq. 7): the prediction lies in the 95 % interval",
    "overlaps": "a pair's folded curves over the seeds: in every phase block the size effect's "
                "simultaneous 95 % interval lies inside one seed's s.d. either side of 0",
    "parts": "some phase block's simultaneous 95 % interval of big - small excludes 0: the "
             "sizes differ by more than the seeds do",
    "collapses": "a twin pair: no phase block's big - small exceeds what two independent seeds "
                 "differ by (Bonferroni over the blocks, 95 %)",
    "not measured": "the dataset the claim reads is not in the data folder",
}

#: [-] the band of the paper's Fig. 4 claim, used for every big/small ratio
BAND = 0.03


@dataclass(frozen=True)
class Claim:
    """One row of the claims table."""

    claim: str
    where: str
    measured: str
    verdict: str
    command: str


class Missing(Exception):
    """A dataset a claim reads is not there (or does not read back)."""


@dataclass(frozen=True)
class Sources:
    """What a claim builder may read: the data folder, the paper tables and the tier."""

    data_dir: Path
    tables: object
    tier: str

    def read(self, name: str):
        """The dataset ``name`` of the data folder; :class:`Missing` if absent or unreadable."""
        path = Path(self.data_dir) / name
        if not path.is_file():
            raise Missing(f"dataset `{name}` missing")
        try:
            return read_dataset(path)
        except DatasetError as exc:
            raise Missing(f"dataset `{name}` unreadable ({exc})") from None


@dataclass(frozen=True)
class _Builder:
    claim: str
    where: str
    command: str
    measure: Callable[[Sources], tuple[str, str]]

    def row(self, src: Sources) -> Claim:
        command = self.command.format(tier=src.tier)
        try:
            measured, verdict = self.measure(src)
        except Missing as exc:
            measured, verdict = f"{exc}; produce it with `{command}`", "not measured"
        return Claim(self.claim, self.where, measured, verdict, f"`{command}`")


#: every claim builder, in the paper's order
CLAIMS: list[_Builder] = []


def claim(text: str, where: str, command: str):
    """Register ``measure(src) -> (measured, verdict)`` as the builder of one claim row.

    ``command`` may name ``{tier}``; it is the command that reproduces the measurement.
    """
    def register(measure):
        CLAIMS.append(_Builder(text, where, command, measure))
        return measure
    return register


def rows(src: Sources) -> list[Claim]:
    """Every claim's row, in the paper's order."""
    return [b.row(src) for b in CLAIMS]


def markdown(src: Sources) -> list[str]:
    """The claims table and its legend, as Markdown lines."""
    lines = table(("claim", "where in the paper", "measured here", "verdict", "reproduce"),
                  [(c.claim, c.where, c.measured, c.verdict, c.command) for c in rows(src)])
    lines += ["", "Verdicts: " + "; ".join(f"*{k}*: {v}" for k, v in VERDICTS.items())
              + f". The band of every big/small ratio is the paper's Fig. 4 claim, "
              f"{100 * BAND:g} % about 1. The DEM rows at the paper tier take the bed seed as "
              "the unit (with one seed of a mode, the half turns); the others treat half "
              "turns as independent samples, so they may be too narrow (docs/statistics.md)."]
    return lines


def interval_verdict(iv, tol: float = BAND, centre: float = 1.0) -> str:
    """*holds* when the interval lies inside the band ``centre +- tol``, *misses* when it lies
    wholly outside, *not resolved* otherwise (or when it is unbounded)."""
    if not iv.bounded:
        return "not resolved"
    if centre - tol <= iv.low and iv.high <= centre + tol:
        return "holds"
    if iv.high < centre - tol or iv.low > centre + tol:
        return "misses"
    return "not resolved"


def verdict(m: float, se: float | None, tol: float = BAND, centre: float = 1.0) -> str:
    """*holds*, *misses* or *not resolved* for value ``m`` with standard error ``se``: the
    :func:`interval_verdict` of ``m +- 2 se``."""
    from replication.dem.statistics import Interval

    if se is None:
        return "not resolved"
    return interval_verdict(Interval(m, m - 2 * se, m + 2 * se, math.inf, ()), tol, centre)


def _at_tier(tier: str, measure):
    """``measure`` reading the datasets of ``tier`` instead of the report's."""
    return lambda src: measure(dataclasses.replace(src, tier=tier))


# ---------------------------------------------------------------- the paper's claims, in order


@claim("Table I's big and small wheels are scaled twins (the same dimensionless inputs)",
       "Table I; Sec. Experiments", "python -m replication check-tables")
def _table1(src):
    from replication.consistency import table1_rows, table1_worst_group_diff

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


def contains_verdict(iv, prediction: float) -> str:
    """*consistent* when ``prediction`` lies in the interval, *misses* when it lies outside a
    bounded one, *not resolved* when the interval is unbounded or not there."""
    if not iv.bounded:
        return "not resolved"
    return "consistent" if iv.contains(prediction) else "misses"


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


def seed_pairs(src: Sources, mode: str) -> list:
    """One pair per bed seed of ``mode`` at the tier (``replication.dem.replicates``);
    :class:`Missing` without the tier's own pair."""
    from replication.dem.replicates import seed_pairs as pairs

    try:
        return pairs(src.data_dir, mode, src.tier)
    except DatasetError:
        raise Missing(f"dataset `dem_{mode}_{src.tier}.nc` missing") from None


def _describe(iv, seeds: int, unit: str = "half turns") -> str:
    """``"<interval> over n_s/n_b <unit> of <seeds> seed(s)"``; ``unit="seeds"`` drops the
    repetition."""
    n_s, n_b = iv.n[0], iv.n[1]
    if unit == "seeds":
        return f"{iv.text()} over {n_s}/{n_b} seeds"
    return f"{iv.text()} over {n_s}/{n_b} {unit} of {seeds} seed(s)"


def _dem_pair(mode: str):
    def measure(src):
        from replication.dem.statistics import pair_intervals

        sets = seed_pairs(src, mode)
        bed = spec_of(sets[0])["runs"]["small"]["bed"]
        engine = engine_of(sets[0], "DEM")
        parts, verdicts = [], []
        try:
            intervals = pair_intervals(sets)
        except ValueError:  # one half turn of one seed: no interval
            from replication.dem.agreement import agreement

            own = agreement(sets[0])
            return (f"{engine}, tier {src.tier} (f = {bed['contact']['stiffness_factor']:g}), "
                    f"big/small: P~ {own['P_tilde']['ratio']:.2f}, V~ "
                    f"{own['V_tilde']['ratio']:.2f} (one half turn of one seed, no interval)",
                    "not resolved")
        for name, label in (("P_tilde", "P~"), ("V_tilde", "V~")):
            parts.append(f"{label} {_describe(intervals[name], len(sets))}")
            verdicts.append(f"{label} {interval_verdict(intervals[name])}")
        return (f"{engine}, tier {src.tier} (f = {bed['contact']['stiffness_factor']:g}), "
                "big/small, 95 % interval: " + "; ".join(parts) + _floor_note(sets),
                ", ".join(verdicts))
    return measure


_LABELS = (("P_tilde", "P~"), ("V_tilde", "V~"))


def _phase(j: int, blocks: int) -> str:
    """Block ``j`` of ``blocks`` as the phase it spans, ``"0.50-0.75"``."""
    return f"{j / blocks:.2f}-{(j + 1) / blocks:.2f}"


def _block_iv(test, j: int, scale: float):
    """Block ``j``'s simultaneous interval of big - small, over ``scale``, as an Interval."""
    from replication.dem.statistics import Interval

    return Interval(*(float(x[j]) / scale for x in (test.difference, test.low, test.high)),
                    test.dof, test.n)


def overlap_words(found) -> str:
    """The verdict of one quantity's overlap test (``seed_overlap.Overlap``) in words: where
    and by how much the curves part, that they overlap, or the interval that leaves it open."""
    from replication.dem import seed_overlap as so

    test, k = found.test, found.test.blocks
    if found.verdict == so.PARTS:
        where = [int(j) for j in test.parting]
        j = max(where, key=lambda i: abs(test.t[i]))
        return (f"parts: by {_block_iv(test, j, found.rms).text()} of the small RMS at phase "
                f"{_phase(j, k)} (blocks parting: "
                f"{', '.join(_phase(i, k) for i in where)}), beyond the seeds")
    bounds = test.effect_bounds
    if found.verdict == so.OVERLAPS:
        return (f"overlaps: big and small part no more than the seeds do (size effect inside "
                f"+-{so.MARGIN:g} seed s.d. in every block, widest "
                f"[{bounds[:, 0].min():.3g}, {bounds[:, 1].max():.3g}])")
    j = int(np.nanargmax(np.abs(test.t)))
    return (f"not resolved: at phase {_phase(j, k)}, nearest to parting (adjusted p "
            f"{test.family_p:.2g}), the size effect is {test.effect[j]:.3g} "
            f"[{bounds[j, 0]:.3g}, {bounds[j, 1]:.3g}] seed s.d., neither clear of 0 nor "
            f"inside +-{so.MARGIN:g}")


def _means_words(found, label: str) -> str:
    """The steady means of one quantity over the seeds: big - small over the small RMS and,
    where the small mean is resolved from 0, big/small."""
    diff = found.mean_difference
    word = contains_verdict(diff, 0.0)
    text = (f"<{label}> big - small over the small RMS {_describe(diff, 0, 'seeds')} "
            f"({'consistent with' if word == 'consistent' else word} 0)")
    if found.ratio is None:
        return text + (f", no ratio (the small mean {found.small_mean.text()} is not resolved "
                       "from 0)")
    return text + (f", big/small {found.ratio.text()} "
                   f"({interval_verdict(found.ratio)} within {100 * BAND:g} % of 1)")


def _mean_parts(found, label: str) -> str:
    """``"; <label> parts by ..."`` when the steady means' difference over the seeds excludes
    0, else nothing."""
    diff = found.mean_difference
    if not diff.bounded or diff.contains(0.0):
        return ""
    return f"; its steady mean <{label}> parts by {diff.text()} of the small RMS"


def _dem_overlap(mode: str):
    """The pair claim of ``mode`` decided over the seeds (``replication.dem.seed_overlap``);
    with one seed, the half-turn measure of :func:`_dem_pair`."""
    def measure(src):
        from replication.dem import seed_overlap as so

        sets = seed_pairs(src, mode)
        if len(sets) < 2:
            text, word = _dem_pair(mode)(src)
            return text + "; one seed: no seed-to-seed spread", word
        bed = spec_of(sets[0])["runs"]["small"]["bed"]
        found = {q: so.overlap(sets, q) for q, _ in _LABELS}
        k = found["P_tilde"].test.blocks
        curves = [f"{label} " + " / ".join(_block_iv(found[q].test, j, found[q].rms).text()
                                           for j in range(k)) for q, label in _LABELS]
        means = [_means_words(found[q], label) for q, label in _LABELS]
        text = (f"{engine_of(sets[0], 'DEM')}, tier {src.tier} "
                f"(f = {bed['contact']['stiffness_factor']:g}), {len(sets)} seeds per size, the "
                "seed the unit (pooled t, 95 %, docs/statistics.md): folded curves in "
                f"{k} blocks of the half turn, big - small over the small RMS (simultaneous): "
                + "; ".join(curves) + "; steady means: " + "; ".join(means) + _floor_note(sets))
        return text, "; ".join(f"{label} {overlap_words(found[q])}" + _mean_parts(found[q], label)
                               for q, label in _LABELS)
    return measure


def _floor_note(sets) -> str:
    """A caveat when a pair's bar comes within a grain of its bed's floor, else nothing."""
    from replication.dem import clearance

    gaps = [c.gap_grains for ds in sets for c in clearance.floor_clearance(ds).values()]
    if min(gaps) >= clearance.NEAR_FLOOR_GRAINS:
        return ""
    depth = spec_of(sets[0])["runs"]["small"]["bed"]["depth_L"]
    return (f"; the bar reaches the floor of its {depth:g} L bed (smallest gap "
            f"{max(min(gaps), 0.0):.2f} mean grain diameters), so the floor bears it, not the "
            "half-space the scaling assumes")


def slope_samples(by_mode: dict) -> str:
    """How the slopes' intervals sample each mode's steady means: ``"seeds"`` when every
    mode has two seeds or more (the seeds are independent), else ``"half turns"``."""
    return "seeds" if min(len(d) for d in by_mode.values()) >= 2 else "half turns"


def mode_slopes(src: Sources) -> dict:
    """``{quantity: Interval}``: the slopes of big against small through the origin across
    the three modes, over every seed's pair at the tier (``statistics.mode_slopes``), their
    intervals over the seeds where every mode has two or more (:func:`slope_samples`)."""
    from replication.dem.statistics import mode_slopes as slopes
    from replication.vocabulary import MODES

    by_mode = {m: seed_pairs(src, m) for m in MODES}
    return slopes(by_mode, slope_samples(by_mode))


def _dem_slopes(src):
    from replication.vocabulary import MODES

    found = mode_slopes(src)
    unit = slope_samples({m: seed_pairs(src, m) for m in MODES})
    parts = [f"{label} {found[q].text()}" for q, label in (("P_tilde", "P~"), ("V_tilde", "V~"))]
    return (f"tier {src.tier}, slopes across the three modes, 95 % interval over the {unit}: "
            + "; ".join(parts),
            ", ".join(f"{label} {interval_verdict(found[q])}"
                      for q, label in (("P_tilde", "P~"), ("V_tilde", "V~"))))


for _fig, _mode in (("6", "walking"), ("7", "trudging"), ("8", "skipping")):
    claim(f"The {_mode} pair (4x the gravity) collapses: the same P~(t~) and V~(t~), so "
          "big/small = 1", f"Fig. {_fig}; Sec. Potential Extraplanetary Applications",
          f"python -m replication figure {_fig} --tier {{tier}}")(_dem_pair(_mode))
    claim(f"The same at the paper's contact stiffness, in the paper's engine ({_mode})",
          f"Fig. {_fig}; Sec. Potential Extraplanetary Applications (the paper's LAMMPS runs)",
          f"replication launch --tier paper --modes {_mode} (then figure {_fig} --tier paper)"
          )(_at_tier("paper", _dem_overlap(_mode)))

claim("Across the three modes, the best-fit slopes of <P~_b> against <P~_s> and of <V~_b> "
      "against <V~_s> are 1", "Figs. 6-8 together; the slopes of Fig. 4 for the DEM",
      "python -m replication figure dem_overview --tier {tier}")(_dem_slopes)
claim("The same at the paper's contact stiffness, in the paper's engine (slopes)",
      "Figs. 6-8 together (the paper's LAMMPS runs)",
      "replication launch --tier paper (then figure dem_overview --tier paper)"
      )(_at_tier("paper", _dem_slopes))


def _dem_twin(src):
    """Each mode's exact twin pair against its small test, in units of the seeds' spread."""
    from replication.dem.knobs import dataset_path
    from replication.dem.twin_check import twin_parting
    from replication.vocabulary import MODES

    parts, verdicts, seeds = [], [], 0
    for mode in MODES:
        name = dataset_path(src.data_dir, mode, src.tier, twin="exact").name
        if not (Path(src.data_dir) / name).is_file():
            continue
        twin, pairs = src.read(name), seed_pairs(src, mode)
        seeds = len(pairs)
        for q, label in (("P_tilde", "P~"), ("V_tilde", "V~")):
            r = twin_parting(twin, pairs, q)
            verdicts.append(f"{mode} {label} {r.verdict}")
            parts.append(f"{mode} {label}: largest block {np.max(np.abs(r.effect)):.2g} seed "
                         f"s.d. (adjusted p {r.family_p:.2g}), steady mean {r.mean_effect:+.2g} "
                         f"seed s.d. ({r.mean_over_rms:+.2g} of the small RMS)")
    if not parts:
        raise Missing(f"datasets `dem_<mode>_twin_{src.tier}.nc` missing")
    return (f"LAMMPS, the twin's big test against its small test, in units of one seed's s.d. "
            f"over {seeds} seeds (pooled t, 95 %, docs/statistics.md): " + "; ".join(parts),
            ", ".join(verdicts))


claim("A big test that is its small test with every DEM input rescaled reproduces it",
      "Figs. 6-8; beyond the paper: the exact twin, the harness's check",
      "replication launch --tier paper --set twin=exact (then report)"
      )(_at_tier("paper", _dem_twin))


@claim("With a drawbar pull F_d' = s q F_d the twin's outputs scale as without it (proposed)",
       "Eq. 9 (RFT); Discussion", "python -m replication figure drawbar")
def _eq9_rft(src):
    ds = src.read("drawbar_scaling.nc")
    worst = max(float(np.abs(ds[v]).max()) for v in ("P_tilde_rel_diff", "V_tilde_rel_diff"))
    return (f"RFT model, a Pair B wheel and its (1/6, 2, 3) twin up to 95 % of the stall pull: "
            f"within {worst:.1e}", "holds" if worst <= BAND else "misses")


@claim("The same, in DEM: the trudging pair pulled back by F_d = F~ M g",
       "Eq. 9 (DEM); Discussion, beyond the paper", "python -m replication figure drawbar_dem --tier {tier}")
def _eq9_dem(src):
    from replication.dem.agreement import agreement

    paths = sorted(Path(src.data_dir).glob(f"dem_trudging_pull*_{src.tier}.nc"))
    if not paths:
        raise Missing(f"datasets `dem_trudging_pull<F~>_{src.tier}.nc` missing")
    parts = []
    for path in paths:
        ds = src.read(path.name)
        a = agreement(ds)
        parts.append(f"F~ = {float(ds.attrs.get('drawbar_ratio', float('nan'))):g}: "
                     f"P~ {a['P_tilde']['ratio']:.2f}, V~ {a['V_tilde']['ratio']:.2f}")
    return "big/small over one half turn, one seed: " + "; ".join(parts), "not resolved"
