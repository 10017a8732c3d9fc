"""What a DEM pair was run with and what it measured, summed up for tables across pairs.

Reads nothing: every function takes pair datasets (``dem_<mode>_*_<tier>.nc``, format in
:mod:`replication.dem.assemble`) already read.  What a pair was run with comes from its
dataset's own spec (so a row says what was run, not what the tables say now), read back as run
specs by :func:`stored_runs`; its measures are ``replication.dem.agreement``'s and, over the
seeds, ``replication.dem.statistics``'s.
"""
from __future__ import annotations

import math

from replication.datasets import spec_of

from . import statistics
from .agreement import CLAIM_TOLERANCE, agreement, phase_means, slope_through_origin
from .contact import ContactSpec
from .specs import BedSpec, BedWindow, EngineOptions, WheelRunSpec

QUANTITIES = ("P_tilde", "V_tilde")
#: [-] sixths of the half turn over which the hubs' heights are compared (``hub_gaps``)
GAP_PARTS = 6


def stiffness(ds) -> float:
    """The contact stiffness factor f = k used / k paper [-] of a pair, from its spec."""
    return float(spec_of(ds)["runs"]["small"]["bed"]["contact"]["stiffness_factor"])


def describe(ds) -> dict:
    """What a pair's dataset was run with, from its spec (the small test's; both tests share
    these): stiffness factor ``f``, bed depth ``depth_L`` [L], whether its beds were ``held``
    at rest, bed ``seed``, run length ``duration`` [t_tilde] and ``pull`` F_d / (M g)."""
    small = spec_of(ds)["runs"]["small"]
    bed = small["bed"]
    return {"f": bed["contact"]["stiffness_factor"], "depth_L": bed["depth_L"],
            "held": bed.get("rest_hold") is not None, "seed": bed["seed"],
            "duration": small["duration_t_tilde"],
            "pull": float(ds.attrs.get("drawbar_ratio", 0.0))}


def rest_holds(ds) -> list:
    """``[small, big]``: each test's bed hold at rest [sqrt(2 r_min / g)], ``None`` for a bed
    used as built."""
    runs = spec_of(ds)["runs"]
    return [runs[size]["bed"].get("rest_hold") for size in ("small", "big")]


def hub_gaps(ds) -> tuple[float, float]:
    """``(lowest, highest)`` of the big hub's height less the small one's, z/L, over the
    sixths of the half turn of the steady window (``agreement.phase_means``); negative: the
    big bar rides lower."""
    gaps = [r["z_over_L_big"] - r["z_over_L_small"] for r in phase_means(ds, GAP_PARTS)]
    return min(gaps), max(gaps)


def summary(ds) -> dict:
    """One pair in a row: ``describe`` and the steady measures, ``half_turns``, ``P`` and ``V``
    (``agreement``'s dicts of P_tilde and V_tilde) and ``hub_gap`` (``hub_gaps``)."""
    a = agreement(ds)
    return {**describe(ds), "half_turns": a["half_turns"], "P": a["P_tilde"],
            "V": a["V_tilde"], "hub_gap": hub_gaps(ds)}


def within_band(rows, band: float = CLAIM_TOLERANCE) -> list:
    """The ``summary`` rows whose big/small ratios of P~ and V~ are both within ``band`` of 1."""
    return [r for r in rows if abs(r["P"]["ratio"] - 1) <= band
            and abs(r["V"]["ratio"] - 1) <= band]


def slopes(agreements) -> dict:
    """``{quantity: slope}``: the least-squares slope through the origin of the big test's
    steady means against the small test's, across ``agreements`` (``agreement`` dicts)."""
    return {q: slope_through_origin([a[q]["small"] for a in agreements],
                                    [a[q]["big"] for a in agreements]) for q in QUANTITIES}


def steady_intervals(sets) -> dict:
    """``{quantity: {"small"|"big"|"ratio": Interval}}`` over one mode's seed pairs ``sets``:
    one sample per steady half turn, the means with their t-based 95 % intervals and the
    big/small ratio with Fieller's; unbounded intervals where the seeds hold a single half
    turn in all (a mean, no interval)."""
    found = {}
    for q in QUANTITIES:
        small, big = statistics.half_turn_samples(sets, q)
        try:
            found[q] = {"small": statistics.mean_interval(small),
                        "big": statistics.mean_interval(big),
                        "ratio": statistics.ratio_interval(small, big)}
        except ValueError:  # one half turn in all: a mean, no interval
            found[q] = {k: statistics.Interval(v, -math.inf, math.inf, math.nan, (small.size,))
                        for k, v in (("small", small.mean()), ("big", big.mean()),
                                     ("ratio", big.mean() / small.mean()))}
    return found


def stored_runs(ds) -> dict:
    """``{"small"|"big": WheelRunSpec}``: the run specs a pair's dataset was made from, as it
    stores them (:func:`run_from_json`), not as today's tables would make them; what a
    figure or table of the dataset reads its inputs from (stiffness, overlaps, a knob's value).
    """
    return {size: run_from_json(run) for size, run in spec_of(ds)["runs"].items()}


# Reading a run spec back from its JSON (what a dataset stores): the inverse of ``to_json``.

def bed_from_json(d: dict) -> BedSpec:
    """The ``BedSpec`` of ``BedSpec.fields_json`` (or ``to_json``) output: the fields it leaves
    out when unset come back as ``None``, the nested contact, engines and beds as their specs
    (a LAMMPS engine block names no YADE options: theirs are the defaults).

    Raises
    ------
    SpecError
        The JSON is no bed today's checks accept (an unknown field is a ``TypeError``).
    """
    d = {k: v for k, v in d.items() if k != "kind"}
    d["contact"] = ContactSpec(**d["contact"])
    d["engine"] = EngineOptions(**d["engine"])
    if "imported_from" in d:
        d["imported_from"] = EngineOptions(**d["imported_from"])
    if "scaled_from" in d:
        d["scaled_from"] = bed_from_json(d["scaled_from"])
    return BedSpec(**d)


def run_from_json(d: dict) -> WheelRunSpec:
    """The ``WheelRunSpec`` of ``WheelRunSpec.to_json`` output, e.g. a run of the spec a pair's
    dataset stores (:func:`stored_runs`): ``run_from_json(r.to_json()).to_json() ==
    r.to_json()``, so it has the run's hash and cache folder.

    Raises
    ------
    SpecError
        The JSON is no run today's checks accept (an unknown field is a ``TypeError``).
    """
    d = {k: v for k, v in d.items() if k != "kind"}
    d["bed"] = bed_from_json(d["bed"])
    d["snapshot_t_tilde"] = tuple(d["snapshot_t_tilde"])
    if d.get("window") is not None:
        d["window"] = BedWindow(**d["window"])
    return WheelRunSpec(**d)
