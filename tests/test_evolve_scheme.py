"""The ROS2 scheme and the step-size control of the time stepper, on scalar problems."""
import numpy as np
import pytest

from tether.evolve import control
from tether.evolve.scheme import ROS2

from helpers import observed_order


def _scalar_step(W, f, x, h):
    g = ROS2.gamma
    return ROS2.step(lambda v: v / (1.0 - g * h * W), f, x, h, f(x))


def test_linear_step_is_the_stability_function():
    # x' = lam x with the exact W = lam: one step multiplies by
    # R(z) = (1 + (1 - 2g) z + (g^2 - 2g + 1/2) z^2) / (1 - g z)^2
    g = ROS2.gamma
    for lam, h in ((-3.0, 0.1), (-1e4, 0.5), (2.0, 0.01)):
        z = lam * h
        R = (1.0 + (1.0 - 2.0 * g) * z + (g * g - 2.0 * g + 0.5) * z * z) / (1.0 - g * z) ** 2
        x1, _ = _scalar_step(lam, lambda x: lam * x, 1.0, h)
        assert x1 == pytest.approx(R, rel=1e-13)
    # L-stable: R -> 0 as z -> -inf
    x1, _ = _scalar_step(-1e12, lambda x: -1e12 * x, 1.0, 1.0)
    assert abs(x1) < 1e-11


@pytest.mark.parametrize("W", [0.0, -1.0, -10.0, "exact"])
def test_second_order_for_any_w(W):
    # x' = -x^2, x(0) = 1: x(t) = 1 / (1 + t); a W-method keeps order 2 whatever W is
    # (measured 2.00, 1.99, 1.92, 1.99; with |W h| near 1 the range is pre-asymptotic)
    errs, hs = [], []
    for m in (160, 320, 640, 1280):
        h, x = 1.0 / m, 1.0
        for _ in range(m):
            x, _ = _scalar_step(-2.0 * x if W == "exact" else W, lambda y: -y * y, x, h)
        hs.append(h)
        errs.append(abs(x - 0.5))
    p = observed_order(hs, errs)
    assert 1.85 < p < 2.1, (p, errs)


def test_error_estimate_is_the_difference_to_the_first_order_solution():
    h, lam = 0.05, -2.0
    x1, e = _scalar_step(lam, lambda x: lam * x, 1.0, h)
    k1 = lam / (1.0 - ROS2.gamma * h * lam)
    assert e == pytest.approx(x1 - (1.0 + h * k1), rel=1e-12)


def test_controller_factors():
    h = 1e-3
    assert control.next_step(h, 1e-30) == pytest.approx(3.0 * h)      # at most x 3
    assert control.next_step(h, 1.0) == pytest.approx(0.9 * h)
    assert control.retry_factor(1e6) == control.MIN_FACTOR            # at least x 0.2
    # the guard's named retry factor is the controller's factor at err = 4
    assert control.retry_factor(4.0) == control.GUARD_FACTOR == 0.45
    assert control.guard_fires(3.1e-9, 1e-9, 1e-8)
    assert not control.guard_fires(2.9e-9, 1e-9, 1e-8)
    assert not control.guard_fires(9e-12, 1e-15, 1e-8)   # below 1e-3 tail_max: never


def test_step_cap_tightens_and_relaxes():
    cap = control.StepCap()
    assert cap.apply(1.0) == 1.0
    cap.tighten(1e-3)
    assert cap.apply(1.0) == pytest.approx(0.7e-3)
    assert cap.apply(1.0) == pytest.approx(0.7e-3 * 1.02)
