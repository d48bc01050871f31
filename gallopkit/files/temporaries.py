"""Temporary files beside their destination, stale ones removed, and a lock per folder: a file
appears whole or not at all, and two runs do not write one folder at once."""
from __future__ import annotations

import os
import re
import shutil
import socket
import tempfile
from contextlib import contextmanager
from pathlib import Path

# --- temporary files ---------------------------------------------------------------------
#: ``.<target>.gallopkit-<host>-<pid>-<random>.tmp`` (or ``.old``): recognisable, so that a
#: later run removes those of processes that are no longer alive, and only those.
_TEMPORARY = re.compile(r"^\.(?P<name>.+)\.gallopkit-(?P<host>[A-Za-z0-9]*)-(?P<pid>\d+)-[A-Za-z0-9_]*\.(?:tmp|old)$")


def _host() -> str:
    return re.sub(r"[^A-Za-z0-9]", "", socket.gethostname())[:40]


def temporary_prefix(name: str) -> str:
    """Name prefix of this process's temporary files for the target `name`."""
    return f".{name}.gallopkit-{_host()}-{os.getpid()}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True


def remove_stale(folder, name: str | None = None) -> list[Path]:
    """Remove what killed gallopkit processes of this host left in `folder`: their
    temporary files and folders (all, or those of the target `name`). Those of live
    processes (a concurrent run) stay, and so does anything gallopkit did not name."""
    host, removed = _host(), []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for e in entries:
        m = _TEMPORARY.match(e.name)
        if not m or m["host"] != host or (name is not None and m["name"] != name) or _alive(int(m["pid"])):
            continue
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(e.path)
            else:
                os.unlink(e.path)
            removed.append(Path(e.path))
        except OSError:
            pass
    return removed


def _publishable_mode(path, directory: bool = False) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(path, (0o777 if directory else 0o666) & ~umask)


def temporary_beside(path: Path) -> str:
    """A new empty file beside `path` for an atomic write (named by :func:`temporary_prefix`),
    with the ordinary permissions of the umask (mkstemp alone would leave 0600 after the
    final rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=temporary_prefix(path.name), suffix=".tmp", dir=path.parent)
    os.close(fd)
    _publishable_mode(tmp)
    return tmp


def temporary_folder(folder: Path, name: str, suffix: str = ".tmp") -> Path:
    """A new empty folder in `folder` for the target `name` (named by :func:`temporary_prefix`)."""
    return Path(tempfile.mkdtemp(prefix=temporary_prefix(name), suffix=suffix, dir=folder))


# --- folder locks ------------------------------------------------------------------------
LOCK_NAME = ".gallopkit.lock"


@contextmanager
def folder_lock(folder):
    """Hold the lock of `folder`: an exclusive ``flock`` on ``folder/.gallopkit.lock`` (the
    file stays), so that gallopkit processes replacing results in one folder take turns; a
    second one waits. A folder where the lock file cannot be created (read-only) is not
    locked: nothing can be replaced in it either."""
    try:
        import fcntl
    except ImportError:  # pragma: no cover - not POSIX
        yield
        return
    try:
        fd = os.open(Path(folder) / LOCK_NAME, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
    except OSError:
        yield
        return
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)
