"""The DEM pairs run longer than their tier, beside the tier's pair: a half turn's mean scatters.

Reads ``data/dem_<mode>_<tier>.nc`` (Figs. 6-8) and ``dem_<mode>_t<d>_<tier>.nc`` (made by
:mod:`replication.runs.dem_pairs`, the study ``duration``); runs nothing.  Per mode and run
length: the steady means and big/small ratios over the whole steady window
(``replication.dem.agreement``), the same for each of its half turns
(``agreement.half_turn_means``), and how far the longer runs' curves depart from the tier's over
the time both cover (same beds, same inputs: a deterministic engine repeats them until the
tier's run ends).
"""
from __future__ import annotations

import numpy as np

from replication.context import Section
from replication.dem import tiers
from replication.dem.agreement import (
    CLAIM_TOLERANCE,
    TRANSIENT_T_TILDE,
    departure,
    half_turn_means,
    half_turns_needed,
)
from replication.figures.dem_pair_figure import HUB_GAP_WORDS, hub_gap
from replication.figures.dem_study import StudyFigure

#: [-] the tolerance of the pairs' claim
TOLERANCE = CLAIM_TOLERANCE


def _ratios(rows, name) -> str:
    return ", ".join(f"{r[f'{name}_ratio']:.3f}" for r in rows)


def _intro(ctx, command: str, names: str) -> str:
    return (f"Each pair again over a longer run, both tests on the same beds, everything else "
            f"equal (`replication.runs.dem_pairs`, tier `{ctx.tier}`; the tier's own run length "
            f"comes first); datasets {names}. Reproduce: `{command}`. The steady "
            "window is the last whole half turns after the transient "
            "(`replication.dem.agreement`); per half turn: the big/small ratio of the means over "
            "each of its half turns, in time order (`agreement.half_turn_means`); their spread "
            "is the scatter of a one-half-turn mean on one pair of beds. Departure: the largest "
            "|P~_long - P~_tier| over the tier run's RMS on the samples both hold, small / big, "
            "and the first t~ where it exceeds 1e-6 (an engine that repeats itself gives 0 and "
            f"none). Hub gap: {HUB_GAP_WORDS}.")


def _table(ctx, sets, agr) -> list[str]:
    md = ["| mode | run t~ | window t~ | half turns | P~ big/small | per half turn | "
          "V~ big/small | per half turn | hub gap | departure from the tier's run: small, big |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    per_half_turn = {}
    for mode, by_d in agr.items():
        own = next(iter(sets[mode].values()))
        for v, a in by_d.items():
            ds, d = sets[mode][v], v.get("duration_t_tilde")
            rows = per_half_turn[mode, d] = half_turn_means(ds)
            if ds is own:
                dep = "(the tier's run)"
            else:
                parts = []
                for size in tiers.SIZES:
                    gap, t0 = departure(own, ds, size)
                    parts.append(f"{gap:.2g}" + (f" from t~ {t0:.2f}" if np.isfinite(t0) else ""))
                dep = ", ".join(parts)
            w0, w1 = a["window"]
            md.append(f"| {mode} | {d:g} | {w0:.1f}-{w1:.1f} | {a['half_turns']} | "
                      f"{a['P_tilde']['ratio']:.3f} | {_ratios(rows, 'P_tilde')} | "
                      f"{a['V_tilde']['ratio']:.3f} | {_ratios(rows, 'V_tilde')} | {hub_gap(ds)} | "
                      f"{dep} |")
    return md + ["", *_cost_of_the_claim(sets, agr, per_half_turn)]


FIGURE = StudyFigure(
    "duration", lambda v: f"{v.get('duration_t_tilde'):g} t~",
    "DEM pairs over the tier's run length and longer (steady windows start at the grey lines)",
    _intro, _table)


def plot(ctx) -> Section:
    """Draw ``figures/dem_duration.png`` and return its report section."""
    return FIGURE.section(ctx)


def _cost_of_the_claim(sets, agr, per_half_turn) -> list[str]:
    """Report lines: from the runs with two or more half turns, how many half turns (and how
    much run time) a big/small ratio known to ``TOLERANCE`` takes (``half_turns_needed``).

    ``per_half_turn[mode, d]`` holds ``half_turn_means`` of the run of length ``d``."""
    md = [f"What a ratio known to {TOLERANCE * 100:g} % costs, from the scatter of the half turns above "
          "(`agreement.half_turns_needed`: half turns taken as independent, so a lower bound; "
          "an s.d. from two half turns is itself uncertain by about 70 %): the standard error "
          "of the window's ratio, the half turns for a standard error of "
          f"{TOLERANCE * 100:g} %, the run length that holds them after the transient, and its wall "
          "time at this run's measured rate, both tests side by side on two cores.", "",
          "| mode | run t~ | quantity | half turns | s.d. of a half turn's ratio | standard error "
          f"| half turns for {TOLERANCE * 100:g} % | run t~ | wall time |", "|---|---|---|---|---|---|---|---|---|"]
    rows = 0
    for mode, by_d in agr.items():
        for v, a in by_d.items():
            if a["half_turns"] < 2:
                continue
            ds, d = sets[mode][v], v.get("duration_t_tilde")
            rate = max(float(ds["run_wall_time"].sel(size=s)) / d for s in tiers.SIZES)
            for name in ("P_tilde", "V_tilde"):
                n = half_turns_needed([r[f"{name}_ratio"] for r in per_half_turn[mode, d]],
                                      TOLERANCE)
                t_run = TRANSIENT_T_TILDE.get(mode, 0.0) + n["needed"] * a["T_half"]
                md.append(f"| {mode} | {d:g} | {name} | {n['k']} | {n['sd']:.3f} | "
                          f"{n['standard_error']:.3f} | {n['needed']} | {t_run:.0f} | "
                          f"{_duration(rate * t_run)} |")
                rows += 1
    return md if rows else []


def _duration(seconds: float) -> str:
    hours = seconds / 3600.0
    return f"{hours:.1f} h" if hours < 48 else f"{hours / 24:.0f} days"
