"""Atomic output: a failed write leaves neither a half file nor a temporary behind."""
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
