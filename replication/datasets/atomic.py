"""Atomic writes: a reader never sees a half-written file where a finished one would be.

Every file this package writes goes through :func:`write_atomic`: a unique temporary file in the
same folder (named for this host and process), fsynced, then ``os.replace``.  A path holding a
folder, device or pipe is refused and a symlink's target is written; a full or unwritable folder
is one :class:`OutputError` line naming the path and the fix, raised before anything is
replaced.  :func:`check_output_dir` makes the same checks before any compute starts.

No folder is made that the user did not name: a dangling symlink on the path (whose missing
target folders a write would make, at the filesystem root for an absolute target) and a symlink
loop are refused; the folders of a folder path given are made, those of a file path given on
the command line are not (``make_folder=False``).  Ctrl-C while the
temporary file is written is held until the write is done (an interrupt inside netCDF's file
lock deadlocked it), then raised before the rename, so the old file stays.
"""

from __future__ import annotations

import errno
import os
import re
import shutil
import signal
import socket
import stat
import tempfile
import threading
import time
from contextlib import contextmanager
from pathlib import Path

from ..files import kind_of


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
#: A temporary file older than this, of a process this host cannot check, is left behind.
_STALE_AGE_S = 24 * 3600

def _destination(path: Path) -> Path:
    """The regular file a write to ``path`` replaces.

    A symlink is followed: its target is written (atomically), the link itself stays. Anything
    at the path that is not a regular file (a folder, a device node such as /dev/full, a named
    pipe, a socket) is refused, never replaced, and so is a dangling symlink or a loop.
    """
    check_links(path, "output")
    dest = Path(os.path.realpath(path)) if path.is_symlink() else path
    try:
        mode = dest.stat().st_mode
    except (FileNotFoundError, NotADirectoryError):  # a new file, or a file in the folder's way
        return dest
    except OSError as exc:
        raise OutputError(f"{path}: cannot be inspected ({exc.strerror}); choose another path") from None
    if not stat.S_ISREG(mode):
        kind = kind_of(mode)
        via = f" (the target of the link {path})" if dest != path else ""
        raise OutputError(f"{dest}{via}: is {kind}, which a write would destroy; give the path "
                          "of a regular file to write")
    return dest


def check_links(path: Path, what: str) -> None:
    """Refuse ``path`` when it, or a folder on its way, is a dangling symlink or a loop.

    Raises
    ------
    OutputError
        Naming the link and its target.
    """
    for link in (path, *path.parents):
        if link.is_symlink() and not link.exists():
            target = os.readlink(link)
            raise OutputError(f"{what} {path}: {link} is a symlink to {target}, which does not "
                              "exist (or loops); a write would create its folders; give an "
                              "existing folder or repair the link")


def _make_folder(folder: Path, what: str = "folder") -> None:
    check_links(folder, what)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        raise OutputError(f"{what} {folder}: a file is in the way (a folder is needed there); "
                          "give a folder path") from None
    except FileNotFoundError:
        raise OutputError(f"{what} {folder}: its folder {folder.parent} does not exist; "
                          "create it first, or give an existing folder") from None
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


@contextmanager
def _interrupt_held():
    """Hold Ctrl-C (SIGINT) inside the block; yield a list that holds True once one came.

    Only the main thread receives signals; elsewhere the block runs as it is.
    """
    came: list = []
    if threading.current_thread() is not threading.main_thread():
        yield came
        return
    previous = signal.signal(signal.SIGINT, lambda signum, frame: came.append(True))
    try:
        yield came
    finally:
        signal.signal(signal.SIGINT, previous)


def write_atomic(path: Path | str, write, *, need_bytes: int = 0,
                 make_folder: bool = True) -> Path:
    """Create ``path`` through ``write(tmp)`` on a temporary file, then a rename.

    The temporary file is unique (``tempfile.mkstemp`` in the same folder, named for this host
    and process), fsynced before the rename, and removed on any failure; temporaries that
    killed writers left are removed first (:func:`remove_stale_temporaries`). A symlink's target
    is written; a path that holds anything but a regular file is refused (:func:`_destination`).
    An existing file keeps its permission bits; a new one gets what ``open()`` would give it.
    Ctrl-C during ``write`` is held until it returns, then raised as ``KeyboardInterrupt``
    with the temporary file removed and ``path`` as it was.

    Parameters
    ----------
    path : path-like
        The file to write.
    write : callable
        ``write(tmp)`` writes the whole file at the temporary path ``tmp``.
    need_bytes : int
        About how many bytes it writes, for the full-disk message.
    make_folder : bool
        Create the file's folder (and its parents) when missing; False: a missing folder is
        refused (a path the user typed names a file, not the folders to make).

    Raises
    ------
    OutputError
        The path is a folder, device, pipe or socket, its folder cannot be made or written,
        or its device is full.
    """
    path = Path(path)
    dest = _destination(path)
    if make_folder or dest.parent.exists():  # a file there: "in the way"
        _make_folder(dest.parent)
    else:
        raise OutputError(f"{path}: its folder {dest.parent} does not exist; create it first, or "
                          "give a path in an existing folder")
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
        with _interrupt_held() as interrupted:
            write(tmp)
        if interrupted:
            raise KeyboardInterrupt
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


def write_text_atomic(path: Path | str, text: str, *, make_folder: bool = True) -> Path:
    """Write ``text`` to ``path`` atomically (:func:`write_atomic`; never half-written)."""
    data = text.encode("utf-8")
    return write_atomic(path, lambda tmp: Path(tmp).write_bytes(data), need_bytes=len(data),
                        make_folder=make_folder)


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
        It is a file, a dangling symlink or a loop (or one is on its way), it cannot be
        created or written, or has less than ``need_bytes`` free.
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
