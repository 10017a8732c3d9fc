"""The one seam through which independent runs are executed.

Local worker processes by default (two here: one per core, since two single-thread runs use the
cores better than one two-thread run); a Dask distributed cluster when a scheduler address is
given. Both are ``concurrent.futures.Executor``-shaped (``submit``, ``map``, ``shutdown``).
"""

from __future__ import annotations

import os
from concurrent.futures import Executor, ProcessPoolExecutor

DEFAULT_WORKERS = 2


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """Return an executor for independent runs.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default 2, at most the CPU count). Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask distributed scheduler, e.g. ``"tcp://10.0.0.5:8786"``.

    Returns
    -------
    concurrent.futures.Executor
    """
    if scheduler:
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - dask is a declared dependency
            raise RuntimeError(
                "--scheduler needs dask.distributed: pip install 'dask[distributed]'"
            ) from exc
        return Client(scheduler).get_executor()
    if workers is None:
        workers = min(DEFAULT_WORKERS, os.cpu_count() or 1)
    if workers < 1:
        raise ValueError(f"workers: must be >= 1, got {workers!r}")
    return ProcessPoolExecutor(max_workers=workers)
