"""Measurements (tether.analysis.measure) on synthetic meridians whose answers are known.

A synthetic vesicle is the surface r^2 = rho(z), rho the smooth maximum
eps log sum exp(rho_i / eps) of

* a mother sphere rho_M = R^2 - z^2,
* a tether: a slightly conical tube r_T(z) = a + alpha (z - z_j) (narrowest at the mother
  junction z_j = sqrt(R^2 - a^2), like the stationary tethers), capped inside the bulbs,
* a daughter ellipse rho_D = R2^2 (1 - ((z - z_D)/c2)^2) (a sphere for c2 = R2), placed so
  that its front meets the tube at z_dj = z_j + ell.

The meridian is traced by arclength from the front pole along the level set r^2 = rho(z)
(tangent (rho', 2 r)/|.|, regular at both poles) with DOP853 at rtol 1e-12, so r, z and
psi = atan2(2 r, rho'(z)) are smooth callables of s.  eps sets the joining width: the
corners are rounded over dz ~ eps / |Delta rho'|, and the measured values tend to the sharp
values (r = a, L = ell, ...) as eps -> 0.  Away from the joins the smooth maximum is exact
to exp(-gap/eps), so R and R2 are recovered to the integration tolerance.
"""
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.special import softmax

from tether.analysis.measure import TETHER_FIELDS, Profile, _crossings, measure

from helpers import observed_order


def level_set_profile(parts, z_front, eps, gamma=None, c_m_rear=np.nan, samples=4000):
    """Profile of r^2 = smax_eps(rho_i(z)); parts = [(rho_i, rho_i'), ...]."""
    def drho(z):
        v = np.array([p[0](z) for p in parts])
        d = np.array([p[1](z) for p in parts])
        return np.sum(softmax(v / eps, axis=0) * d, axis=0)

    def rhs(s, y):
        r, z = y
        d = drho(z)
        nrm = np.hypot(d, 2 * r)
        return [d / nrm, 2 * r / nrm]

    def rear(s, y):
        return y[0]
    rear.terminal, rear.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 100.0), [0.0, z_front], method="DOP853", rtol=1e-12,
                    atol=1e-13, dense_output=True, events=rear, first_step=1e-6)
    length = float(sol.t_events[0][0])

    def r(s):
        return sol.sol(np.asarray(s, dtype=float))[0]

    def z(s):
        return sol.sol(np.asarray(s, dtype=float))[1]

    def psi(s):
        rr, zz = sol.sol(np.asarray(s, dtype=float))
        return np.arctan2(2 * np.maximum(rr, 0.0), drho(zz))

    return Profile(length=length, r=r, z=z, psi=psi, gamma=gamma or z, c_m_rear=c_m_rear,
                   samples=samples)


def tethered(R=1.0, a=0.1, alpha=0.02, ell=2.0, R2=0.3, c2=None, eps_rel=0.02,
             gamma=None, samples=4000, cM=None):
    """Mother + conical tether + daughter (eps = eps_rel a^2); returns (profile, expected).

    The mother is the ellipse of equatorial radius R and axial semi-axis cM (a sphere for
    cM = R), the daughter that of R2 and c2."""
    c2 = R2 if c2 is None else c2
    cM = R if cM is None else cM
    eps = eps_rel * a * a
    z_j = cM * np.sqrt(1 - (a / R) ** 2)

    def r_T(z):
        return a + alpha * (z - z_j)
    z_dj = z_j + ell
    a_dj = r_T(z_dj)
    z_D = z_dj + c2 * np.sqrt(1 - (a_dj / R2) ** 2)
    lo, hi = 0.0, z_D          # the tube's (hemispherical) caps are hidden in the bulbs
    parts = [
        (lambda z: R * R * (1 - (z / cM) ** 2), lambda z: -2 * R * R * z / cM ** 2),
        (lambda z: r_T(z) ** 2 - np.maximum(lo - z, 0) ** 2 - np.maximum(z - hi, 0) ** 2,
         lambda z: 2 * alpha * r_T(z) + 2 * np.maximum(lo - z, 0) - 2 * np.maximum(z - hi, 0)),
        (lambda z: R2 * R2 * (1 - ((z - z_D) / c2) ** 2),
         lambda z: -2 * R2 * R2 * (z - z_D) / c2 ** 2),
    ]
    prof = level_set_profile(parts, -cM, eps, gamma=gamma, c_m_rear=c2 / R2 ** 2,
                             samples=samples)
    # slope jump of rho at the two joins, which sets their widths dz ~ eps / jump
    slope_M = 2 * R * R * z_j / cM ** 2
    jump_M = slope_M + 2 * alpha * a
    jump_D = 2 * R2 * R2 * (z_D - z_dj) / c2 ** 2 - 2 * alpha * a_dj
    # the neck (minimum of r) sits past z_j where the mother's weight w_M/w_T = alpha a / z_j
    neck_shift = eps * np.log(slope_M / (2 * alpha * a)) / slope_M if alpha > 0 else np.inf
    return prof, dict(R=R, a=a, alpha=alpha, ell=ell, R2=R2, c2=c2, cM=cM, eps=eps, z_j=z_j,
                      z_dj=z_dj, a_dj=a_dj, z_D=z_D, dz_M=eps / jump_M, dz_D=eps / jump_D,
                      neck_shift=neck_shift)


