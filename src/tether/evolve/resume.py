"""Resuming a run of ``tether evolve``, on either discretisation: which file to continue
from, and the check that it is a checkpoint of the same run.

While running, the whole record is written to the checkpoint ``OUT.partial``
(:func:`checkpoint_path`); a run stopped by a cap is written to OUT with complete = False.
A run resumes from the checkpoint when it exists, else from OUT when OUT is incomplete
(:func:`resume_source`), provided the checkpoint was made with the same case, initial
shape, end time and the settings given again (:func:`check_same_run`).  Every error is a
``ValueError`` whose message starts with ``--resume:``.
"""
from pathlib import Path


def checkpoint_path(out):
    """The checkpoint of a run written to ``out``: ``OUT.partial`` beside it."""
    out = Path(out)
    return out.with_name(out.name + ".partial")


def resume_source(out):
    """The file a run written to ``out`` continues from: its checkpoint, else ``out`` if
    that is an incomplete run, else ``None`` (nothing to resume: the run starts afresh)."""
    import h5py

    partial = checkpoint_path(out)
    if partial.exists():
        return partial
    out = Path(out)
    if not out.exists():
        return None
    try:
        with h5py.File(out, "r") as f:
            complete = bool(f.attrs.get("complete", True))
    except OSError as exc:
        raise ValueError(f"--resume: cannot read {out} ({exc})")
    if complete:
        raise ValueError(f"--resume: {out} is a complete run; nothing to resume")
    return out


def read_checkpoint(source, read):
    """``read(source)``, its failure a ``ValueError`` naming --resume and the file."""
    try:
        return read(source)
    except (OSError, KeyError, ValueError) as exc:
        raise ValueError(f"--resume: cannot read the checkpoint {source} ({exc})")


def mismatched_options(record, delta, bond, t_end, initial, settings_given=None):
    """The options (``--delta``, ``--bo``, ``--t-end``, ``--initial`` and those of
    ``settings_given``, {settings field: value given or None}) whose values differ from
    the run ``record`` was made with; a setting not given (None) matches any."""
    mism = [name for name, a, b in (("--delta", record.delta, delta),
                                    ("--bo", record.bond, bond),
                                    ("--t-end", record.t_end, t_end))
            if not a == b]
    if record.initial != initial:
        mism.append("--initial")
    for field, value in (settings_given or {}).items():
        if value is not None and value != getattr(record.settings, field):
            mism.append("--" + field.replace("_", "-"))
    return mism


def check_same_run(record, source, delta, bond, t_end, initial, settings_given=None):
    """Raise ``ValueError`` unless the checkpoint ``source`` (read as ``record``) is one of
    the run these options describe (:func:`mismatched_options`)."""
    mism = mismatched_options(record, delta, bond, t_end, initial, settings_given)
    if mism:
        raise ValueError(f"--resume: the checkpoint {source} was made with different "
                         f"{', '.join(mism)}; remove it or drop --resume")


def resume_grid_record(source, delta, bond, t_end, initial, settings_given=None, caps=None):
    """The :class:`~tether.evolve.record.RunRecord` of the grid checkpoint ``source``,
    checked to be of the same run (:func:`check_same_run`), with the settings ``caps``
    ({field: value}: the caps given on this command line, which apply to the rest of the
    run) replaced."""
    from dataclasses import replace

    from .files import read_record

    record = read_checkpoint(source, read_record)
    check_same_run(record, source, delta, bond, t_end, initial, settings_given)
    record.settings = replace(record.settings, **(caps or {}))
    return record
