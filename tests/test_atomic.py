"""Atomic output: a failed write leaves neither a half file nor a temporary behind."""
import json
import os

import pytest

from tether.atomic import atomic_output, writability_problem, write_json_and_markdown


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


def test_writability_problem_walks_up_to_the_nearest_existing_directory(tmp_path):
    assert writability_problem(tmp_path / "a" / "b") is None      # made later by the writer
    assert list(tmp_path.iterdir()) == []                         # the probe is gone
    (tmp_path / "file").write_text("x")
    assert writability_problem(tmp_path / "file" / "b") == f"{tmp_path / 'file'} is not a directory"
    (tmp_path / "dangling").symlink_to(tmp_path / "nowhere")
    assert writability_problem(tmp_path / "dangling" / "b").endswith("dangling is not a directory")
    locked = tmp_path / "locked"
    locked.symlink_to("/sys/kernel")          # nobody, root included, can create a file there
    assert writability_problem(locked / "b").startswith(f"cannot create a file in {locked} (")


def test_write_json_and_markdown(tmp_path):
    res = {"runs": [{"U": -92.5, "steps": 3}], "name": "x"}
    page = "| U |\n|---|\n| -92.5 |\n"
    write_json_and_markdown(res, tmp_path / "r.json", tmp_path / "md" / "r.md", lambda r: page)
    assert (tmp_path / "r.json").read_text() == json.dumps(res, indent=1)
    assert (tmp_path / "md" / "r.md").read_text() == page
    write_json_and_markdown({"a": 1}, tmp_path / "only.json")        # no page asked for
    assert json.loads((tmp_path / "only.json").read_text()) == {"a": 1}
    # a page that fails to render leaves no page (and no temporary) behind
    def broken(r):
        raise KeyError("U")
    with pytest.raises(KeyError):
        write_json_and_markdown(res, tmp_path / "b.json", tmp_path / "b.md", broken)
    assert not (tmp_path / "b.md").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["b.json", "md", "only.json", "r.json"]