# ------------------------------------------------------------------ tethered shapes
@pytest.mark.parametrize("eps_rel", [0.04, 0.01])
def test_tethered_shape_geometry(eps_rel):
    prof, e = tethered(eps_rel=eps_rel)
    m = measure(prof)
    assert m["has_tether"] is True
    # bulbs: far from the joins the smooth maximum is exact (measured errors ~1e-11)
    assert abs(m["mother_radius"] - e["R"]) < 1e-9
    assert abs(m["daughter_radius"] - e["R2"]) < 1e-9
    # neck: a <= r <= sqrt(a^2 + eps ln 2) + alpha * shift; at the predicted position
    z_t = float(prof.z(m["neck_s"]))
    assert abs((z_t - e["z_j"]) / e["neck_shift"] - 1) < 0.05
    bound = np.sqrt(e["a"] ** 2 + e["eps"] * np.log(2)) - e["a"] + e["alpha"] * e["neck_shift"]
    assert 0 < m["tether_radius"] - e["a"] < bound
    # daughter junction within a few joining widths of the sharp corner (measured 5 dz_D)
    z_dj = float(prof.z(m["daughter_junction_s"]))
    assert 0 < z_dj - e["z_dj"] < 10 * e["dz_D"]
    assert abs(m["tether_length"] - e["ell"]) < e["neck_shift"] + 10 * e["dz_D"]
    assert abs(m["aspect_ratio"] - m["tether_length"] / (2 * m["tether_radius"])) < 1e-12
    # tensions are read at the right places (gamma = z here)
    assert m["junction_tension"] == pytest.approx(z_t, abs=1e-12)
    assert m["daughter_tension"] == pytest.approx(e["z_D"] + e["c2"], abs=1e-9)  # rear pole
    assert m["daughter_tension_equator"] == pytest.approx(e["z_D"], abs=1e-9)
    # the shape's overall aspect ratio (z extent over the mother's diameter)
    assert m["shape_aspect_ratio"] == pytest.approx(
        (e["z_D"] + e["c2"] + e["R"]) / (2 * e["R"]), abs=1e-9)


def test_measurements_converge_as_the_joins_sharpen():
    # measured: r - a = 2.9e-5, 1.4e-5, 7.2e-6, 3.6e-6 (order 1.0); |L - ell| = 2.1e-3,
    # 1.3e-3, 7.8e-4, 4.6e-4 (order 0.73: the daughter junction shifts like eps log(1/eps))
    eps_rel = np.array([0.04, 0.02, 0.01, 0.005])
    dr, dL = [], []
    for er in eps_rel:
        prof, e = tethered(eps_rel=er)
        m = measure(prof)
        dr.append(m["tether_radius"] - e["a"])
        dL.append(abs(m["tether_length"] - e["ell"]))
    assert abs(observed_order(eps_rel, dr) - 1.0) < 0.05
    assert 0.6 < observed_order(eps_rel, dL) < 1.05
    assert dL[-1] < 1e-3 * 2.0


