"""The probes of the stationary solver (tether.steady.stall): exact cases (resampled panel
polynomials, the normal and tangential components, power iteration on linear maps,
singular values of a known matrix, a prediction of zero length) and the pear (0.93, 100)
of the suite, where every probe must find a well-resolved, well-conditioned,
contracting problem.  The dense SVDs (dumbbells, the pear's frozen-traction Jacobian)
are marked slow."""
import pickle

import numpy as np
import pytest
import scipy.sparse as sp

from helpers import dumbbell
from tether.bie.rigid import ResistanceOperator
from tether.steady import shape_equation as se
from tether.steady.collocation import Mesh
from tether.steady.problem import ShapeProblem
from tether.steady.solve import solve_state
from tether.steady.stall import continue_through, default_settings_trace, \
    equilibrated_svd, extreme_singular_values, frozen_shapes_along_modes, \
    frozen_smallest_singular_value, near_null_mode_profile, normal_and_tangential, \
    outer_eigenvalue, power_ratio, predictor_errors, resampled_meridian, rounding_noise, \
    scaled_frozen_jacobian, split_mesh, thin_tether_settings, traction_refinement
from tether.steady.state import THIN_TETHER_SWITCHES, ConvergenceError, state_meridian, \
    state_scale


@pytest.fixture(scope="module")
def pear(pear_continuation):
    """(0.93, 100) and the state before it on the path (the suite's shared copy)."""
    st, _ = pickle.loads(pear_continuation)
    return st, st.info["previous"]


def test_thin_tether_settings():
    s = thin_tether_settings(600)
    assert all(getattr(s, name) for name in THIN_TETHER_SWITCHES)
    assert not s.newton_krylov and s.max_panels == 600


def test_split_mesh():
    mesh = Mesh(np.array([0.0, 0.25, 1.0]), 16)
    two = split_mesh(mesh)
    assert np.array_equal(two.breaks, [0.0, 0.125, 0.25, 0.625, 1.0]) and two.n == 16
    more = split_mesh(mesh, 1, 24)
    assert np.array_equal(more.breaks, mesh.breaks) and more.n == 24
    with pytest.raises(ValueError, match="factor"):
        split_mesh(mesh, 0)


def test_resampled_meridian_is_the_states_panel_polynomials(pear):
    st, _ = pear
    # on the state's own mesh: the state's meridian
    mer, psi = resampled_meridian(st, st.mesh)
    own = state_meridian(st.mesh, st.X)
    for a, b in ((mer.r, own.r), (mer.z, own.z), (mer.dr, own.dr), (mer.dz, own.dz)):
        assert np.max(np.abs(a - b)) < 1e-13
    assert np.max(np.abs(psi - st.nodes[..., se.PSI])) < 1e-13
    # on split panels the same polynomials (degree n - 1 on every half): interpolated back
    # at the state's nodes they are the state's values to rounding
    fine = split_mesh(st.mesh, 2)
    mer2, psi2 = resampled_meridian(st, fine)
    assert mer2.r.shape == (2 * st.mesh.n_panels, st.mesh.n)
    for values, comp in ((mer2.r, se.R), (mer2.z, se.Z), (psi2, se.PSI)):
        back = fine.interpolate(values[..., None], st.mesh.nodes)[..., 0]
        assert np.max(np.abs(back - st.nodes[..., comp])) < 1e-12


def test_normal_and_tangential_components_on_a_meridian():
    mer = dumbbell(0.1)
    psi = np.arctan2(mer.dz, mer.dr)
    nr, nz = mer.normal
    tr, tz = mer.tangent
    t_n, t_tau = normal_and_tangential(3.0 * nr - 2.0 * tr, 3.0 * nz - 2.0 * tz, psi)
    assert np.max(np.abs(t_n - 3.0)) < 1e-13 and np.max(np.abs(t_tau + 2.0)) < 1e-13


def test_traction_refinement_of_the_pear(pear):
    st, _ = pear
    out = traction_refinement(st)
    P, n = st.mesh.n_panels, st.mesh.n
    assert out["split"]["unknowns"] == 2 * 2 * P * n
    assert out["order24"]["unknowns"] == 2 * P * 24
    # the pear's traction is resolved: refining changes it at rounding level only
    for key in ("split", "order24", "split_uniform_pressure", "order24_uniform_pressure"):
        assert 0 < out[key]["t_n"] < 1e-9 and 0 < out[key]["t_tau"] < 1e-9
    # ... and its neck is not thin: fixing the compartment pressures changes nothing
    assert out["split"] == out["split_uniform_pressure"]


