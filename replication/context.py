"""What every pipeline step receives (:class:`RunContext`) and returns to the report (:class:`Section`)."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor
from dataclasses import dataclass, field
from pathlib import Path

from . import logs
from .tables import PaperTables
from .vocabulary import TIERS


@dataclass(frozen=True)
class RunContext:
    """Settings shared by the steps that produce datasets and draw figures.

    Attributes
    ----------
    tier : str
        Numerical tier, one of "smoke", "quick", "paper".
    force : bool
        Recompute even when a dataset with the same spec hash exists.
    data_dir, fig_dir : pathlib.Path
        Where datasets and figures go.
    tables : PaperTables
        The validated paper tables.
    executor : concurrent.futures.Executor or None
        Where independent runs go (``replication.executor.make_executor``: local processes, or
        a Dask cluster's workers sharing ``data_dir``); ``None``: DEM sweeps start two local
        processes of their own, other runs go one after another in this process.
    log : callable
        Receives one-line messages ("reused ...", "computed ..."); default: INFO records of
        the ``replication`` logger (:mod:`replication.logs`).
    progress : bool
        Report the progress of DEM sweeps: bars on a terminal, plain lines in the log otherwise
        (``replication.dem.runner.SweepProgress``).
    """

    tier: str
    force: bool
    data_dir: Path
    fig_dir: Path
    tables: PaperTables
    executor: Executor | None = None
    log: Callable[[str], None] = field(default=logs.info)
    progress: bool = False

    def __post_init__(self):
        if self.tier not in TIERS:
            raise ValueError(f"tier: must be one of {list(TIERS)}, got {self.tier!r}")


@dataclass(frozen=True)
class Section:
    """One section of ``figures/REPORT.md``: a title, its markdown body and the figures it shows.

    ``key`` names the pipeline step that drew it (``replication.pipeline.STEPS``); the report
    template (``replication.report.template``) places a section by its key.
    """

    title: str
    markdown: str
    figures: tuple[Path, ...] = ()
    key: str = ""
