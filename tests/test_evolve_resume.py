"""Resuming a run (tether.evolve.resume): the file continued from, the check that it is a
checkpoint of the same run, and ``tether evolve --discretisation panels --resume``."""
from types import SimpleNamespace

import h5py
import pytest

from tether.cli.main import main
from tether.evolve.resume import (check_same_run, checkpoint_path, mismatched_options,
                                  read_checkpoint, resume_source)


def _run_file(path, complete):
    with h5py.File(path, "w") as f:
        f.attrs["complete"] = complete


def test_resume_source_prefers_the_checkpoint_then_an_incomplete_output(tmp_path):
    out = tmp_path / "run.h5"
    assert checkpoint_path(out) == tmp_path / "run.h5.partial"
    assert resume_source(out) is None                       # nothing yet: start afresh
    _run_file(out, False)
    assert resume_source(out) == out                        # stopped by a cap
    _run_file(checkpoint_path(out), False)
    assert resume_source(out) == checkpoint_path(out)
    checkpoint_path(out).unlink()
    _run_file(out, True)
    with pytest.raises(ValueError, match="--resume: .*run.h5 is a complete run"):
        resume_source(out)
    out.write_text("not HDF5")
    with pytest.raises(ValueError, match="--resume: cannot read .*run.h5"):
        resume_source(out)


def _record(**settings):
    return SimpleNamespace(delta=0.93, bond=100.0, t_end=1.0, initial="prolate",
                           settings=SimpleNamespace(**settings))


def test_mismatched_options_name_what_differs():
    rec = _record(scheme="ros2", pressure_gauge="fit")
    assert mismatched_options(rec, 0.93, 100.0, 1.0, "prolate") == []
    assert mismatched_options(rec, 0.94, 100.0, float("inf"), "x.h5") == \
        ["--delta", "--t-end", "--initial"]
    # a setting not given again matches any; one given must be the checkpoint's
    given = dict(scheme=None, pressure_gauge="rear")
    assert mismatched_options(rec, 0.93, 100.0, 1.0, "prolate", given) == ["--pressure-gauge"]
    with pytest.raises(ValueError, match=r"checkpoint c.h5 was made with different --bo, "
                                         r"--scheme; remove it or drop --resume"):
        check_same_run(rec, "c.h5", 0.93, 120.0, 1.0, "prolate", dict(scheme="ros34pw2"))
    check_same_run(rec, "c.h5", 0.93, 100.0, 1.0, "prolate", dict(scheme="ros2"))


def test_read_checkpoint_names_the_file():
    def broken(path):
        raise KeyError("history")
    with pytest.raises(ValueError, match=r"--resume: cannot read the checkpoint c.h5 "
                                         r"\('history'\)"):
        read_checkpoint("c.h5", broken)
    assert read_checkpoint("c.h5", lambda p: p * 2) == "c.h5c.h5"


@pytest.mark.slow
def test_panel_run_resumed_after_a_cap_ends_where_the_uninterrupted_run_ends(tmp_path, capsys):
    case = ["evolve", "--delta", "0.93", "--bo", "100", "--discretisation", "panels",
            "--t-end", "0.002", "--quiet", "--threads", "1"]
    full, part = tmp_path / "full.h5", tmp_path / "part.h5"
    assert main(case + ["--out", str(full)]) == 0
    assert main(case + ["--max-steps", "3", "--out", str(part)]) == 4
    with h5py.File(part, "r") as f:
        assert not f.attrs["complete"] and f.attrs["steps"] == 3
    capsys.readouterr()
    assert main(case[:4] + ["120"] + case[5:] + ["--out", str(part), "--resume"]) == 2
    assert "made with different --bo" in capsys.readouterr().err
    assert main(case + ["--out", str(part), "--resume"]) == 0
    with h5py.File(full, "r") as a, h5py.File(part, "r") as b:
        assert b.attrs["complete"] and b.attrs["steps"] == a.attrs["steps"]
        assert b.attrs["final_time"] == a.attrs["final_time"]
        # the same steps, and U to rounding (measured 1.1e-13 relative)
        assert b.attrs["velocity"] == pytest.approx(a.attrs["velocity"], rel=1e-10)
    assert main(case + ["--out", str(part), "--resume"]) == 2
    assert "is a complete run; nothing to resume" in capsys.readouterr().err
