"""Variable-step BDF formulas (tether.dynamics.bdf): exactness, the local error estimate."""
import numpy as np
import pytest

from tether.dynamics import bdf


def test_backward_euler_and_constant_step_bdf2():
    assert np.allclose(bdf.derivative_weights([1.0, 0.5]), [1.0, -1.0])
    assert np.allclose(bdf.derivative_weights([3.0, 2.0, 1.0]), [1.5, -2.0, 0.5])


def test_variable_step_bdf2_has_the_textbook_coefficients():
    h, h_prev = 0.3, 0.2
    w = h / h_prev
    a = bdf.derivative_weights([1.0 + h, 1.0, 1.0 - h_prev])
    assert np.allclose(a, [(1 + 2 * w) / (1 + w), -(1 + w), w * w / (1 + w)], rtol=1e-13)


@pytest.mark.parametrize("k", [1, 2, 3])
def test_formulas_are_exact_for_polynomials_of_their_order(k, rng):
    times = np.sort(rng.uniform(0.0, 1.0, k + 1))[::-1]
    coef = rng.standard_normal(k + 1)
    x = np.polynomial.polynomial.polyval(times, coef)
    dx = np.polynomial.polynomial.polyval(times[0], np.polynomial.polynomial.polyder(coef))
    h = times[0] - times[1]
    assert np.dot(bdf.derivative_weights(times), x) / h == pytest.approx(dx, rel=1e-11)
    t_new = times[0] + 0.4
    b = bdf.extrapolation_weights(times, t_new)
    assert np.dot(b, x) == pytest.approx(np.polynomial.polynomial.polyval(t_new, coef),
                                         rel=1e-11)


def test_local_error_estimate_matches_the_actual_error():
    """BDF2 on x' = f(t) from exact past values: the estimate (x_new - p) * factor tends to
    the actual local error as h -> 0, on a variable grid."""
    f = np.cos
    x = np.sin
    ratios = []
    for h in (0.02, 0.01, 0.005):
        times = [0.3 + h, 0.3, 0.3 - 0.8 * h, 0.3 - 1.5 * h]
        a = bdf.derivative_weights(times[:3])
        # a0 x_new + a1 x_n + a2 x_{n-1} = h f(t_new)
        x_new = (h * f(times[0]) - a[1] * x(times[1]) - a[2] * x(times[2])) / a[0]
        actual = x_new - x(times[0])
        p = np.dot(bdf.extrapolation_weights(times[1:], times[0]), x(np.array(times[1:])))
        estimate = bdf.local_error_factor(times) * (x_new - p)
        ratios.append(estimate / actual)
    assert abs(ratios[-1] - 1.0) < 0.05
    assert abs(ratios[-1] - 1.0) < abs(ratios[0] - 1.0)


def test_bdf_needs_two_times():
    with pytest.raises(ValueError):
        bdf.derivative_weights([1.0])


@pytest.mark.parametrize("k", [1, 3, 4])
def test_local_error_estimate_at_other_orders(k):
    f, x = np.cos, np.sin
    ratios = []
    for h in (0.01, 0.005):
        steps = np.array([1.0, 0.8, 1.1, 0.9, 1.2, 1.0][:k + 1]) * h
        times = [0.3 + h] + list(0.3 - np.concatenate([[0.0], np.cumsum(steps[1:])]))
        a = bdf.derivative_weights(times[:k + 1])
        x_new = (h * f(times[0]) - np.dot(a[1:], x(np.array(times[1:k + 1])))) / a[0]
        p = np.dot(bdf.extrapolation_weights(times[1:], times[0]), x(np.array(times[1:])))
        ratios.append(bdf.local_error_factor(times) * (x_new - p) / (x_new - x(times[0])))
    assert abs(ratios[-1] - 1.0) < 0.1, ratios
