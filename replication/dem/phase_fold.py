"""The time-resolved claim of Figs. 6-8 over the seeds: where the folded curves part.

The paper's claim for its DEM pairs is a "strong overlap" of P~(t~) and V~(t~), not only of
their means.  Per mode, each seed's steady half turns are folded onto one half turn
(``replication.dem.agreement.phase_means``); the mean over the seeds of each seed's phase
means, with the seeds' standard deviation, is ``replication.dem.statistics.phase_curves``.  The
parting, (big - small) over the pooled seed s.d., says where the two tests differ by more than
two beds of one test do.
"""
from __future__ import annotations

import math

import numpy as np

from .agreement import phase_means, steady_window
from .statistics import phase_curves

#: [-] blocks per half turn, as in the tables of each pair's section
PARTS = 12
#: [-] |parting| beyond which the curves part by more than the seeds spread
PARTING = 2.0
#: [-] the relative shortfall of a steady window still counted as one whole half turn
#: (round-off of the window's ends)
WHOLE = 1e-9


def whole_half_turn(ds) -> bool:
    """Whether the steady window of ``ds`` holds at least one whole half turn (a smoke run's
    does not, and folding part of a half turn leaves blocks without samples)."""
    start, end, _, T_half = steady_window(ds)
    return end - start >= T_half * (1 - WHOLE)


def fold(sets) -> dict | None:
    """The folded curves of one mode's seed pairs ``sets`` (one pair per seed), or ``None``
    when no pair's steady window holds a whole half turn.

    Returns
    -------
    dict or None
        ``seeds`` (how many pairs were folded), ``half_turns`` (steady half turns over all of
        them), ``mean`` (the ``phase_curves`` rows, :data:`PARTS` blocks) and ``each`` (every
        pair's ``phase_means`` rows).
    """
    sets = [ds for ds in sets if whole_half_turn(ds)]
    if not sets:
        return None
    return {"seeds": len(sets), "half_turns": sum(steady_window(ds)[2] for ds in sets),
            "mean": phase_curves(sets, PARTS), "each": [phase_means(ds, PARTS) for ds in sets]}


def widest_parting(rows, quantity: str) -> tuple[float, float, int]:
    """``(parting, phase, count)``: the parting of largest magnitude over the rows, the phase
    where it is, and how many rows part by more than :data:`PARTING`; NaN and 0 with one
    seed."""
    parting = np.array([r[f"{quantity}_parting"] for r in rows])
    if not np.isfinite(parting).any():
        return math.nan, math.nan, 0
    j = int(np.nanargmax(np.abs(parting)))
    return float(parting[j]), rows[j]["phase"], int(np.sum(np.abs(parting) > PARTING))