def test_alternative_definitions():
    # elliptic daughter (equatorial radius R2 = 0.3, axial semi-axis c2 = 0.25)
    prof, e = tethered(c2=0.25, eps_rel=0.01)
    m = measure(prof)
    z_t = float(prof.z(m["neck_s"]))
    # along the meridian: the tube is a cone of slope alpha, L_arc ~ L sqrt(1 + alpha^2)
    assert m["tether_length_arc"] > m["tether_length"]
    assert abs(m["tether_length_arc"] - m["tether_length"] * np.hypot(1, e["alpha"])) < 3e-3
    # up to the front of the daughter's equatorial sphere: z_D - R2 - z_t
    assert m["tether_length_sphere"] == pytest.approx(e["z_D"] - e["R2"] - z_t, abs=1e-9)
    # up to r = 2 r: on the daughter's front, where the ellipse has radius 2 r
    z2 = e["z_D"] - e["c2"] * np.sqrt(1 - (2 * m["tether_radius"] / e["R2"]) ** 2)
    assert abs(m["tether_length_2r"] - (z2 - z_t)) < 1e-3
    # curvature radius at the rear pole R2^2 / c2 (= 0.36) against the equatorial 0.3: the
    # two daughter radii differ by 20 % here, as they do (~15 %) on the computed shapes
    assert m["daughter_radius_pole"] == pytest.approx(e["R2"] ** 2 / e["c2"], rel=1e-12)
    assert m["daughter_radius"] == pytest.approx(e["R2"], abs=1e-9)
    # without a rear-pole curvature the pole radius is NaN, the rest unchanged
    prof.c_m_rear = np.nan
    m2 = measure(prof)
    assert np.isnan(m2["daughter_radius_pole"]) and m2["tether_length"] == m["tether_length"]
    # spherical daughter: the two daughter radii agree, and the 'sphere' length is shorter
    # than the junction length by the cap R2 - sqrt(R2^2 - r_dj^2)
    prof, e = tethered(eps_rel=0.01)
    m = measure(prof)
    assert m["daughter_radius_pole"] == pytest.approx(m["daughter_radius"], rel=1e-9)
    cap = e["R2"] - np.sqrt(e["R2"] ** 2 - e["a_dj"] ** 2)
    assert abs(m["tether_length"] - m["tether_length_sphere"] - cap) < 2e-3


def test_model_length_two_spheres_and_a_tube():
    # two spheres (R = 1, R2 = 0.3) joined by a tube: the sphere-cylinder-sphere length is the
    # gap between the two spheres, z_D - R2 - R, exactly (the poles are far from the joins,
    # where the smooth maximum is exact): the tube length ell less the two caps it hides
    prof, e = tethered(eps_rel=0.01)
    m = measure(prof)
    assert m["vesicle_length"] == pytest.approx(e["z_D"] + e["R2"] + e["R"], abs=1e-10)
    gap = e["z_D"] - e["R2"] - e["R"]
    assert m["tether_length_model"] == pytest.approx(gap, abs=1e-9)
    caps = (e["R"] - e["z_j"]) + (e["R2"] - np.sqrt(e["R2"] ** 2 - e["a_dj"] ** 2))
    assert gap == pytest.approx(e["ell"] - caps, abs=1e-12)
    # spherical daughter: both daughter radii, hence both model lengths, agree
    assert m["tether_length_model_pole"] == pytest.approx(m["tether_length_model"], abs=1e-9)
    # with bulbs that are exact spheres the neck lies inside the mother's sphere (z_t < R)
    # and the flare inside the daughter's, so the model length is the shorter one here; on
    # the computed shapes the mother's rear is drawn out behind its sphere and the order is
    # reversed (docs/measurements.md)
    assert float(prof.z(m["neck_s"])) < e["R"]
    assert m["tether_length_model"] < m["tether_length"]


def test_model_length_with_elliptic_bulbs():
    # elliptic daughter (R2 = 0.3 equatorial, c2 = 0.25 axial): the pole version uses the
    # curvature radius R2^2 / c2 = 0.36 for the daughter sphere
    prof, e = tethered(c2=0.25, eps_rel=0.01)
    m = measure(prof)
    extent = e["z_D"] + e["c2"] + e["R"]
    assert m["vesicle_length"] == pytest.approx(extent, abs=1e-10)
    assert m["tether_length_model"] == pytest.approx(extent - 2 * e["R"] - 2 * e["R2"],
                                                     abs=1e-9)
    assert m["tether_length_model_pole"] == pytest.approx(
        extent - 2 * e["R"] - 2 * e["R2"] ** 2 / e["c2"], abs=1e-9)
    # a mother that is not quite spherical (prolate, axial semi-axis cM = 1.05 R): the model
    # replaces it by the sphere of its equatorial radius, so the mother's elongation enters
    # the tether length twice: L_model = (gap between the bulbs' surfaces) + 2 (cM - R)
    prof, e = tethered(cM=1.05, eps_rel=0.01)
    m = measure(prof)
    assert m["mother_radius"] == pytest.approx(e["R"], abs=1e-9)
    surface_gap = e["z_D"] - e["R2"] - e["cM"]
    assert m["tether_length_model"] == pytest.approx(
        surface_gap + 2 * (e["cM"] - e["R"]), abs=1e-9)


