"""The ROS2 and ROS34PW2 schemes and the step-size control of the time stepper, on scalar
problems."""
import numpy as np
import pytest

from tether.evolve import control
from tether.evolve.scheme import ROS2, ROS34PW2, SCHEMES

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


# -- ROS34PW2: the third-order W-method


def _w_step(scheme, W, f, x, h):
    return scheme.step(lambda v: v / (1.0 - scheme.gamma * h * W), f, x, h, f(x))


def _untransformed_step(scheme, W, f, x, h):
    """The method as its tableau is written (module docstring of tether.evolve.scheme),
    for a scalar problem: (1 - g h W) k_i = h f(x + sum a_ij k_j) + h W sum gamma_ij k_j."""
    A, G, b, bh = scheme.A, scheme.Gamma, scheme.b, scheme.b_hat
    k = []
    for i in range(scheme.stages):
        xi = x + sum(A[i, j] * k[j] for j in range(i))
        rhs = h * f(xi) + h * W * sum(G[i, j] * k[j] for j in range(i))
        k.append(rhs / (1.0 - scheme.gamma * h * W))
    k = np.array(k)
    return x + b @ k, (b - bh) @ k


@pytest.mark.parametrize("scheme", [ROS2, ROS34PW2], ids=lambda s: s.name)
def test_transformed_step_is_the_tableau(scheme):
    for W, h in ((-2.0, 0.1), (0.0, 0.05), (-50.0, 0.3), (3.0, 0.01)):
        x1, e = _w_step(scheme, W, lambda y: -y * y, 1.0, h)
        x1_ref, e_ref = _untransformed_step(scheme, W, lambda y: -y * y, 1.0, h)
        assert x1 == pytest.approx(x1_ref, rel=1e-13)
        assert e == pytest.approx(e_ref, rel=1e-10, abs=1e-16)


def _verwer_ros2_step(W, f, x, h):
    """ROS2 as Verwer et al. (1999) write it (module docstring of tether.evolve.scheme)."""
    g = 1.0 + 1.0 / np.sqrt(2.0)
    k1 = f(x) / (1.0 - g * h * W)
    k2 = (f(x + h * k1) - 2.0 * k1) / (1.0 - g * h * W)
    return x + 0.5 * h * (3.0 * k1 + k2), 0.5 * h * (k1 + k2)


def test_ros2_tableau_is_verwers_ros2():
    assert ROS2.stages == 2 and ROS2.estimate_order == 2
    for W, h in ((-2.0, 0.1), (0.0, 0.05), (-50.0, 0.3), (3.0, 0.01)):
        x1, e = _w_step(ROS2, W, lambda y: -y * y, 1.0, h)
        x1_ref, e_ref = _verwer_ros2_step(W, lambda y: -y * y, 1.0, h)
        assert x1 == pytest.approx(x1_ref, rel=1e-14)
        assert e == pytest.approx(e_ref, rel=1e-12, abs=1e-17)


def test_controller_policy_of_the_schemes():
    # ROS2 steps as it always did; ROS34PW2 holds the step after a reject, watches the
    # trend of the tail and reflects W's positive modes every 10 steps
    assert (ROS2.hold_after_reject, ROS2.trend_steps, ROS2.deflate_every) == (False, 0, 0)
    assert (ROS34PW2.hold_after_reject, ROS34PW2.trend_steps,
            ROS34PW2.deflate_every) == (True, 10, 10)


def test_ros34pw2_is_stiffly_accurate_and_l_stable():
    S = ROS34PW2
    # stiffly accurate: b is the last row of A + Gamma
    assert np.allclose(S.b, S.A[-1] + S.Gamma[-1], atol=1e-14)
    assert S.b.sum() == pytest.approx(1.0, abs=1e-14)
    assert S.b_hat.sum() == pytest.approx(1.0, abs=1e-14)
    for lam in (-1e8, -1e12):
        x1, _ = _w_step(S, lam, lambda x: lam * x, 1.0, 1.0)
        assert abs(x1) < 1e-6
    # A-stable on the negative axis: |R(z)| <= 1
    for z in -np.logspace(-3, 6, 200):
        x1, _ = _w_step(S, z, lambda x: z * x, 1.0, 1.0)
        assert abs(x1) <= 1.0 + 1e-12


@pytest.mark.parametrize("W", [0.0, -1.0, -10.0, "exact"])
def test_ros34pw2_is_third_order_for_any_w(W):
    # x' = -x^2, x(0) = 1 to t = 1 (measured 3.01, 3.00, 2.95, 3.00 on the last halving)
    errs, hs = [], []
    for m in (40, 80, 160, 320):
        h, x = 1.0 / m, 1.0
        for _ in range(m):
            x, _ = _w_step(ROS34PW2, -2.0 * x if W == "exact" else W, lambda y: -y * y, x, h)
        hs.append(h)
        errs.append(abs(x - 0.5))
    p = observed_order(hs[-2:], errs[-2:])
    assert 2.85 < p < 3.15, (p, errs)


def test_ros34pw2_estimate_is_third_order():
    # e = x - x_hat of the embedded second-order solution: O(h^3)
    hs = np.array([0.04, 0.02, 0.01])
    es = [abs(_w_step(ROS34PW2, -2.0, lambda y: -y * y, 1.0, h)[1]) for h in hs]
    p = observed_order(hs, es)
    assert 2.8 < p < 3.2, (p, es)


def test_scheme_names_of_the_command_line():
    from tether.cli.evolve import DEFAULT_SCHEME, SCHEME_NAMES
    assert sorted(SCHEME_NAMES) == sorted(SCHEMES)
    assert DEFAULT_SCHEME in SCHEMES
    assert SCHEMES["ros2"] is ROS2


def test_controller_exponent_follows_the_estimate():
    # an estimate of order 3 changes the step by err^(-1/3)
    assert control.next_step(1.0, 0.125, -1.0 / 3.0) == pytest.approx(0.9 * 2.0)
    assert control.retry_factor(8.0, -1.0 / 3.0) == pytest.approx(0.45)


def test_trend_guard_fires_on_slow_growth_only():
    tail_max = 1e-8
    slow = [1e-9 * 1.1 ** k for k in range(10)]            # x 2.36 over 10 steps
    assert not control.guard_fires(slow[-1], slow[-2], tail_max)   # the per-step guard is blind
    assert control.trend_fires(slow, 10, tail_max)
    assert not control.trend_fires(slow[:9], 10, tail_max)         # too few steps yet
    flat = [2e-9 * (1 + 0.3 * (-1) ** k) for k in range(10)]       # noise, no trend
    assert not control.trend_fires(flat, 10, tail_max)
    tiny = [1e-12 * 1.2 ** k for k in range(10)]                   # far below tail_max
    assert not control.trend_fires(tiny, 10, tail_max)
