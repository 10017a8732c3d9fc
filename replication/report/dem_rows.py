"""The measures of the claims table's DEM rows (Figs. 6-8, the exact twin, Eq. 9 in DEM):
each reads the pairs of a mode over their bed seeds and returns the measured text and the
verdict; :mod:`replication.report.claims` registers them in the paper's order.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from replication.datasets import DatasetError, engine_of, spec_of

from .claim_base import BAND, Missing, Sources, contains_verdict, interval_verdict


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


def dem_pair(mode: str):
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


def dem_overlap(mode: str):
    """The pair claim of ``mode`` decided over the seeds (``replication.dem.seed_overlap``);
    with one seed, the half-turn measure of :func:`dem_pair`."""
    def measure(src):
        from replication.dem import seed_overlap as so

        sets = seed_pairs(src, mode)
        if len(sets) < 2:
            text, word = dem_pair(mode)(src)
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


def dem_slopes(src):
    from replication.vocabulary import MODES

    found = mode_slopes(src)
    unit = slope_samples({m: seed_pairs(src, m) for m in MODES})
    parts = [f"{label} {found[q].text()}" for q, label in (("P_tilde", "P~"), ("V_tilde", "V~"))]
    return (f"tier {src.tier}, slopes across the three modes, 95 % interval over the {unit}: "
            + "; ".join(parts),
            ", ".join(f"{label} {interval_verdict(found[q])}"
                      for q, label in (("P_tilde", "P~"), ("V_tilde", "V~"))))


def dem_twin(src):
    """Each mode's exact twin pairs against their small tests, in units of the seeds' spread,
    and the share of the paper pair's parting they keep (``replication.dem.parting_share``)."""
    from replication.dem.parting_share import parting_share
    from replication.dem.twin_check import twin_parting
    from replication.dem.variants import STUDIES
    from replication.vocabulary import MODES

    parts, verdicts = [], []
    declared = [v for v in STUDIES["twin"].variants if v.get("twin") == "exact"]
    for mode in MODES:
        names = [v.path(src.data_dir, src.tier).name for v in declared if v.mode == mode]
        twins = [src.read(n) for n in names if (Path(src.data_dir) / n).is_file()]
        if not twins:
            continue
        pairs = seed_pairs(src, mode)
        for q, label in (("P_tilde", "P~"), ("V_tilde", "V~")):
            r = twin_parting(twins, pairs, q)
            share = parting_share(pairs, twins, q, "exact")
            verdicts.append(f"{mode} {label} {r.verdict}")
            parts.append(f"{mode} {label} ({len(pairs)} seeds, {len(twins)} twin pair(s)): "
                         "largest block "
                         f"{np.max(np.abs(r.effect)):.2g} seed s.d. (adjusted p "
                         f"{r.family_p:.2g}), steady mean {r.mean_effect:+.2g} seed s.d. "
                         f"({r.mean_over_rms:+.2g} of the small RMS); share of the paper "
                         f"pair's parting {share.at_block.text(2)} in its widest quarter")
    if not parts:
        raise Missing(f"datasets `dem_<mode>_twin_{src.tier}.nc` missing")
    return ("LAMMPS, the twin's big test against its small test, in units of one seed's s.d. "
            "of the mode's seeds (pooled t, 95 %, docs/statistics.md); the share 0 under an "
            "error-free harness, bounded below 1 only once the twin rules out a harness error "
            "as large as the parting (docs/dem_twin.md#what-parts-the-pairs): "
            + "; ".join(parts), ", ".join(verdicts))


def eq9_dem(src):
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