@pytest.fixture(scope="module")
def dumbbells():
    """The near-null mode of two dumbbells, tubes of radius 0.02 and 0.01 (two dense
    SVDs of order 1536)."""
    out = {}
    for neck in (0.02, 0.01):
        mer = dumbbell(neck)
        op = ResistanceOperator(mer)
        out[neck] = mer, op, *equilibrated_svd(op)
    return out


@pytest.mark.slow
def test_the_smallest_singular_value_falls_as_the_tube_radius_to_the_fourth(dumbbells):
    # the compartment mode's flux through the tube is ~ r^4 / L of the pressure difference
    ratio = {neck: s[-1] / s[0] for neck, (_, _, s, _) in dumbbells.items()}
    assert 12 < ratio[0.02] / ratio[0.01] < 20          # 2^4 = 16
    for _, _, s, _ in dumbbells.values():
        assert np.all(np.diff(s) <= 0) and s[-2] > 100 * s[-1]    # one near-null mode


@pytest.mark.slow
def test_the_near_null_mode_is_a_pressure_difference_of_the_bulbs(dumbbells):
    mer, op, _, Vt = dumbbells[0.01]
    daughter, mother = (mer.z > 1.1).ravel(), (mer.z < 0.1).ravel()
    out = near_null_mode_profile(mer, op, Vt[-1] * op.col_scale, daughter, mother)
    assert out["mode_normal_share"] > 0.999
    d, m = out["mode_mean_tn_daughter"], out["mode_mean_tn_mother"]
    assert d * m < 0                                    # pushed on one, pulled on the other
    assert out["mode_spread_daughter"] < 1e-5 * abs(d)  # uniform on the bulb
    # the larger bulb (the mother) balances the daughter's force with a smaller pressure
    assert 5 < abs(d / m) < 50


def test_rounding_noise_is_the_linear_response_to_the_perturbation(pear):
    st, _ = pear
    op = ResistanceOperator(state_meridian(st.mesh, st.X))
    _, Vt = equilibrated_svd(op)
    small, large = (rounding_noise(st, op, Vt, np.random.default_rng(3), relative=eps)
                    for eps in (1e-9, 1e-8))
    for key in ("plain", "uniform_pressure"):
        assert 9.5 < large[f"noise_{key}"] / small[f"noise_{key}"] < 10.5
        assert 0 <= small[f"noise_share_mode1_{key}"] <= 1
    # at rounding level (1e-15) the well-conditioned pear's traction barely moves
    eps = rounding_noise(st, op, Vt, np.random.default_rng(3))
    assert eps["noise_plain"] < 1e-10 and eps["pressure_correction"] == 0.0


def test_frozen_shapes_move_with_the_amplitude(pear):
    st, _ = pear
    op = ResistanceOperator(state_meridian(st.mesh, st.X))
    _, Vt = equilibrated_svd(op)
    X0, small = frozen_shapes_along_modes(st, Vt, op.col_scale, (1, 2), amplitude=1e-5)
    _, large = frozen_shapes_along_modes(st, Vt, op.col_scale, (1, 2), amplitude=2e-5)
    scale = state_scale(st.layout, X0)
    assert np.max(np.abs(X0 - st.X) / scale) < 1e-8          # the state's own shape
    for k in (1, 2):
        a, b = (small[k] - X0) / scale, (large[k] - X0) / scale
        assert np.max(np.abs(a)) > 0
        assert np.max(np.abs(b - 2 * a)) < 1e-3 * np.max(np.abs(b))    # linear response


def test_power_ratio_of_linear_maps():
    fixed = (np.array([1.0, 2.0]), np.array([3.0]))

    def linear(factors):
        return lambda a, b: (fixed[0] + factors[0] * (a - fixed[0]),
                             fixed[1] + factors[1] * (b - fixed[1]))

    start = (fixed[0] + 1.0, fixed[1] + 1.0)
    # one factor 0.5: every ratio is 0.5 exactly
    mu, spread, distance = power_ratio(linear((np.array([0.5, 0.5]), 0.5)), fixed, start, 14)
    assert mu == 0.5 and spread == 0.0
    assert distance == pytest.approx(0.5 ** 14 * np.sqrt(3) / np.sqrt(14), rel=1e-12)
    # eigenvalues 1.25, 0.8, 0.3: the leading one, contracting or not
    for lead in (0.8, 1.25):
        mu, spread, _ = power_ratio(linear((np.array([lead, 0.3]), 0.6 * lead)), fixed,
                                    start, 30)
        assert abs(mu - lead) < 1e-4 and spread < 1e-4

    calls = [0]

    def failing(a, b):
        calls[0] += 1
        if calls[0] > 3:
            raise ConvergenceError("no shape")
        return linear((np.array([0.5, 0.5]), 0.5))(a, b)

    # three iterates, two ratios; and none at all
    assert power_ratio(failing, fixed, start, 14)[:2] == (0.5, 0.0)
    assert all(np.isnan(power_ratio(failing, fixed, start, 14)))


