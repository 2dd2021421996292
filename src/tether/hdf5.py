"""What the package's HDF5 outputs share: the check that a file is whole, made by its
readers before they use it, and the digest of its content less its provenance.

Outputs are written atomically (:mod:`tether.atomic`), so a file at its final path was
complete when it was written; it can still be damaged later (a full disk, a copy killed
half-way, a file truncated by hand) or have been written by another version of its format.
:func:`file_problem` says which, in a few words, or returns ``None``: it opens the file,
compares its ``format`` attribute, looks for what the writer always writes and reads those
attributes and every dataset (a damaged block fails there).

Both discretisations' run files (:mod:`tether.evolve.files`, :mod:`tether.dynamics.files`)
open with the same part, written by :func:`write_run_attrs_history_snapshots`.
"""
import hashlib

import h5py
import numpy as np


def one_line(exc):
    """An exception's message on one line (h5py's span several)."""
    return " ".join(str(exc).split()) or type(exc).__name__


def _read_datasets(f):
    datasets = []
    f.visititems(lambda name, obj: datasets.append(obj)
                 if isinstance(obj, h5py.Dataset) else None)
    for d in datasets:
        d[()]


def file_problem(path, fmt, kind, attrs=(), nodes=(), check=None):
    """Why ``path`` is not a complete file of format ``fmt`` (e.g. ``tether-steady-1``,
    written by ``kind``), or ``None``.  ``attrs``: root attributes and ``nodes``: groups
    or datasets (paths; ``group@attr`` for a group's attribute) the writer always writes;
    ``check(f)``: further checks on the open file, returning a reason or ``None``."""
    family = fmt.rsplit("-", 1)[0] + "-"
    try:
        with h5py.File(path, "r") as f:
            got = f.attrs.get("format")
            if isinstance(got, bytes):
                got = got.decode(errors="replace")
            if got != fmt:
                if isinstance(got, str) and got.startswith(family):
                    return (f"written by another version of the format ({got!r}; this "
                            f"code reads {fmt!r})")
                return f"not a {kind} file (format {got!r})"
            missing = [k for k in attrs if k not in f.attrs]
            for node in nodes:
                where, _, attr = node.partition("@")
                if where not in f or (attr and attr not in f[where].attrs):
                    missing.append(node)
            if missing:
                return f"incomplete: lacks {', '.join(missing)}"
            for k in attrs:
                f.attrs[k]
            _read_datasets(f)
            return check(f) if check else None
    except FileNotFoundError:
        return "no such file"
    except (OSError, KeyError, ValueError, RuntimeError) as exc:
        return f"not a readable HDF5 file ({one_line(exc)})"


def content_digest(path, skip_attrs=(), skip_datasets=()):
    """SHA-256 of an HDF5 file's content: every dataset's name, dtype, shape and bytes and
    every attribute's name and value, in sorted order, less the root attributes
    ``skip_attrs`` and the datasets ``skip_datasets`` (what records how and when the file
    was made: timings, the code version)."""
    h = hashlib.sha256()
    with h5py.File(path, "r") as f:
        items = []
        f.visititems(lambda name, obj: items.append((name, obj)))
        for name, obj in sorted([("", f)] + items, key=lambda item: item[0]):
            for key in sorted(obj.attrs):
                if name == "" and key in skip_attrs:
                    continue
                h.update(f"{name}@{key}={obj.attrs[key]!r}".encode())
            if isinstance(obj, h5py.Dataset) and name not in skip_datasets:
                data = obj[()]
                h.update(f"{name}:{data.dtype}:{data.shape}".encode())
                h.update(np.ascontiguousarray(data).tobytes())
    return h.hexdigest()


def write_run_attrs_history_snapshots(f, attrs, record, snapshot_digits, snapshot_attrs,
                                      snapshot_datasets):
    """Write a run's part that both discretisations share into the open file ``f``: the
    attributes ``attrs``, the group ``history`` (a float dataset per column of
    ``record.history``) and the group ``snapshots`` (attributes ``times`` and ``next``,
    one group per snapshot named by its index with ``snapshot_digits`` digits, holding
    the snapshot's ``time`` and ``snapshot_attrs`` as attributes and ``snapshot_datasets``
    as datasets)."""
    for k, v in attrs.items():
        f.attrs[k] = v
    h = f.create_group("history")
    for k, v in record.history.items():
        h.create_dataset(k, data=np.asarray(v, dtype=float))
    sg = f.create_group("snapshots")
    sg.attrs["times"] = np.asarray(record.snapshot_times, dtype=float)
    sg.attrs["next"] = record.next_snapshot
    for i, snap in enumerate(record.snapshots):
        g = sg.create_group(f"{i:0{snapshot_digits}d}")
        g.attrs["time"] = snap["time"]
        for k in snapshot_attrs:
            g.attrs[k] = snap[k]
        for k in snapshot_datasets:
            g.create_dataset(k, data=snap[k])