def test_sampling_grid_does_not_move_the_results():
    # the grid only brackets crossings (brentq to 1e-14) and the psi minimum; the flat
    # minimum of psi fixes the daughter junction to ~sqrt(eps) of the arclength only
    m1 = measure(tethered(samples=4000)[0])
    m2 = measure(tethered(samples=16000)[0])
    for k in ("tether_radius", "mother_radius", "daughter_radius", "neck_s", "daughter_s",
              "tether_length_sphere", "tether_length_2r", "vesicle_length",
              "tether_length_model", "tether_length_model_pole"):
        assert m1[k] == pytest.approx(m2[k], rel=1e-11, abs=1e-12), k
    for k in ("tether_length", "tether_length_arc", "daughter_junction_s"):
        assert m1[k] == pytest.approx(m2[k], rel=1e-6), k


# ------------------------------------------------------------------ shapes without tether
def _assert_no_tether(m):
    assert m["has_tether"] is False
    for k in TETHER_FIELDS:
        assert np.isnan(m[k]), k
    assert np.isfinite(m["mother_radius"]) and np.isfinite(m["shape_aspect_ratio"])


def test_spheroid_and_pear_have_no_tether():
    # prolate spheroid 1.5 x 0.8: mother radius = equatorial radius
    a, b = 1.5, 0.8
    prof = level_set_profile([(lambda z: b * b * (1 - (z / a) ** 2),
                               lambda z: -2 * b * b * z / a ** 2)], -a, 1.0)
    m = measure(prof)
    _assert_no_tether(m)
    assert m["mother_radius"] == pytest.approx(b, abs=1e-10)
    assert m["shape_aspect_ratio"] == pytest.approx(a / b, abs=1e-9)
    # pear (egg): r^2 = (1 - z^2)(1 + 0.4 z)^2, one maximum of r, no neck
    prof = level_set_profile([(lambda z: (1 - z * z) * (1 + 0.4 * z) ** 2,
                               lambda z: -2 * z * (1 + 0.4 * z) ** 2
                               + 0.8 * (1 - z * z) * (1 + 0.4 * z))], -1.0, 1.0)
    _assert_no_tether(measure(prof))


def test_bud_with_a_short_neck_is_not_a_tether():
    # two overlapping spheres (1 and 0.6, centres 1.3 apart): a neck of radius ~0.4 but no
    # tube: L < 4 r and R2 < 1.5 r
    eps = 1e-3
    prof = level_set_profile([(lambda z: 1 - z * z, lambda z: -2 * z),
                              (lambda z: 0.36 - (z - 1.3) ** 2, lambda z: -2 * (z - 1.3))],
                             -1.0, eps)
    _assert_no_tether(measure(prof))


def test_tether_threshold_is_four_radii():
    # a tube of length ell with a = 0.1: a tether when L >= 4 r (aspect ratio >= 2)
    m_short = measure(tethered(ell=0.38, eps_rel=0.01)[0])
    m_long = measure(tethered(ell=0.42, eps_rel=0.01)[0])
    _assert_no_tether(m_short)
    assert m_long["has_tether"] is True and m_long["aspect_ratio"] >= 2
    # a daughter smaller than 1.5 r is no daughter
    _assert_no_tether(measure(tethered(R2=0.14, alpha=0.002, eps_rel=0.01)[0]))


# ------------------------------------------------------------------ robustness
def test_crossings_at_grid_points_and_plateaus():
    s = np.linspace(0.0, 1.0, 11)              # 0.5 is a sample: f = 0 there exactly
    assert np.array_equal(_crossings(lambda x: np.asarray(x) - 0.5, s, 0.0, +1), [0.5])
    assert _crossings(lambda x: np.asarray(x) - 0.5, s, 0.0, -1).size == 0
    # a touch is not a crossing
    assert _crossings(lambda x: -(np.asarray(x) - 0.5) ** 2, s, 0.0, 0).size == 0
    # a plateau at the value between opposite signs: one crossing at its first sample
    def plateau(x):
        x = np.asarray(x)
        return np.where(x < 0.3, -1.0, np.where(x > 0.6, 1.0, 0.0))
    assert np.allclose(_crossings(plateau, s, 0.0, +1), [0.3])


def test_uniform_tube_is_still_a_tether():
    # alpha = 0: along the tube psi = pi/2 to the last bit (the bulbs' weights underflow),
    # r has no strict minimum.  The neck is the start of the plateau (the first point at the
    # minimum radius, the mother junction): _crossings must treat the plateau as one
    # crossing, else no neck is found.  measured: r - a = -1.6e-11, L - ell = -1.5e-3
    prof, e = tethered(alpha=0.0, eps_rel=0.01)
    m = measure(prof)
    assert m["has_tether"] is True
    assert abs(m["tether_radius"] - e["a"]) < 1e-9
    assert abs(m["tether_length"] - e["ell"]) < 5e-3
    assert 0 < float(prof.z(m["neck_s"])) - e["z_j"] < 5e-3
