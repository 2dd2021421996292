"""HDF5 files of stationary states (tether.steady.files): exact round trip, layout, atomic
writes, and the check that refuses damaged files and other formats."""
import json

import h5py
import numpy as np
import pytest

from tether.steady import files as io
from tether.steady import shape_equation as se
from tether.analysis.measure import measure, profile_from_state
from tether.steady.solve import solve_state
from tether.steady.files import settings_record
from tether.steady.state import THIN_TETHER_SWITCHES, SteadySettings

# the root attributes promised by tether.steady.files's docstring (an interface)
ROOT_ATTRS = ("delta", "bo", "velocity", "tether_radius", "tether_length", "mother_radius",
              "daughter_radius", "junction_tension", "daughter_tension", "aspect_ratio",
              "area_rel_error", "volume_rel_error", "residual", "n_nodes", "wall_seconds",
              "version", "has_tether", "drag", "pressure", "force_balance_error",
              "outer_iterations", "remeshes", "format")


@pytest.fixture(scope="module")
def solved():
    """A converged state at (Delta, Bo) = (0.93, 20) (a pear: no tether), ~1 s."""
    settings = SteadySettings()
    state = solve_state(0.93, 20.0, settings=settings)
    return state, measure(profile_from_state(state)), settings


def _write(path, solved, **kw):
    state, m, settings = solved
    io.write_state(path, state, m, settings, **kw)


def test_round_trip_is_bit_identical(tmp_path, solved):
    state, m, _ = solved
    path = tmp_path / "state.h5"
    _write(path, solved, path_record=[dict(delta=0.93, bo=0.0, seconds=0.1),
                                      dict(delta=0.93, bo=20.0, seconds=0.2)])
    back = io.read_state(path)
    for name in ("X", "t_n", "t_tau", "breaks"):
        a, b = getattr(state, name), getattr(back, name)
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b), name
    assert (back.n, back.delta, back.bond, back.drag) == (state.n, state.delta, state.bond,
                                                          state.drag)
    assert back.velocity == state.velocity and back.length == state.length
    # the reloaded state measures the same, to the bit (NaN where NaN)
    m2 = measure(profile_from_state(back))
    for k, v in m.items():
        assert v == m2[k] or (np.isnan(v) and np.isnan(m2[k])), k
    with h5py.File(path, "r") as f:
        assert np.array_equal(f["path/bo"][()], [0.0, 20.0])


def test_root_attributes(tmp_path, solved):
    state, m, settings = solved
    path = tmp_path / "state.h5"
    _write(path, solved, extra=dict(note="test"))
    attrs = io.read_attrs(path)
    missing = [k for k in ROOT_ATTRS if k not in attrs]
    assert not missing, missing
    for k in m:                                  # every measurement, alternatives included
        assert k in attrs, k
    assert attrs["format"] == io.FORMAT and attrs["note"] == "test"
    assert attrs["velocity"] == state.velocity and attrs["bo"] == 20.0
    assert attrs["delta"] == 0.93 and attrs["n_nodes"] == state.mesh.n_panels * state.n
    assert attrs["velocity"] < 0                 # settles toward -z
    # no tether at Bo = 20: NaN, never a made-up number
    assert attrs["has_tether"] == False  # noqa: E712  (numpy bool)
    for k in ("tether_radius", "tether_length", "daughter_radius", "junction_tension",
              "daughter_tension", "aspect_ratio"):
        assert np.isnan(attrs[k]), k
    assert attrs["area_rel_error"] < 1e-12 and attrs["volume_rel_error"] < 1e-12
    with h5py.File(path, "r") as f:
        stored = json.loads(f["solver"].attrs["settings"])
        assert SteadySettings(**stored) == settings
        hist = f["solver/history"]
        assert len(hist["outer"]) == state.info["outer_iterations"]


def test_meridian_datasets_from_the_front_pole(tmp_path, solved):
    state, _, _ = solved
    path = tmp_path / "state.h5"
    _write(path, solved)
    with h5py.File(path, "r") as f:
        s, r, z, g = (f[k][()] for k in ("s", "r", "z", "tension"))
        length = f.attrs["meridian_length"]
    P, n = state.mesh.n_panels, state.n
    assert s.shape == r.shape == z.shape == g.shape == (P * (n + 1) + 1,)
    assert s[0] == 0.0 and np.all(np.diff(s) > 0)
    assert abs(s[-1] - length) < 1e-13 * length
    assert abs(r[0]) < 1e-14 and abs(r[-1]) < 1e-12        # both poles on the axis
    assert np.all(r[1:-1] > 0)
    # the front pole is the bottom (lowest z; gravity and motion along -z)
    assert abs(z[0]) < 1e-14 and np.argmin(z) == 0 and np.argmax(z) == len(z) - 1
    # tension: the collocation values (nodes and panel ends) in the same order
    ends, nodes, _ = state.split()
    assert g[0] == ends[0, se.GAMMA] and g[-1] == ends[-1, se.GAMMA]
    assert np.array_equal(g[1:n + 1], nodes[0, :, se.GAMMA])
    # at a finite Bo the front (bottom) is the most tense (friction, docs/theory.md)
    assert g[0] > g[-1]