def test_the_pears_outer_map_contracts(pear):
    st, _ = pear
    # the outer iteration converges at the pear: a contraction (mu ~ 0.3; its ratios
    # still spread by ~0.1, eigenvalues of similar size), the distance to the fixed
    # point down by more than 1e4 from the start's 1e-4
    out = outer_eigenvalue(st)
    assert 0.1 < out["mu"] < 0.6 and out["spread"] < 0.3 and out["distance"] < 1e-8
    plain = outer_eigenvalue(st, uniform_pressure=False)
    assert plain["mu"] == pytest.approx(out["mu"], rel=1e-6)    # no thin neck: same map


def test_scaled_frozen_jacobian_is_the_derivative_of_the_residual(pear, rng):
    st, _ = pear
    Js = scaled_frozen_jacobian(st)
    P = ShapeProblem(st.mesh, st.delta, st.bond)
    lay = P.layout
    xs = state_scale(lay, st.X)
    rs = np.concatenate([xs[:lay.n_colloc], np.ones(lay.size - lay.n_colloc)])
    e = rng.standard_normal(lay.size)
    h = 1e-6
    fd = (P.residual(st.X + h * xs * e, st.t_n, st.t_tau)
          - P.residual(st.X - h * xs * e, st.t_n, st.t_tau)) / (2 * h) / rs
    assert np.max(np.abs(Js @ e - fd)) < 1e-6 * np.max(np.abs(fd))


def test_extreme_singular_values_of_a_known_matrix(rng):
    s = np.array([10.0, 5.0, 2.0, 1.0, 0.1, 1e-3])
    Q1, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    Q2, _ = np.linalg.qr(rng.standard_normal((6, 6)))
    small, big = extreme_singular_values(sp.csc_matrix(Q1 @ np.diag(s) @ Q2.T))
    assert small == pytest.approx(1e-3, rel=1e-10) and big == pytest.approx(10.0, rel=1e-10)


@pytest.mark.slow
def test_frozen_smallest_singular_value_of_the_pear(pear):
    st, _ = pear
    out = frozen_smallest_singular_value(st)
    s = np.linalg.svd(scaled_frozen_jacobian(st).toarray(), compute_uv=False)
    assert out["sigma_min"] == pytest.approx(s[-1], rel=1e-6)
    assert out["sigma_max"] == pytest.approx(s[0], rel=1e-6)


@pytest.fixture(scope="module")
def pear_at_110(pear):
    st, prev = pear
    return solve_state(0.93, 110.0, seed=st)


def test_predictors_of_a_step_of_zero_length_and_of_a_short_step(pear, pear_at_110):
    st, prev = pear
    # to the state itself the secant predictor is the state: no error, Newton converges
    same = predictor_errors(prev, st, st)
    assert all(v < 1e-14 for v in same["secant"]["error"].values())
    assert same["secant"]["t_n"] < 1e-14 and same["secant"]["t_tau"] < 1e-14
    assert same["secant"]["newton"] == "converged" and "homotopy" not in same["secant"]
    step = predictor_errors(prev, st, pear_at_110)
    assert step["step"] == [prev.bond, 100.0, 110.0]
    for name in ("secant", "aligned"):
        assert set(step[name]["error"]) == set(se.COMPONENTS)
        assert 0 < max(step[name]["error"].values()) < 0.05
        assert step[name]["newton"] == "converged"


def test_default_settings_trace_of_a_pear_step(pear, pear_at_110):
    st, prev = pear
    out = default_settings_trace(st, prev, 110.0, max_panels=240)
    assert out["outcome"] == "converged" and out["bo"] == 110.0
    n = len(out["traction_change"])
    assert n == len(out["state_change"]) == len(out["velocity"]) >= 2
    assert out["traction_change"][-1] < 1e-9 < out["traction_change"][0]
    assert out["velocity"][-1] == pytest.approx(pear_at_110.velocity, rel=1e-8)


def test_continue_through_the_targets(pear, pear_at_110):
    st, prev = pear
    chain = continue_through(st, prev, [105.0, 110.0], thin_tether_settings(240), step=5.0)
    assert list(chain) == [105.0, 110.0]
    assert [s.bond for s in chain.values()] == [105.0, 110.0]
    assert chain[110.0].velocity == pytest.approx(pear_at_110.velocity, rel=1e-9)
