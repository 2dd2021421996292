"""Atomic output: a failed write leaves neither a half file nor a temporary behind."""
import os

import pytest

from tether.atomic import atomic_output


def test_success_replaces_and_failure_leaves_the_old_file(tmp_path):
    out = tmp_path / "sub" / "x.txt"
    with atomic_output(out) as tmp:
        tmp.write_text("first")
    assert out.read_text() == "first"
    with pytest.raises(RuntimeError):
        with atomic_output(out) as tmp:
            tmp.write_text("half")
            raise RuntimeError("killed mid-write")
    assert out.read_text() == "first"
    assert sorted(p.name for p in out.parent.iterdir()) == ["x.txt"]


def test_a_killed_writers_temporary_is_removed_by_the_next_writer(tmp_path):
    import subprocess
    import sys

    out = tmp_path / "state.h5"
    out.write_text("previous")
    # a writer that dies by SIGKILL in the middle of its write (its pid is then free)
    code = ("import os, signal, sys\nfrom tether.atomic import atomic_output\n"
            "with atomic_output(sys.argv[1]) as tmp:\n"
            "    tmp.write_text('half')\n"
            "    os.kill(os.getpid(), signal.SIGKILL)\n")
    proc = subprocess.run([sys.executable, "-c", code, str(out)])
    assert proc.returncode == -9
    stale = [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name]
    assert len(stale) == 1 and out.read_text() == "previous"
    # a live writer's temporary is left alone
    live = tmp_path / f"state.h5.tmp-{os.getppid()}"
    live.write_text("in progress")
    with atomic_output(out) as tmp:
        tmp.write_text("next")
    assert out.read_text() == "next"
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["state.h5", live.name])
