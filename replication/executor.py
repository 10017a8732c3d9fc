"""The one seam through which independent runs are executed.

Local worker processes by default (two here: one per core, since two single-thread runs use the
cores better than one two-thread run); a Dask distributed cluster when a scheduler address is
given. Both are ``concurrent.futures.Executor``-shaped (``submit``, ``map``, ``shutdown``), so a
sweep is written once: it submits top-level functions with picklable arguments and reads back
what they return (for a DEM scene, the path of its finished result).

On a cluster the workers write into the data folder the host names, by its absolute path: that
folder must be on a filesystem every worker and the host see (NFS, Lustre, ...), and each worker
needs this package and the ``yade`` executable installed.  See docs/cluster.md.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, Future, ProcessPoolExecutor

_LOG = logging.getLogger(__name__)

DEFAULT_WORKERS = 2
#: Seconds to wait for a Dask scheduler to answer before giving up.
CONNECT_TIMEOUT_S = 20
#: The extra that brings Dask (``pip install 'granular-scaling-replication[cluster]'``).
CLUSTER_EXTRA = "granular-scaling-replication[cluster]"


class ExecutorError(ValueError):
    """Bad executor options (workers, scheduler address) or no scheduler there; one line."""


class DaskExecutor(Executor):
    """A ``concurrent.futures`` view of a Dask ``distributed.Client`` that owns the client.

    Tasks are submitted with ``pure=False``: two submissions of the same function and arguments
    (e.g. a rerun with ``--force``) both run, instead of Dask reusing a result it holds.

    Parameters
    ----------
    client : distributed.Client
        A connected client; closed by :meth:`shutdown`.
    """

    def __init__(self, client):
        self.client = client
        self._executor = client.get_executor(pure=False)

    @property
    def address(self) -> str:
        """The scheduler's address, e.g. ``"tcp://127.0.0.1:8786"``."""
        return self.client.scheduler.address

    def submit(self, fn, /, *args, **kwargs) -> Future:
        """Run ``fn(*args, **kwargs)`` on a worker; return a ``concurrent.futures.Future``."""
        return self._executor.submit(fn, *args, **kwargs)

    def shutdown(self, wait: bool = True, *, cancel_futures: bool = False) -> None:
        """Stop accepting work, optionally wait for what runs, and close the client."""
        self._executor.shutdown(wait=wait and not cancel_futures)
        self.client.close()


def _check_address(scheduler: str) -> str:
    address = scheduler.strip()
    rest = address.split("://", 1)[-1]
    host, _, port = rest.rpartition(":")
    if not host or not port.isdigit():
        raise ExecutorError(f"scheduler: {scheduler!r} is not an address like tcp://HOST:PORT "
                         "(the one `dask scheduler` prints, default port 8786)")
    return address


def make_executor(workers: int | None = None, scheduler: str | None = None) -> Executor:
    """Return an executor for independent runs.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default 2, at most the CPU count). Ignored with ``scheduler``.
    scheduler : str, optional
        Address of a Dask distributed scheduler, e.g. ``"tcp://10.0.0.5:8786"``; the runs go
        to its workers, which must see the data folder at the same path (shared filesystem).

    Returns
    -------
    concurrent.futures.Executor
        A ``ProcessPoolExecutor`` or a :class:`DaskExecutor`; call ``shutdown()`` when done.

    Raises
    ------
    ExecutorError
        ``workers`` below 1, a malformed ``scheduler`` address, no scheduler answering there, or
        Dask not installed (it comes with the ``cluster`` extra).
    """
    if scheduler:
        address = _check_address(scheduler)
        try:
            from distributed import Client
        except ImportError:
            raise ExecutorError(f"scheduler: --scheduler needs Dask, which is not installed; "
                                f"pip install '{CLUSTER_EXTRA}'") from None
        try:
            client = Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError) as exc:
            raise ExecutorError(f"scheduler: no Dask scheduler answered at {address!r} within "
                             f"{CONNECT_TIMEOUT_S} s ({exc}); start one with `dask scheduler` "
                             "and its workers with `dask worker ADDRESS`") from None
        workers_now = len(client.scheduler_info().get("workers", {}))
        _LOG.info(f"connected to the Dask scheduler at {address} ({workers_now} workers now); "
                  f"dashboard: {client.dashboard_link}")
        return DaskExecutor(client)
    return ProcessPoolExecutor(max_workers=check_workers(workers))


def check_workers(workers: int | None) -> int:
    """The number of local worker processes: ``workers``, or the default (2, at most the CPUs).

    Raises
    ------
    ExecutorError
        ``workers`` is not a whole number from 1 to the CPU count.
    """
    cpus = os.cpu_count() or 1
    if workers is None:
        return min(DEFAULT_WORKERS, cpus)
    if isinstance(workers, bool) or not isinstance(workers, int) or not 1 <= workers <= cpus:
        raise ExecutorError(f"workers: must be a whole number from 1 to the {cpus} CPUs here, got "
                            f"{workers!r}; more processes than cores only share them")
    return workers


def map_runs(executor: Executor | None, fn: Callable, *iterables: Iterable) -> list:
    """``[fn(*args) for args in zip(*iterables)]``, on ``executor`` if one is given.

    Parameters
    ----------
    executor : concurrent.futures.Executor or None
        Where the calls go; ``None`` runs them one after another in this process.
    fn : callable
        A module-level function (it is pickled to reach another process).
    *iterables
        Its arguments, as for the builtin ``map``.

    Returns
    -------
    list
        The results, in the order of the arguments.
    """
    if executor is None:
        return list(map(fn, *iterables))
    return list(executor.map(fn, *iterables))
