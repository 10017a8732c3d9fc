"""Reading a file the user names without blocking on it: only a regular file is read.

``open()`` on a named pipe waits for a writer, and a read of a character device (``/dev/zero``)
never ends, so a pipe given as ``--plan``, as the tables or as a ``.nc`` of the data folder
hung the command.  :func:`read_regular` opens without waiting, looks at what it opened, and
reads only a regular file.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

#: What a path that is not a regular file holds, by its mode.
KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
         (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe"),
         (stat.S_ISSOCK, "a socket"))


def kind_of(mode: int) -> str:
    """What a file of ``mode`` is, in words ("a named pipe"; "a regular file")."""
    if stat.S_ISREG(mode):
        return "a regular file"
    return next((name for test, name in KINDS if test(mode)), "not a regular file")


class NotRegularFile(OSError):
    """A path that holds something other than a regular file; ``strerror`` says what."""


def not_regular(path: Path | str) -> str | None:
    """What ``path`` is when it exists and is not a regular file (following links), else None."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    return None if stat.S_ISREG(mode) else kind_of(mode)


def read_regular(path: Path | str, limit: int) -> bytes:
    """Up to ``limit + 1`` bytes of the regular file at ``path`` (one more tells it is longer).

    Raises
    ------
    NotRegularFile
        ``path`` is a folder, pipe, device or socket (``strerror``: "a named pipe, not a
        regular file").
    OSError
        It cannot be opened or read.
    """
    fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)  # a pipe opens at once, without a writer
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotRegularFile(errno.EINVAL, f"{kind_of(mode)}, not a regular file", str(path))
        os.set_blocking(fd, True)
        chunks, size = [], 0
        while size <= limit:
            chunk = os.read(fd, limit + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)
