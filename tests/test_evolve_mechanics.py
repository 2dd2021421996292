"""Mechanics on the Fourier grid: the spectral force against the panel membrane force, the
forward-mode Jacobian and its dual numbers, the geometric derivative of the single layer,
and the profile derivatives in the polar parameter."""
import numpy as np
import pytest

from tether.evolve import mechanics as mech
from tether.evolve.dual import Dual, apply, sqrt
from tether.evolve.frame import Frame
from tether.evolve.initial import prolate_grid
from tether.evolve.mechanics import grid_velocity, kernel_derivative
from tether.evolve.profiles import SpectralProfile
from tether.evolve.spectral import basis
from tether.surface.membrane import traction_jump


def test_spectral_force_of_spheroid_matches_panel_membrane_force():
    # both are spectral; they differ by rounding amplified in the 4th derivative near the
    # poles (~ eps N^4: 3e-7 relative here), not by truncation
    B = basis(64)
    r, z = prolate_grid(0.93, 64)
    gam = 0.3 + 0.2 * np.cos(B.theta)
    t = mech.shape_terms(B, r, z, gam, 5.0, 0.0)
    mer = mech.meridian(B, r, z)
    ref = traction_jump(mer, (B.Ec0 @ gam).reshape(mer.r.shape), 5.0)
    N = B.N
    got = np.concatenate([B.Es0 @ t["Df"][:N], B.Ec0 @ t["Df"][N:]])
    assert np.max(np.abs(got - ref)) < 1e-6 * np.max(np.abs(ref))


def test_forward_mode_jacobian_matches_finite_differences():
    B = basis(48)
    r, z = prolate_grid(0.93, 48)
    gam = 1.0 + 0.5 * np.cos(B.theta)
    J = mech.shape_terms(B, r, z, gam, 30.0, 0.1, with_jacobian=True)["jacobian"]
    th = B.theta
    d = np.concatenate([np.sin(2 * th) * 1e-5, np.cos(3 * th) * 1e-5])
    p = mech.shape_terms(B, r + d[:48], z + d[48:], gam, 30.0, 0.1)["Df"]
    m = mech.shape_terms(B, r - d[:48], z - d[48:], gam, 30.0, 0.1)["Df"]
    fd = 0.5 * (p - m)
    assert np.max(np.abs(fd - J @ d)) < 1e-6 * np.max(np.abs(fd))


def test_dual_numbers_follow_the_chain_rule():
    # f(x) = sqrt(x) * x / (1 + x) - 2 / x + D x with constants mixed in, against the
    # analytic Jacobian; numpy arrays on the left defer to the Dual
    x = np.array([0.5, 1.5, 2.0])
    D = np.array([[1.0, 2.0, 0.0], [0.0, 1.0, -1.0], [3.0, 0.0, 1.0]])
    c = np.array([1.0, 2.0, 3.0])
    X = Dual(x, np.eye(3))
    f = sqrt(X) * X / (1.0 + X) - 2.0 / X + apply(D, X) + c * X ** 2
    s = np.sqrt(x)
    df = (1.5 * s * (1 + x) - s * x) / (1 + x) ** 2 + 2.0 / x ** 2 + 2.0 * c * x
    assert isinstance(f, Dual)
    assert np.allclose(f.d, np.diag(df) + D, rtol=1e-14, atol=1e-14)
    assert np.allclose(f.v, s * x / (1 + x) - 2 / x + D @ x + c * x ** 2, rtol=1e-15)


@pytest.fixture(scope="module")
def prolate():
    N = 32
    B = basis(N)
    r, z = prolate_grid(0.93, N)
    fr = Frame(B, r, z, 50.0, 0.0)
    return B, r, z, fr.Df, fr.u


def test_grid_velocity_is_the_frames_velocity(prolate):
    B, r, z, Df, u = prolate
    assert np.max(np.abs(grid_velocity(B, r, z, Df) - u)) <= 1e-14 * np.max(np.abs(u))


