"""The pieces of the claims table: a row, its builder registry, the sources it reads and the
verdict words (:mod:`replication.report.claims` registers the rows, in the paper's order).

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

from replication.datasets import DatasetError, read_dataset
from replication.report.markdown import table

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


def contains_verdict(iv, prediction: float) -> str:
    """*consistent* when ``prediction`` lies in the interval, *misses* when it lies outside a
    bounded one, *not resolved* when the interval is unbounded or not there."""
    if not iv.bounded:
        return "not resolved"
    return "consistent" if iv.contains(prediction) else "misses"
