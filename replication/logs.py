"""Logging of this package: stdlib :mod:`logging` under the logger ``"replication"``.

Library code logs through ``logging.getLogger(__name__)`` (or a step's ``ctx.log``, which is
:data:`info` unless a caller passes its own) and configures nothing; the command line calls
:func:`configure` once, which sends the package's records to stderr with a timestamp::

    2026-12-17 08:43:05 INFO    reused data/fig4_table1_rft.nc

``-q`` shows warnings only (no "reused"/"computed" lines, no progress lines), ``-v`` adds debug
records.  Other libraries' loggers (dask, matplotlib) are left as they are.
"""

from __future__ import annotations

import logging
import sys

LOGGER = logging.getLogger("replication")
FORMAT = "%(asctime)s %(levelname)-7s %(message)s"
DATE_FORMAT = "%Y-%m-%d %H:%M:%S"
#: Level by verbosity: -q gives -1, nothing 0, -v 1 (and more: still debug).
LEVELS = {-1: logging.WARNING, 0: logging.INFO, 1: logging.DEBUG}


def info(message: str) -> None:
    """Log one line at INFO on the package's logger (the default ``log`` of a pipeline step)."""
    LOGGER.info(message)


class _Stderr(logging.StreamHandler):
    """A handler that writes to whatever ``sys.stderr`` is at the time of each record."""

    def __init__(self):
        super().__init__(sys.stderr)

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value):  # StreamHandler.__init__ assigns it; the property decides
        pass


def configure(verbosity: int = 0) -> logging.Handler:
    """Send the package's log records to stderr, with timestamps, at the level of ``verbosity``.

    Parameters
    ----------
    verbosity : int
        ``-1`` warnings only (``-q``), ``0`` info (default), ``1`` or more debug (``-v``).

    Returns
    -------
    logging.Handler
        The handler installed (a second call replaces the first one's).
    """
    level = LEVELS[max(-1, min(1, int(verbosity)))]
    for handler in [h for h in LOGGER.handlers if isinstance(h, _Stderr)]:
        LOGGER.removeHandler(handler)
    handler = _Stderr()
    handler.setFormatter(logging.Formatter(FORMAT, DATE_FORMAT))
    LOGGER.addHandler(handler)
    LOGGER.setLevel(level)
    return handler
