"""Faults of the command line: ``tether steady`` and ``tether evolve`` killed by SIGKILL
(as by an out-of-memory kill or a lost terminal) at random points.

* Killed while writing over an existing output, they leave the previous file intact (the
  same science content) or the complete new file, never half a file; the temporary of the
  killed writer is removed by the next writer.
* ``tether evolve --resume`` after kills ends where the uninterrupted run ends: the same
  final velocity and shape to the last bit.

Half of the kills are at a random time of the run, half at a random delay after the
output's temporary file appears (mid-write).  The random generator's seed is printed;
set TETHER_FAULT_SEED to replay it (the kill times are wall-clock, so a replay is close,
not exact).
"""
import os
import secrets
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from tether.evolve.files import read_record
from tether.steady.files import read_state, science_digest

pytestmark = pytest.mark.slow

ENV = dict(os.environ, OPENBLAS_NUM_THREADS="1", NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
STEADY_NEW = ["steady", "--delta", "0.93", "--bo", "10", "--quiet", "--threads", "1"]
STEADY_OLD = ["steady", "--delta", "0.93", "--bo", "0", "--quiet", "--threads", "1"]
EVOLVE = ["evolve", "--delta", "0.93", "--bo", "20", "--grid", "48", "--quiet",
          "--snapshots", "0,0.002,0.004", "--threads", "1"]
EVOLVE_NEW = EVOLVE + ["--t-end", "0.004"]
EVOLVE_OLD = EVOLVE + ["--t-end", "0.002"]
#: what records how and when a run was made, not what it computed
EVOLVE_PROVENANCE_ATTRS = {"wall_seconds", "version"}
EVOLVE_PROVENANCE_DATASETS = {"history/wall"}


@pytest.fixture(scope="module")
def rng():
    seed = int(os.environ.get("TETHER_FAULT_SEED", secrets.randbits(32)))
    print(f"TETHER_FAULT_SEED={seed}")
    return np.random.default_rng(seed)


def _exe():
    return shutil.which("tether") or str(Path(sys.executable).parent / "tether")


def _run(args, out, *extra):
    t0 = time.perf_counter()
    proc = subprocess.run([_exe(), *args, *extra, "--out", str(out)], env=ENV,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    return time.perf_counter() - t0


def _mtime(path):
    try:
        return path.stat().st_mtime_ns
    except FileNotFoundError:
        return None


def _killed_run(args, out, rng, duration, mid_write, *extra, after_checkpoint=False):
    """Start the command, SIGKILL its process group at a random point; returns (the exit
    status, what it left at its temporary: False if there was none when it was killed,
    else :func:`_half_file`).  ``mid_write``:
    a few milliseconds after the output's temporary appears; ``after_checkpoint``: up to
    0.3 s after the run wrote a new checkpoint; else at a random time."""
    partial = out.with_name(out.name + ".partial")
    before = _mtime(partial)
    proc = subprocess.Popen([_exe(), *args, *extra, "--out", str(out)], env=ENV,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    tmp = out.with_name(f"{out.name}.tmp-{proc.pid}")
    if after_checkpoint:
        deadline = time.perf_counter() + 4 * duration + 30
        while _mtime(partial) in (before, None) and proc.poll() is None \
                and time.perf_counter() < deadline:
            time.sleep(0.001)
        time.sleep(rng.uniform(0.0, 0.3))
    elif mid_write:
        # wait for the final write to begin, then kill within a few milliseconds
        deadline = time.perf_counter() + 4 * duration + 30
        while not tmp.exists() and proc.poll() is None and time.perf_counter() < deadline:
            time.sleep(0.0002)
        time.sleep(rng.uniform(0.0, 0.004))
    else:
        t_kill = rng.uniform(0.1, 1.1) * duration
        deadline = time.perf_counter() + t_kill
        while proc.poll() is None and time.perf_counter() < deadline:
            time.sleep(0.001)
    hit = tmp.exists()
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    return proc.wait(), hit and _half_file(tmp)


def _half_file(tmp):
    """What the killed writer left at its temporary: "half" (not a readable HDF5 file),
    "whole" (readable: killed between the last byte and the rename) or "none"."""
    if not tmp.exists():
        return "none"
    try:
        with h5py.File(tmp, "r") as f:
            f.visit(lambda name: None)
        return "whole"
    except OSError:
        return "half"


def _stray_files(directory, keep):
    return sorted(p.name for p in Path(directory).iterdir() if p.name not in keep)


def test_steady_killed_while_overwriting_leaves_the_old_or_the_new_file(tmp_path, rng):
    ref_new, ref_old, out = tmp_path / "ref_new.h5", tmp_path / "ref_old.h5", \
        tmp_path / "state.h5"
    duration = _run(STEADY_NEW, ref_new)
    _run(STEADY_OLD, ref_old)
    new, old = science_digest(ref_new), science_digest(ref_old)
    assert new != old
    # a second uninterrupted run gives the same science content (what "new" means below)
    _run(STEADY_NEW, out)
    assert science_digest(out) == new
    outcomes = []
    for k in range(8):
        shutil.copyfile(ref_old, out)        # the previous output, about to be overwritten
        code, hit = _killed_run(STEADY_NEW, out, rng, duration, mid_write=k % 2 == 1)
        got = science_digest(out)
        assert got in (old, new), (k, code, hit)
        read_state(out)                      # and it is a readable state
        outcomes.append((k % 2 == 1, code, hit, "new" if got == new else "old"))
        # besides the output, at most the killed writer's temporary is left
        stray = _stray_files(tmp_path, {"ref_new.h5", "ref_old.h5", "state.h5"})
        assert all(".tmp-" in s for s in stray) and len(stray) <= k + 1, stray
    print("steady kills (mid_write, exit status, temporary left, file):", outcomes)
    assert any(o[1] == -signal.SIGKILL for o in outcomes)
    assert any(o[2] in ("half", "whole") for o in outcomes), "no kill landed in the write"
    # the next writer finishes and removes the dead writers' temporaries
    _run(STEADY_NEW, out)
    assert science_digest(out) == new
    assert _stray_files(tmp_path, {"ref_new.h5", "ref_old.h5", "state.h5"}) == []


def _evolve_content(path):
    """Every dataset (bytes, dtype, shape) and attribute but the provenance ones."""
    items = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            for key, value in obj.attrs.items():
                items[f"{name}@{key}"] = repr(value)
            if isinstance(obj, h5py.Dataset) and name not in EVOLVE_PROVENANCE_DATASETS:
                data = obj[()]
                items[name] = (str(data.dtype), data.shape, np.ascontiguousarray(data).tobytes())
        for key, value in f.attrs.items():
            if key not in EVOLVE_PROVENANCE_ATTRS:
                items[f"@{key}"] = repr(value)
        f.visititems(visit)
    return items


def test_evolve_killed_while_overwriting_leaves_the_old_or_the_new_file(tmp_path, rng):
    ref_new, ref_old, out = tmp_path / "ref_new.h5", tmp_path / "ref_old.h5", \
        tmp_path / "run.h5"
    duration = _run(EVOLVE_NEW, ref_new)
    _run(EVOLVE_OLD, ref_old)
    new, old = _evolve_content(ref_new), _evolve_content(ref_old)
    assert new != old
    _run(EVOLVE_NEW, out)
    assert _evolve_content(out) == new       # reproducible: what "new" means below
    keep = {"ref_new.h5", "ref_old.h5", "run.h5", "run.h5.partial"}
    outcomes = []
    for k in range(6):
        shutil.copyfile(ref_old, out)
        code, hit = _killed_run(EVOLVE_NEW, out, rng, duration, k % 2 == 1,
                                "--checkpoint-seconds", "0.05")
        got = _evolve_content(out)
        assert got in (old, new), (k, code, hit)
        outcomes.append((k % 2 == 1, code, hit, "new" if got == new else "old"))
        stray = _stray_files(tmp_path, keep)
        assert all(".tmp-" in s for s in stray), stray
        partial = tmp_path / "run.h5.partial"
        if partial.exists():                 # a checkpoint, if any, is a whole file too
            record = read_record(partial)
            assert not record.complete and record.state.steps > 0
    print("evolve kills (mid_write, exit status, temporary left, file):", outcomes)
    assert any(o[1] == -signal.SIGKILL for o in outcomes)
    assert any(o[2] in ("half", "whole") for o in outcomes), "no kill landed in the write"
    _run(EVOLVE_NEW, out, "--checkpoint-seconds", "0.05")
    assert _evolve_content(out) == new
    assert _stray_files(tmp_path, {"ref_new.h5", "ref_old.h5", "run.h5"}) == []


def test_evolve_resume_after_kills_ends_where_the_uninterrupted_run_ends(tmp_path, rng):
    ref, out = tmp_path / "ref.h5", tmp_path / "run.h5"
    duration = _run(EVOLVE_NEW, ref)
    ck = ["--checkpoint-seconds", "0.02", "--resume"]
    resumed_from = []
    partial = out.with_name(out.name + ".partial")
    for k in range(6):
        steps = None
        if partial.exists():
            with h5py.File(partial, "r") as f:
                steps = int(f.attrs["steps"])
        resumed_from.append(steps)
        # every kill at a random time just after a new checkpoint: a kill before the
        # first checkpoint or after the end (the run's speed varies with the load on the
        # machine) would leave nothing to resume from
        code, _ = _killed_run(EVOLVE_NEW, out, rng, duration, False, *ck,
                              after_checkpoint=True)
        if out.exists():
            # finished (or killed between the final write and removing the checkpoint)
            assert code in (0, -signal.SIGKILL)
            break
        assert code == -signal.SIGKILL
    print("resumed from checkpoints at steps:", resumed_from)
    if not out.exists() or partial.exists():
        _run(EVOLVE_NEW, out, *ck)
    a, b = _evolve_content(ref), _evolve_content(out)
    with h5py.File(ref, "r") as fa, h5py.File(out, "r") as fb:
        assert fb.attrs["complete"] and fb.attrs["final_time"] == fa.attrs["final_time"]
        # the same U to the last digit, the same final shape to the last bit
        assert fb.attrs["velocity"] == fa.attrs["velocity"]
        for k in ("state/r", "state/z"):
            assert np.array_equal(fa[k][()], fb[k][()]), k
    # and everything else the run computed
    assert a == b, sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
    assert sum(s is not None for s in resumed_from) >= 2, "fewer than 2 resumes"
    assert _stray_files(tmp_path, {"ref.h5", "run.h5"}) == []
