"""Atomic writes: a reader never sees a half-written file where a finished one would be.

Every file this package writes goes through :func:`write_atomic`: a unique temporary file in the
same folder (named for this host and process), fsynced, then ``os.replace``.  A path holding a
folder, device or pipe is refused and a symlink's target is written; a full or unwritable folder
is one :class:`OutputError` line naming the path and the fix, raised before anything is
replaced.  :func:`check_output_dir` makes the same checks before any compute starts.
"""

from __future__ import annotations

import errno
import os
import re
import shutil
import socket
import stat
import tempfile
import time
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_READABLE = 0o666 & ~_umask()  # what an ordinary open() would give a new file

class OutputError(ValueError):
    """An output path that cannot take a file (a folder, a device, a pipe, unwritable, full).

    The message is one line naming the path, what is wrong and the fix; the CLI exits 2.
    """


#: The room a folder must have before a step computes anything into it.
MIN_FREE_BYTES = 64 * 2**20
_HOST = socket.gethostname().replace(".", "_") or "host"
_KINDS = ((stat.S_ISDIR, "a folder"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a named pipe"),
          (stat.S_ISSOCK, "a socket"))
#: A temporary file older than this, of a process this host cannot check, is left behind.
_STALE_AGE_S = 24 * 3600

def _destination(path: Path) -> Path:
    """The regular file a write to ``path`` replaces.

    A symlink is followed: its target is written (atomically), the link itself stays. Anything
    at the path that is not a regular file (a folder, a device node such as /dev/full, a named
    pipe, a socket) is refused, never replaced.
    """
    dest = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = dest.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):  # a new file, or a file in the folder's way
        return dest
    except OSError as exc:
        raise OutputError(f"{path}: cannot be inspected ({exc.strerror}); choose another path") from None
    if not stat.S_ISREG(mode):
        kind = next((name for test, name in _KINDS if test(mode)), "not a regular file")
        via = f" (the target of the link {path})" if dest != path else ""
        raise OutputError(f"{dest}{via}: is {kind}, which a write would destroy; give the path "
                          "of a regular file to write")
    return dest


def _make_folder(folder: Path, what: str = "folder") -> None:
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise OutputError(f"{what} {folder}: a file is in the way (a folder is needed there); "
                          "give a folder path") from None
    except OSError as exc:
        raise OutputError(f"{what} {folder}: cannot be created ({exc.strerror}); give a "
                          "writable folder") from None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # it exists, owned by another user
        return True
    return True


def remove_stale_temporaries(dest: Path) -> list[Path]:
    """Delete the temporary files that killed writers of ``dest`` left beside it.

    A temporary file is named ``.NAME.HOST.PID.XXXXXXXX.tmp``; one of this host whose process is
    gone is removed, and one of an older naming (no host and pid) once it is a day old. Those of
    other hosts (a cluster sharing the folder) are left to their own host.
    """
    pattern = re.compile(rf"^\.{re.escape(dest.name)}\.(?:(?P<host>[^.]+)\.(?P<pid>\d+)\.)?"
                         r"[^.]+\.tmp$")
    removed = []
    try:
        entries = list(os.scandir(dest.parent))
    except OSError:
        return removed
    for entry in entries:
        match = pattern.match(entry.name)
        if match is None or not entry.is_file(follow_symlinks=False):
            continue
        if match["host"] is None:
            try:
                stale = time.time() - entry.stat(follow_symlinks=False).st_mtime > _STALE_AGE_S
            except OSError:
                continue
        else:
            stale = match["host"] == _HOST and not _pid_alive(int(match["pid"]))
        if stale:
            try:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
            except OSError:
                pass
    return removed


def _fsync(path, flags=os.O_RDONLY) -> None:
    fd = os.open(path, flags)
    try:
        os.fsync(fd)
    except OSError:  # some filesystems cannot fsync a folder
        pass
    finally:
        os.close(fd)


def _write_failure(exc: BaseException, dest: Path, need_bytes: int) -> OutputError | None:
    """The one-line reason a write to ``dest`` failed, if it is the folder's fault."""
    try:
        free = shutil.disk_usage(dest.parent).free
    except OSError:
        free = None
    if (isinstance(exc, OSError) and exc.errno == errno.ENOSPC) or (
            free is not None and free < need_bytes):
        return OutputError(f"{dest}: no room left on its device ({free or 0} bytes free, about "
                           f"{need_bytes} needed); free some space or write elsewhere")
    if isinstance(exc, OSError):
        return OutputError(f"{dest}: cannot be written ({exc.strerror or exc}); choose a "
                           "writable path")
    return None


def write_atomic(path: Path | str, write, *, need_bytes: int = 0) -> Path:
    """Create ``path`` through ``write(tmp)`` on a temporary file, then a rename.

    The temporary file is unique (``tempfile.mkstemp`` in the same folder, named for this host
    and process), fsynced before the rename, and removed on any failure; temporaries that
    killed writers left are removed first (:func:`remove_stale_temporaries`). A symlink's target
    is written; a path that holds anything but a regular file is refused (:func:`_destination`).
    An existing file keeps its permission bits; a new one gets what ``open()`` would give it.

    Raises
    ------
    OutputError
        The path is a folder, device, pipe or socket, its folder cannot be made or written,
        or its device is full.
    """
    path = Path(path)
    dest = _destination(path)
    _make_folder(dest.parent)
    remove_stale_temporaries(dest)
    try:
        mode = stat.S_IMODE(dest.stat().st_mode)
    except OSError:
        mode = _READABLE
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{dest.name}.{_HOST}.{os.getpid()}.", suffix=".tmp",
                                   dir=dest.parent)
    except OSError as exc:
        raise _write_failure(exc, dest, need_bytes) from None
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, mode)  # mkstemp makes 0600; a shared data/ folder needs readers
        _fsync(tmp)
        os.replace(tmp, dest)
        _fsync(dest.parent)
    except BaseException as exc:
        Path(tmp).unlink(missing_ok=True)
        reason = _write_failure(exc, dest, need_bytes) if isinstance(exc, Exception) else None
        if reason is not None:
            raise reason from None
        raise
    return path


def write_text_atomic(path: Path | str, text: str) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`write_atomic`; never half-written)."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda tmp: Path(tmp).write_bytes(data), need_bytes=len(data))


def check_output_dir(folder: Path | str, what: str = "folder",
                     need_bytes: int = MIN_FREE_BYTES) -> Path:
    """Fail fast, before any compute: ``folder`` must be (or become) a writable folder with room.

    Parameters
    ----------
    folder : path-like
        Where results will be written; created if missing.
    what : str
        How the message names it, e.g. ``"--data-dir"``.
    need_bytes : int
        Free space required [bytes].

    Raises
    ------
    OutputError
        It is a file, cannot be created or written, or has less than ``need_bytes`` free.
    """
    folder = Path(folder)
    _make_folder(folder, what)
    try:
        fd, probe = tempfile.mkstemp(prefix=f".write-probe.{_HOST}.{os.getpid()}.", dir=folder)
    except OSError as exc:
        raise OutputError(f"{what} {folder}: not writable ({exc.strerror}); give a writable "
                          "folder") from None
    os.close(fd)
    os.unlink(probe)
    free = shutil.disk_usage(folder).free
    if free < need_bytes:
        raise OutputError(f"{what} {folder}: only {free} bytes free, {need_bytes} needed; free "
                          "some space or write elsewhere")
    return folder
