"""Load ``paper_tables.yaml``: validate every field and convert to SI, once.

The YAML holds the paper's numbers in the paper's units (cm, deg/s, mm); everything returned here
is SI (m, kg, s, rad). A malformed file stops with one :class:`TablesError` whose message names the
YAML path, the offending value and what was expected, e.g.::

    experiments.B.masses[1][0]: must be > 0 kg, got -3

Examples
--------
>>> from replication.tables import load_tables
>>> t = load_tables()
>>> t.experiments["A"].L_big            # m
0.125
"""

from __future__ import annotations

from pathlib import Path

from ..resources import ResourceMissing, tables_path
from .blocks import (
    CM,
    DEG,
    DEM_ENGINES,
    DEM_MODE_CHOICES,
    DEM_MODES,
    DEM_TIERS,
    EXPECTED_UNITS,
    MAX_DT_FACTOR,
    MM,
    SHAPES,
    parse_tables,
)
from .consistency import check_scaling
from .fields import MAX_MAGNITUDE, MIN_MAGNITUDE, TOP, TablesError
from .reader import MAX_YAML_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES, MAX_YAML_SCALAR, read_yaml
from .records import (
    Apparatus,
    Claims,
    Dem,
    DemInputs,
    DemMaterial,
    DemPair,
    DemPairFactors,
    DemTier,
    ExperimentCounts,
    ExperimentPair,
    LugWheel,
    Modelling,
    PaperTables,
)

__all__ = [
    "CM", "DEG", "DEM_ENGINES", "DEM_MODE_CHOICES", "DEM_MODES", "DEM_TIERS", "EXPECTED_UNITS",
    "MAX_DT_FACTOR", "MAX_MAGNITUDE", "MAX_YAML_BYTES", "MAX_YAML_DEPTH", "MAX_YAML_NODES",
    "MAX_YAML_SCALAR", "MIN_MAGNITUDE", "MM", "SHAPES", "TOP", "Apparatus", "Claims", "Dem",
    "DemInputs", "DemMaterial", "DemPair", "DemPairFactors", "DemTier", "ExperimentCounts",
    "ExperimentPair", "LugWheel", "Modelling", "PaperTables", "TablesError", "load_tables",
    "parse_tables", "read_yaml",
]


def load_tables(path: Path | str | None = None) -> PaperTables:
    """Read, validate and convert ``paper_tables.yaml`` (the shipped one by default).

    Parameters
    ----------
    path : path-like, optional
        The YAML file; defaults to the shipped ``paper_tables.yaml``
        (:func:`replication.resources.tables_path`: the checkout's, or the wheel's copy).

    Returns
    -------
    PaperTables
        Frozen dataclasses in SI units.

    Raises
    ------
    TablesError
        One line naming the YAML path, the value and what was expected; also for a table
        whose scaled pairs depart from the scaling beyond the paper's rounding
        (:func:`replication.tables.consistency.check_scaling`).
    """
    if path is None:
        try:
            path = tables_path()
        except ResourceMissing as exc:
            raise TablesError(str(exc)) from None
    return check_scaling(parse_tables(read_yaml(path), path))