def test_kernel_derivative_identities(prolate):
    # at fixed traction per area the velocity is invariant under a shift along z and
    # scales like the shape (kernel ~ 1/length, area element ~ length^2): K e_z = 0 and
    # K X = S(X) Df.  One-sided differences (eps 1e-7): measured 4e-6 and 9e-6 relative
    B, r, z, Df, u = prolate
    N = B.N
    K = kernel_derivative(B, r, z, Df)
    scale = np.max(np.abs(u))
    shift = np.concatenate([np.zeros(N), np.ones(N)])
    assert np.max(np.abs(K @ shift)) < 3e-5 * scale
    assert np.max(np.abs(K @ np.concatenate([r, z]) - u)) < 3e-5 * scale
    # and the error is that of the differences: ten times the step, ~ten times the defect
    K6 = kernel_derivative(B, r, z, Df, eps=1e-6)
    d7 = np.max(np.abs(K @ shift))
    d6 = np.max(np.abs(K6 @ shift))
    assert 3.0 < d6 / d7 < 30.0, (d6, d7)


def test_kernel_derivative_against_central_differences(prolate):
    B, r, z, Df, _ = prolate
    N = B.N
    K = kernel_derivative(B, r, z, Df)
    X0 = np.concatenate([r, z])
    for j in (0, N - 1, N + 5, 2 * N - 1):
        Xp, Xm = X0.copy(), X0.copy()
        Xp[j] += 1e-6
        Xm[j] -= 1e-6
        central = (grid_velocity(B, Xp[:N], Xp[N:], Df)
                   - grid_velocity(B, Xm[:N], Xm[N:], Df)) / 2e-6
        # measured <= 3.3e-6
        assert np.max(np.abs(K[:, j] - central)) < 2e-5 * np.max(np.abs(central)), j


def test_jacobian_correction_is_added_to_the_frozen_kernel_jacobian(prolate):
    B, r, z, Df, _ = prolate
    N = B.N
    K = np.random.default_rng(3).standard_normal((2 * N, 2 * N))
    plain = Frame(B, r, z, 50.0, 0.0)
    corrected = Frame(B, r, z, 50.0, 0.0, jacobian_correction=K)
    Z, DZ = plain.jacobian()
    Zk, DZk = corrected.jacobian()
    assert np.array_equal(Zk, Z + K)
    assert np.array_equal(DZk, DZ + plain.Div @ K)


def test_profile_derivatives_of_the_unit_sphere():
    # r = sin(theta), z = -cos(theta): every derivative is known exactly; rounding grows
    # like eps N^p with the order p (measured 2.2e-12 for p = 3)
    B = basis(32)
    th = B.theta
    prof = SpectralProfile(B, np.sin(th), -np.cos(th), 2.0 + np.cos(2.0 * th))
    t = np.linspace(0.0, np.pi, 7)
    assert np.allclose(prof.r_theta(t), np.sin(t), atol=1e-14)
    assert np.allclose(prof.r_theta(t, 1), np.cos(t), atol=1e-13)
    assert np.allclose(prof.r_theta(t, 3), -np.cos(t), atol=1e-10)
    assert np.allclose(prof.z_theta(t, 1), np.sin(t), atol=1e-13)
    assert np.allclose(prof.z_theta(t, 2), np.cos(t), atol=1e-11)
    assert np.allclose(prof.gamma_theta(t), 2.0 + np.cos(2.0 * t), atol=1e-14)
    assert np.allclose(prof.gamma_theta(t, 1), -2.0 * np.sin(2.0 * t), atol=1e-12)


def test_kernel_derivative_along_directions_is_the_product(prolate):
    # K D from m assemblies equals K @ D from 2N: the shift and the dilation directions
    # (where K's exact products are 0 and u) and a random one, to the differences' error
    B, r, z, Df, u = prolate
    N = B.N
    K = kernel_derivative(B, r, z, Df)
    rng = np.random.default_rng(5)
    D = np.column_stack([np.concatenate([np.zeros(N), np.ones(N)]),
                         np.concatenate([r, z]), rng.standard_normal(2 * N)])
    KD = kernel_derivative(B, r, z, Df, directions=D)
    scale = np.max(np.abs(u))
    assert KD.shape == (2 * N, 3)
    for j in range(3):
        size = np.max(np.abs(D[:, j]))
        assert np.max(np.abs(KD[:, j] - K @ D[:, j])) < 1e-4 * scale * size, j


