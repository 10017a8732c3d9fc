"""The lock of a scene's cache folder: one process runs a scene in its folder at a time.

The lock is an ``flock`` on the folder's ``.lock`` file, so it holds across processes and hosts
that share the filesystem, and it is released when its holder exits, however it ends.

Cost: one open and one ``flock`` call per check; waiting for the lock blocks until the holder
is done.
"""
from __future__ import annotations

import fcntl
import os
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def _locked(folder: Path, name: str, log):
    """Hold the folder's ``.lock`` (``flock``), waiting while another process holds it.

    The lock's file descriptor is handed to YADE too (``pass_fds``), so a YADE process whose
    launcher died (a lost Dask worker) keeps the folder locked until it exits: a relaunch waits
    instead of running a second YADE into the same folder.
    """
    fd = os.open(folder / ".lock", os.O_RDWR | os.O_CREAT, 0o644)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            log(f"waiting for {name}: another process runs it in {folder}")
            fcntl.flock(fd, fcntl.LOCK_EX)
        yield fd
    finally:
        os.close(fd)


def _is_locked(folder: Path) -> bool:
    """True while a process holds the folder's ``.lock`` (a scene running there)."""
    try:
        fd = os.open(folder / ".lock", os.O_RDONLY)
    except OSError:
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # closing releases a lock taken here
    return False
