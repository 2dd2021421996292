"""The Jacobians of the grid velocity and what they do to ROS2 and backward-Euler steps
(tether.evolve.jacobian_probe), on the state of a short run from the prolate spheroid at
(0.93, 100), N = 64."""
import numpy as np
import pytest

from tether.evolve.files import read_record
from tether.evolve.jacobian_probe import ROS_STEPS, Probe, banded_kernel_derivative
from tether.evolve.mechanics import kernel_derivative

from helpers import short_grid_run


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    run = short_grid_run(tmp_path_factory.mktemp("jacobian_probe") / "run.h5")
    return Probe(read_record(run))


@pytest.fixture(scope="module")
def jacobians(probe):
    return probe.jacobians()


def test_banded_kernel_derivative(probe):
    fr, N = probe.frame, probe.N
    K = kernel_derivative(probe.B, fr.r, fr.z, fr.Df)
    # a band as wide as the grid: one node per colour, the one-sided differences of K
    assert np.array_equal(banded_kernel_derivative(probe.B, probe.X0, fr.Df, N), K)
    K5 = banded_kernel_derivative(probe.B, probe.X0, fr.Df, 5)
    assert np.all(K5[0, 6:N] == 0.0) and np.all(K5[0, N + 6:] == 0.0)   # outside the band
    assert 0.0 < np.linalg.norm(K5 - K) / np.linalg.norm(K) < 1.0


def test_the_exact_jacobian_is_closer_to_differences_than_w(probe, jacobians):
    M, seconds = jacobians
    assert set(M) == {"W", "J_fd", "J_ex", "J_band5", "J_band20"}
    assert {"J_fd", "K", "K_band5", "K_band20"} <= set(seconds)
    # V is translation invariant, and so is W (measured 9e-11 against |W| ~ 1e5)
    assert np.max(np.abs(M["W"] @ probe.shift)) < 1e-8
    # the kernel's shape dependence P K brings W closer to the differences of V
    # (measured 4.0e-4 -> 2.9e-4 relative, Frobenius)
    def gap(k):
        return np.linalg.norm(M[k] - M["J_fd"]) / np.linalg.norm(M["J_fd"])
    assert gap("J_ex") < gap("W") < 1e-3


def test_leading_eigenvalues_come_largest_real_part_first(probe, jacobians):
    M, _ = jacobians
    rows = probe.leading_eigenvalues(M["J_ex"], count=3)
    re = [r["re"] for r in rows]
    assert len(rows) == 3 and re == sorted(re, reverse=True)
    assert all(0.0 <= r["normal_share"] <= 1.0 + 1e-12 for r in rows)


def test_ros2_trials_and_backward_euler(probe, jacobians):
    M, _ = jacobians
    rows = probe.ros2_trials(M["W"])
    assert [r["h"] for r in rows] == list(ROS_STEPS)
    assert all(("estimate" in r) != ("failed" in r) for r in rows)
    # the estimate is O(h^2), the difference to two half steps O(h^3): smaller
    assert rows[0]["two_half_steps"] < rows[0]["estimate"]
    be = probe.backward_euler(3e-4, newton=3)
    res = [n["normal_residual"] for n in be["newton"]]
    assert res[-1] < 1e-3 * res[0]          # measured 1.0e-5 -> 6.8e-11 in one iteration