def test_corrected_stage_solve_is_the_w_method_of_the_corrected_w(prolate):
    # stage_solve with a deflation (U, Wl) solves (I - c W') k = v for W' = W + U Wl^T,
    # whatever U and Wl are (Sherman-Morrison-Woodbury on the LU of I - c W)
    B, r, z, _, _ = prolate
    N = B.N
    fr = Frame(B, r, z, 50.0, 0.0)
    W = fr.frozen_jacobian()
    rng = np.random.default_rng(3)
    U, Wl = 300.0 * rng.standard_normal((2 * N, 2)), rng.standard_normal((2 * N, 2)) / N
    v = rng.standard_normal(2 * N)
    c = 2e-3
    k0 = fr.stage_solve(c, v)
    assert np.allclose((np.eye(2 * N) - c * W) @ k0, v, rtol=0, atol=1e-9 * np.abs(v).max())
    fr.deflation = (U, Wl)
    k = fr.stage_solve(c, v)
    assert np.allclose((np.eye(2 * N) - c * (W + U @ Wl.T)) @ k, v, rtol=0,
                       atol=1e-9 * np.abs(v).max())


def test_mode_correction_is_the_exact_jacobian_minus_w(prolate):
    # (J - W) V against the whole exact Jacobian of tether.evolve.stability
    from tether.evolve.stability import linearise
    B, r, z, _, _ = prolate
    lin = linearise(B, r, z, 50.0, full=True, pressure="none")
    fr = lin.frame
    V = np.random.default_rng(5).standard_normal((2 * B.N, 2))
    corr = fr.mode_correction(V)
    ref = (lin.J - lin.W) @ V
    assert np.max(np.abs(corr - ref)) <= 1e-5 * np.max(np.abs(ref))
    # along an eigenpair of W, mode_rates is the exact Jacobian's rate w . J v
    lam, Vm, Wl = fr.positive_modes(lam_min=-np.inf, count=1)
    rate = (Wl.T @ lin.J @ Vm)[0, 0]
    assert fr.mode_rates(lam, Vm, Wl)[0] == pytest.approx(rate, rel=1e-5,
                                                          abs=1e-5 * abs(lam[0]))


def test_positive_modes_are_eigenpairs_of_w(prolate):
    B, r, z, _, _ = prolate
    fr = Frame(B, r, z, 50.0, 0.0, pressure="none")
    W = fr.frozen_jacobian()
    # the rightmost real eigenvalue (0.84 here; the next ones are the neutral modes of
    # translation, area and volume, near-degenerate, so only this one is well conditioned)
    lam, V, Wl = fr.positive_modes(lam_min=-np.inf, count=1)
    scale = np.abs(W).max()
    assert lam[0] > 0.1
    assert np.allclose(W @ V, V * lam, rtol=0, atol=1e-9 * scale)
    assert np.allclose(Wl.T @ W, lam[:, None] * Wl.T, rtol=0,
                       atol=1e-9 * scale * np.abs(Wl).max())
    assert (Wl.T @ V)[0, 0] == pytest.approx(1.0, abs=1e-12)
    # the frozen W keeps div_s u = 0: its range is divergence-free at the grid nodes
    assert np.max(np.abs(fr.Div @ W)) <= 1e-8 * scale
    assert fr.positive_modes(lam_min=1e12) is None


def test_kernel_derivative_of_several_tractions_is_each_ones(prolate):
    # one assembly per column serves several tractions: the same as one at a time, to the
    # rounding of the products divided by the step (matrix against vector products)
    B, r, z, Df, u = prolate
    N = B.N
    other = 3.0 * np.concatenate([r, z])
    D = np.column_stack([np.concatenate([r, z]), np.concatenate([np.zeros(N), z])])
    both = kernel_derivative(B, r, z, np.column_stack([Df, other]), directions=D)
    assert both.shape == (2 * N, 2, 2)
    for k, traction in enumerate((Df, other)):
        one = kernel_derivative(B, r, z, traction, directions=D)
        assert np.max(np.abs(both[..., k] - one)) < 1e-7 * np.max(np.abs(one))


def test_stage_solve_is_the_w_method_stage_of_w(prolate):
    # stage_solve solves (I - c W) k = v, W = P Z the frozen-kernel Jacobian, through the
    # saddle-point system with the tension increment
    B, r, z, _, _ = prolate
    N = B.N
    fr = Frame(B, r, z, 50.0, 0.0)
    W = fr.frozen_jacobian()
    v = np.random.default_rng(3).standard_normal(2 * N)
    for c in (2e-3, 1e-1):
        k = fr.stage_solve(c, v)
        assert np.allclose((np.eye(2 * N) - c * W) @ k, v, rtol=0, atol=1e-9 * np.abs(v).max())
