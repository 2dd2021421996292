"""E-folding times of decaying series (tether.analysis.relaxation)."""
import numpy as np
import pytest

from tether.analysis.relaxation import approach_to_rest, e_folding_time


def test_e_folding_time_of_exact_exponentials():
    t = np.linspace(2.0, 40.0, 77)
    assert e_folding_time(t, 3.0 * np.exp(-t / 10.7)) == pytest.approx(10.7, rel=1e-12)
    assert e_folding_time(t, np.exp(t / 5.0)) == pytest.approx(-5.0, rel=1e-12)
    assert abs(e_folding_time(t, np.full_like(t, 2.5))) > 1e12      # flat: no decay


def test_e_folding_time_refuses_what_a_log_fit_cannot_take():
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ValueError, match="y must be > 0"):
        e_folding_time(t, np.array([1.0, 0.5, 0.0, 0.2, 0.1]))
    with pytest.raises(ValueError, match="same length"):
        e_folding_time(t, np.ones(4))


def test_approach_to_rest_fits_the_second_half_only():
    # a fast transient over the first half, then the final approach with tau = 12 for the
    # velocity gap and tau = 6 for the shape-change rate
    t = np.linspace(0.0, 60.0, 601)
    steady = -92.5
    tail = np.exp(-t / 12.0) + np.where(t < 30.0, 5.0 * np.exp(-t / 0.5), 0.0)
    velocity = steady * (1.0 + tail)
    rate = 1e-2 * np.exp(-t / 6.0) * np.where(t < 30.0, 1.0 + np.sin(t) ** 2, 1.0)
    res = approach_to_rest(t, velocity, rate, steady, samples=10)
    assert res["fit_from"] == pytest.approx(30.0)
    assert res["fit_to"] == pytest.approx(60.0)
    assert res["velocity_gap_efold"] == pytest.approx(12.0, rel=1e-9)
    assert res["shape_rate_efold"] == pytest.approx(6.0, rel=1e-9)
    assert len(res["history"]) == 10
    assert res["history"][0]["time"] == 0.0 and res["history"][-1]["time"] == 60.0
    with pytest.raises(ValueError, match="steady_velocity"):
        approach_to_rest(t, velocity, rate, 0.0)
