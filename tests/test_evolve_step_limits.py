"""What limits the grid stepper's step (tether.evolve.step_limits), on the state of a short
run from the prolate spheroid at (0.93, 100), N = 64: the orders of the error estimate and
of the local error, a loosened run, and the geometric derivative of the single layer."""
import numpy as np
import pytest

from tether.evolve import step_limits as sl
from tether.evolve.files import read_record
from tether.evolve.frame import Frame
from tether.evolve.spectral import basis

from helpers import observed_order, short_grid_run


@pytest.fixture(scope="module")
def start(tmp_path_factory):
    rec = read_record(short_grid_run(tmp_path_factory.mktemp("step_limits") / "run.h5"))
    st = rec.state
    fr = Frame(basis(st.N, rec.settings.q, rec.settings.n), st.r, st.z, rec.bond, 0.0,
               pressure=sl.PRESSURE)
    return rec, fr, np.concatenate([st.r, st.z])


def test_ros2_error_estimate_is_second_order_in_h(start):
    rec, fr, X0 = start
    hs = [1e-4, 2e-4, 4e-4]
    rows = [sl.trial_error(fr, X0, h, rec.bond) for h in hs]
    p = observed_order(hs, [r["max_normal_error"] for r in rows])
    assert 1.8 < p < 2.2, (p, rows)          # measured 1.92
    i = rows[0]["node"]
    assert rows[0]["r"] == fr.r[i] and rows[0]["kappa_max"] > 0


def test_local_error_is_third_order_and_substeps_converge(start):
    rec, _, _ = start
    rows = sl.substep_errors(rec, 2e-4) + sl.substep_errors(rec, 4e-4)
    one = [r["max_normal_difference"] for r in rows if r["substeps"] == 1]
    # one step of h against 8 substeps: the local error, O(h^3) (measured 2.75)
    p = np.log2(one[1] / one[0])
    assert 2.6 < p < 3.3, (p, rows)
    at_h = [r["max_normal_difference"] for r in rows[:3]]
    assert at_h[0] > at_h[1] > at_h[2] and all(r["reference_substeps"] == 8 for r in rows)


def test_loose_run_reports_its_steps(start):
    rec, _, _ = start
    lr = sl.loose_run(rec, 1e-3, steps=3)
    assert lr["stopped"] is None and len(lr["steps"]) == 3
    assert all(r["h"] > 0 and r["N"] >= 64 and np.isfinite(r["velocity"])
               for r in lr["steps"])


def test_kernel_derivative_matches_central_differences(start):
    rec, fr, X0 = start
    kd = sl.with_kernel_derivative(rec, fr, X0)
    # one-sided differences of step 1e-7 against central ones of 1e-6: measured 2e-7 to
    # 6e-6 relative
    assert max(r["relative_difference"] for r in kd["difference_check"]) < 3e-5
    assert len(kd["errors"]) == len(sl.STEPS) and len(kd["five_steps"]["h"]) == 5
    assert 0 < kd["norm2_K"] < kd["norm2_frozen"]
