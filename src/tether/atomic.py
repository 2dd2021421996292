"""Atomic output files: written to ``<name>.tmp-<pid>`` and renamed, so that a reader (or a
workflow resuming after a crash) never sees half a file.

A writer killed by a signal that cannot be caught (SIGKILL, an out-of-memory kill) leaves
its temporary behind; the next writer of the same file removes the temporaries of writers
that are no longer running.

:func:`write_json_and_markdown` writes a report (a result and its Markdown page) so;
:func:`writability_problem` checks before a long computation that its output can be
created at all."""
import json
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


def writability_problem(directory):
    """Why no file can be created in ``directory`` (or, where it does not exist yet, in the
    nearest directory above it that exists or is a link), else ``None``.  Creates nothing:
    the probe file ``.tether-probe-<pid>`` is removed at once."""
    parent = Path(directory)
    while not parent.exists() and not parent.is_symlink() and parent != parent.parent:
        parent = parent.parent
    if not parent.is_dir():
        return f"{parent} is not a directory"
    probe = parent / f".tether-probe-{os.getpid()}"
    try:
        fd = os.open(probe, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o600)
    except OSError as exc:
        return f"cannot create a file in {parent} ({exc.strerror})"
    os.close(fd)
    os.unlink(probe)
    return None


def write_text(path, text):
    """Write ``text`` to ``path`` atomically (:func:`atomic_output`)."""
    with atomic_output(path) as tmp:
        Path(tmp).write_text(text)


def write_json_and_markdown(result, json_path, md_path=None, markdown=None):
    """Write ``result`` as JSON (indent 1) to ``json_path`` and, given ``md_path``, the page
    ``markdown(result)`` to ``md_path``, each atomically (the JSON first)."""
    write_text(json_path, json.dumps(result, indent=1))
    if md_path:
        write_text(md_path, markdown(result))