def test_failed_write_leaves_nothing(tmp_path, solved, monkeypatch):
    path = tmp_path / "out" / "state.h5"

    def boom(*a, **k):
        raise RuntimeError("disk full (simulated)")
    # fails in the middle of the file: after the root attributes and the meridian datasets
    monkeypatch.setattr(io, "asdict", boom)
    with pytest.raises(RuntimeError, match="simulated"):
        _write(path, solved)
    assert not path.exists()
    assert list(path.parent.iterdir()) == []                # no .tmp-<pid> left behind


def test_failed_overwrite_keeps_the_old_file(tmp_path, solved, monkeypatch):
    path = tmp_path / "state.h5"
    _write(path, solved)
    before = path.read_bytes()

    def boom(*a, **k):
        raise RuntimeError("killed (simulated)")
    monkeypatch.setattr(io, "profile_arrays", boom)
    with pytest.raises(RuntimeError, match="simulated"):
        _write(path, solved)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.h5"]


def test_overwrite_replaces(tmp_path, solved):
    path = tmp_path / "state.h5"
    _write(path, solved, extra=dict(tag=1))
    _write(path, solved, extra=dict(tag=2))
    assert io.read_attrs(path)["tag"] == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.h5"]


def test_read_state_rejects_other_files(tmp_path):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "something-else"
        f.create_dataset("x", data=np.arange(3))
    with pytest.raises(ValueError, match="not a tether steady file"):
        io.read_state(other)
    bare = tmp_path / "bare.h5"
    with h5py.File(bare, "w") as f:
        f.create_dataset("x", data=np.arange(3))
    with pytest.raises(ValueError, match="not a tether steady file"):
        io.read_state(bare)
    # not HDF5 at all: h5py's OSError (the CLI reports both as a bad --seed)
    text = tmp_path / "notes.h5"
    text.write_text("not an HDF5 file\n")
    with pytest.raises((OSError, ValueError)):
        io.read_state(text)


def test_settings_record_names_the_thin_tether_switches_only_when_on():
    # files of the default settings keep the record they had before the switches existed
    record = settings_record(SteadySettings())
    assert not set(THIN_TETHER_SWITCHES) & set(record)
    assert SteadySettings(**record) == SteadySettings()
    thin = SteadySettings(uniform_pressure=True, rounding_floors=True, newton_krylov=False)
    record = settings_record(thin)
    assert record["uniform_pressure"] and record["rounding_floors"]
    assert "frozen_homotopy" not in record and record["newton_krylov"] is False
    assert SteadySettings(**record) == thin


def _copy_with(src, dst, edit):
    import shutil

    shutil.copyfile(src, dst)
    with h5py.File(dst, "r+") as f:
        edit(f)
    return dst


def test_state_problem_names_what_is_wrong(tmp_path, solved):
    good = tmp_path / "state.h5"
    _write(good, solved)
    assert io.state_problem(good) is None
    io.check_state_file(good)
    assert io.read_state_attrs(good)["format"] == io.FORMAT
    # what the writer always writes is in the file (the check would refuse it otherwise)
    with h5py.File(good, "r") as f:
        assert set(io.ALWAYS_ATTRS) <= set(f.attrs)
        assert all(k in f for k in io.PROFILE_DATASETS + io.SOLVER_DATASETS)

    truncated = tmp_path / "truncated.h5"
    truncated.write_bytes(good.read_bytes()[:2000])
    def variant(name, edit):
        return _copy_with(good, tmp_path / name, edit)

    cases = {
        truncated: "not a readable HDF5 file (Unable to synchronously open file "
                   "(truncated file: eof = 2000",
        tmp_path / "missing.h5": "no such file",
        variant("v0.h5", lambda f: f.attrs.modify("format", "tether-steady-0")):
            "written by another version of the format ('tether-steady-0'; this code "
            "reads 'tether-steady-1')",
        variant("evolve.h5", lambda f: f.attrs.modify("format", "tether-evolve-1")):
            "not a tether steady file (format 'tether-evolve-1')",
        variant("no_velocity.h5", lambda f: f.attrs.__delitem__("velocity")):
            "incomplete: lacks velocity",
        variant("no_x.h5", lambda f: f["solver"].__delitem__("X")):
            "incomplete: lacks solver/X",
        variant("nan.h5", lambda f: f["r"].__setitem__(0, np.nan)):
            "damaged: the profile has non-finite values",
    }
    for path, why in cases.items():
        got = io.state_problem(path)
        assert got is not None and got.startswith(why), (path.name, got)
        with pytest.raises(io.StateFileError, match="^" + str(path)):
            io.read_state(path)
        with pytest.raises(ValueError):             # what the seed reader catches
            io.read_state_attrs(path)


def test_table_script_refuses_a_damaged_state_in_one_line(tmp_path, solved, capsys):
    from tether.analysis import tables

    good, bad = tmp_path / "a.h5", tmp_path / "b.h5"
    _write(good, solved)
    bad.write_bytes(good.read_bytes()[:2000])
    out = tmp_path / "table.csv"
    assert tables.main([str(out), str(good), str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(bad) in err and "truncated file" in err
    assert "run snakemake again" in err
    assert not out.exists()
    assert tables.main([str(out), str(good), str(tmp_path / "c.h5")]) == 2
    assert "missing state file" in capsys.readouterr().err
    assert tables.main([str(out), str(good)]) == 0 and out.exists()
