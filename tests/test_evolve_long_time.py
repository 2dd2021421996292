"""The long-time comparison of a run with the stationary solver (tether.evolve.long_time),
on a stationary state at (0.93, 20) and a short run from it."""
import json

import h5py
import numpy as np
import pytest

from tether.cli.main import main as tether_main
from tether.evolve import long_time
from tether.steady.files import read_attrs


@pytest.fixture(scope="module")
def state_and_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("long_time")
    state, run = d / "state.h5", d / "run.h5"
    assert tether_main(["steady", "--delta", "0.93", "--bo", "20", "--quiet", "--threads",
                        "1", "--out", str(state)]) == 0
    assert tether_main(["evolve", "--delta", "0.93", "--bo", "20", "--initial", str(state),
                        "--grid", "64", "--t-end", "0.002", "--quiet", "--threads", "1",
                        "--out", str(run)]) == 0
    return state, run


def test_shape_rate_decay_of_an_exponential():
    t = np.linspace(0.0, 50.0, 501)
    w = long_time.shape_rate_decay(t, 3e-3 * np.exp(-t / 7.0), windows=2, fit_span=30.0)
    assert w["efold_time"] == pytest.approx(7.0, rel=1e-10)
    last = w["windows"][0]
    assert (last["t_from"], last["t_to"], last["steps"]) == (49.0, 50.0, 10)
    assert last["min"] == pytest.approx(3e-3 * np.exp(-50.0 / 7.0))
    assert last["max"] == pytest.approx(3e-3 * np.exp(-49.1 / 7.0))
    assert w["windows"][1]["t_to"] == 49.0


def test_target_rows_measure_the_relative_difference():
    ev = dict(velocity=-10.0005, tether_radius=0.0302, tether_length=2.0, daughter_radius=0.5)
    st = dict(velocity=-10.0, tether_radius=0.03, tether_length=2.0, daughter_radius=0.5)
    rows = {r["quantity"]: r for r in long_time.target_rows(ev, st)}
    assert rows["velocity"]["relative_difference"] == pytest.approx(5e-5)
    assert rows["velocity"]["met"] and not rows["tether_radius"]["met"]
    assert rows["tether_length"]["relative_difference"] == 0.0


def test_the_state_on_the_time_steppers_grid(state_and_run):
    state, _ = state_and_run
    U = read_attrs(state)["velocity"]
    g = long_time.steady_on_evolve_grid(str(state), 0.93, 20.0, 64)
    # the two discretisations of one smooth shape without a tether: U alike to rounding on
    # 64 grid nodes (measured 1.6e-12), and stationary there too (co-moving 5e-11 |U|)
    assert g["N"] == 64 and g["velocity"] == pytest.approx(U, rel=1e-10)
    assert 0.0 < g["comoving"] < 1e-9


def test_compare_a_run_with_its_stationary_state(state_and_run, tmp_path):
    state, run = state_and_run
    with pytest.raises(ValueError, match="bo differs"):
        other = tmp_path / "other.h5"
        with h5py.File(other, "w") as f:
            f.attrs.update(delta=0.93, bo=30.0)
        long_time.compare(str(run), str(other))
    # a run of 2e-3 time units has no unit-time windows: give its history a long tail
    # (the rate's decay, e-folding time 5) so that the windows and the fit have steps
    longer = tmp_path / "run.h5"
    longer.write_bytes(run.read_bytes())
    t = np.linspace(0.0, 40.0, 401)
    with h5py.File(longer, "r+") as f:
        h = f["history"]
        n = len(t)
        for k in list(h):
            col = np.resize(h[k][()], n)
            del h[k]
            h.create_dataset(k, data=col)
        h["time"][...] = t
        h["shape_rate"][...] = 1e-3 * np.exp(-t / 5.0)
    res = long_time.compare(str(longer), str(state))
    assert res["delta"] == 0.93 and res["bo"] == 20.0
    assert [r["quantity"] for r in res["rows"]] == list(long_time.TARGETS)
    vel = res["rows"][0]
    assert vel["steady"] == read_attrs(state)["velocity"]
    assert vel["relative_difference"] < 1e-8          # the run starts at the state
    assert [g["N"] for g in res["steady_on_evolve_grid"]] == [64, 128]
    assert res["shape_rate"]["efold_time"] == pytest.approx(5.0, rel=1e-10)
    page = long_time.markdown(json.loads(json.dumps(res)))
    assert page.startswith(f"Long-time limit of `{longer}` against `{state}` "
                           "(Delta = 0.93, Bo = 20).")
    assert "e-folding time 5.0" in page
