"""Elliptic integrals against scipy.special (Cephes) and mpmath, m -> 1 included."""
import mpmath as mp
import numpy as np
from scipy.special import ellipe as sp_ellipe, ellipk as sp_ellipk, ellipkm1

from tether.bie.ellip import ellipe, ellipe_m1, ellipk, ellipk_m1, ellip_split


def test_against_scipy_on_whole_range():
    m = np.linspace(0.0, 0.999, 2001)
    k = np.array([ellipk(v) for v in m])
    e = np.array([ellipe(v) for v in m])
    assert np.max(np.abs(k - sp_ellipk(m)) / sp_ellipk(m)) < 1e-15
    assert np.max(np.abs(e - sp_ellipe(m)) / sp_ellipe(m)) < 1e-15


def test_logarithmic_end_m_to_one():
    m1 = np.logspace(-300, 0, 601)
    k = np.array([ellipk_m1(v) for v in m1])
    assert np.max(np.abs(k - ellipkm1(m1)) / ellipkm1(m1)) < 1e-15
    mp.mp.dps = 400
    for v in m1[::40]:
        ref = mp.ellipe(1 - mp.mpf(v))
        assert abs(ellipe_m1(v) - float(ref)) / float(ref) < 1e-15
        refk = mp.ellipk(1 - mp.mpf(v))
        assert abs(ellipk_m1(v) - float(refk)) / float(refk) < 1e-15


def test_split_reproduces_values_and_limits():
    for m1 in (1e-12, 0.3, 1.0):
        pk, qk, pe, qe = ellip_split(m1)
        assert abs(pk - np.log(m1) * qk - ellipkm1(m1)) < 1e-14 * ellipkm1(m1)
        assert abs(pe - np.log(m1) * qe - sp_ellipe(1 - m1)) < 1e-15
    # the coefficient of ln(m1) in K tends to 1/2, in E to 0 (as m1 -> 0)
    pk, qk, pe, qe = ellip_split(0.0)
    assert abs(qk - 0.5) < 1e-15 and qe == 0.0 and abs(pk - np.log(4.0)) < 1e-15
    assert ellipk_m1(0.0) == np.inf and ellipe_m1(0.0) == 1.0
