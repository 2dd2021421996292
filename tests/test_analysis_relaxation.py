"""E-folding times of decaying series (tether.analysis.relaxation)."""
import numpy as np
import pytest

from tether.analysis.relaxation import e_folding_time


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
