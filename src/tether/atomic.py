"""Atomic output files: written to ``<name>.tmp-<pid>`` and renamed, so that a reader (or a
workflow resuming after a crash) never sees half a file.

A writer killed by a signal that cannot be caught (SIGKILL, an out-of-memory kill) leaves
its temporary behind; the next writer of the same file removes the temporaries of writers
that are no longer running."""
import os
from contextlib import contextmanager
from pathlib import Path


def _running(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(path):
    """Remove ``<path>.tmp-<pid>`` files whose writer ``pid`` is not running; their names."""
    path = Path(path)
    removed = []
    for tmp in path.parent.glob(f"{path.name}.tmp-*"):
        pid = tmp.name.rsplit(".tmp-", 1)[1]
        if pid.isdigit() and int(pid) != os.getpid() and not _running(int(pid)):
            tmp.unlink(missing_ok=True)
            removed.append(tmp.name)
    return removed


@contextmanager
def atomic_output(path):
    """Yield a temporary path beside ``path``; on success it replaces ``path``, on an
    exception it is removed and ``path`` is left as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    tmp = path.with_name(f"{path.name}.tmp-{os.getpid()}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
