"""Resistance problem: rigid sphere and prolate spheroids up to aspect ratio 200."""
import numpy as np
import pytest

from tether.bie.exact import ellipsoid_traction, spheroid_drag
from tether.bie.rigid import PreconditionedResistance, ResistanceOperator, \
    NEAR_NULL, axis_pressure_rows, compartments, rigid_traction
from tether.surface.meridian import Meridian
from tether.surface.shapes import sphere, spheroid

from helpers import dumbbell, observed_order


def test_rigid_sphere_uniform_traction_and_stokes_drag():
    res = rigid_traction(sphere(1.0, 4))
    assert abs(res.drag - 6 * np.pi) < 1e-13 * 6 * np.pi
    assert np.max(np.abs(res.traction_z + 1.5)) < 1e-11
    assert np.max(np.abs(res.traction_r)) < 1e-11
    assert abs(res.null_component) < 1e-14 and res.residual < 1e-13


@pytest.mark.parametrize("ar, tol", [(1.0, 1e-12), (2.0, 1e-12), (5.0, 1e-12),
                                     (10.0, 1e-10), (50.0, 1e-10), (100.0, 1e-9),
                                     (200.0, 1e-8)])
def test_prolate_spheroid_drag(ar, tol):
    # tolerances: the targets (1e-10 up to AR 10, 1e-8 at AR 200); the
    # measured errors are near 1e-15 (BENCHMARKS.md)
    res = rigid_traction(spheroid(1.0, 1.0 / ar))
    exact = spheroid_drag(1.0, 1.0 / ar)
    assert abs(res.drag - exact) < tol * exact


@pytest.mark.parametrize("ar, tol", [(3.0, 1e-10), (10.0, 1e-10), (200.0, 3e-8)])
def test_prolate_spheroid_traction_distribution(ar, tol):
    # pointwise, relative to the local exact traction (which varies by 1/AR along the body);
    # at AR 200 the floor is the tip geometry itself (radius 2.5e-5 next to |z| = 1)
    mer = spheroid(1.0, 1.0 / ar)
    res = rigid_traction(mer)
    _, tz = ellipsoid_traction(mer, spheroid_drag(1.0, 1.0 / ar))
    err = np.hypot(res.traction_r, res.traction_z - tz) / np.abs(tz)
    assert np.max(err) < tol


def test_fine_mesh_traction_stays_accurate():
    # 2,048 unknowns on a sphere: LU of a bordered system lost 4 digits here (growth 1e5);
    # the deflated, equilibrated, refined solve must not
    res = rigid_traction(sphere(1.0, 64))
    assert np.max(np.hypot(res.traction_r, res.traction_z + 1.5)) < 1.5e-10


def test_oblate_spheroid_drag():
    for ar in (0.5, 0.1):
        res = rigid_traction(spheroid(ar, 1.0))
        exact = spheroid_drag(ar, 1.0)
        assert abs(res.drag - exact) < 1e-12 * exact


def test_drag_converges_at_panel_order():
    errs, hs = [], []
    for k in (4, 8, 16, 32):
        res = rigid_traction(spheroid(1.0, 0.5, n_uniform=k, n=4, grade=False))
        errs.append(abs(res.drag - spheroid_drag(1.0, 0.5)) / spheroid_drag(1.0, 0.5))
        hs.append(1.0 / k)
    assert observed_order(hs, errs) > 4.0, errs


# ------------------------------------------------------------------ thin necks
def test_axis_pressure_of_a_normal_layer_and_of_the_rigid_sphere():
    # the single layer of t = n on a closed surface has no flow and a pressure jump of 1
    # (inside 1, outside 0); the translating rigid sphere's interior is at rest with a
    # uniform pressure, zero by symmetry
    mer = sphere(1.0, 4)
    P = axis_pressure_rows(mer, [-0.6, 0.0, 0.5, 1.5, -2.0])
    nr, nz = mer.normal
    p = P @ np.concatenate([nr.ravel(), nz.ravel()])
    assert np.max(np.abs(p[:3] - 1.0)) < 1e-12 and np.max(np.abs(p[3:])) < 1e-12
    res = rigid_traction(mer)
    p = P[:3] @ np.concatenate([res.traction_r.ravel(), res.traction_z.ravel()])
    assert np.max(np.abs(p)) < 1e-12


def test_compartments_are_the_bulbs_between_thin_necks():
    centres, necks = compartments(dumbbell(0.01))
    assert len(centres) == 2 and len(necks) == 1
    assert abs(centres[0]) < 0.05 and 1.0 < centres[1] < 1.2 and 0.2 < necks[0] < 1.0
    for mer in (sphere(1.0, 4), spheroid(1.0, 0.1)):
        centres, necks = compartments(mer)
        assert len(centres) == 1 and len(necks) == 0


def test_uniform_pressure_fixes_the_compartment_mode_of_a_thin_neck():
    # a tube of radius ~0.01 between two bulbs: the deflated single layer has a singular
    # value ~6e-9 of the largest (a uniform normal traction on one bulb, which only drives
    # a Poiseuille flow through the tube); its amplitude is then set by rounding and the
    # quadrature error.  With uniform_pressure the interior pressures of the bulbs agree,
    # S t = e_z still holds to rounding, and geometric rounding noise no longer moves t
    # (measured: 1.8e-10 -> 8.9e-12 for relative perturbations of 1e-15)
    mer = dumbbell(0.01)
    plain = rigid_traction(mer)
    fixed = rigid_traction(mer, uniform_pressure=True)
    assert plain.compartments == 1 and fixed.compartments == 2
    assert fixed.pressure_mismatch > 1e-7                   # measured 1.2e-5
    assert fixed.residual < 1e-12 and fixed.residual_uncorrected == plain.residual
    centres, _ = compartments(mer)
    P = axis_pressure_rows(mer, centres)
    p = P @ np.concatenate([fixed.traction_r.ravel(), fixed.traction_z.ravel()])
    assert abs(p[1] - p[0]) < 1e-12
    assert abs(fixed.drag / plain.drag - 1) < 1e-12
    rng = np.random.default_rng(0)
    noisy = Meridian(r=mer.r * (1 + 1e-15 * rng.standard_normal(mer.r.shape)), z=mer.z,
                     dr=mer.dr, dz=mer.dz)
    scale = np.max(np.abs(plain.traction_z))

    def change(a, b):
        return max(np.max(np.abs(a.traction_r - b.traction_r)),
                   np.max(np.abs(a.traction_z - b.traction_z))) / scale

    noise_plain = change(rigid_traction(noisy), plain)
    noise_fixed = change(rigid_traction(noisy, uniform_pressure=True), fixed)
    assert noise_fixed < 0.1 * noise_plain, (noise_plain, noise_fixed)
    # a body without a thin neck is left alone, to the bit
    for body in (sphere(1.0, 4), spheroid(1.0, 0.2)):
        a, b = rigid_traction(body), rigid_traction(body, uniform_pressure=True)
        assert b.compartments == 1 and np.array_equal(a.traction_z, b.traction_z)


def test_a_neck_whose_mode_is_not_near_null_is_left_alone():
    # the compartment mode's gain falls as the tube's r^4 (the Poiseuille flux; same
    # length): 9.8e-7 / 1.4e-8 = 71 from r ~ 0.01 to 0.03, against 81 for r^4.  A wide neck
    # (tube 0.15 of the bulb's width, still below NECK_RATIO of the smaller bulb) has a
    # well-determined mode: the traction is left as solved, to the bit
    thin, thicker = (rigid_traction(dumbbell(k), uniform_pressure=True) for k in (0.01, 0.03))
    assert thin.neck_gain < NEAR_NULL and thin.compartments == 2
    assert 0.5 < thicker.neck_gain / thin.neck_gain / 3.0 ** 4 < 2.0
    mer = dumbbell(0.15)
    assert len(compartments(mer)[1]) == 1
    a, b = rigid_traction(mer), rigid_traction(mer, uniform_pressure=True)
    assert b.neck_gain > 1e2 * NEAR_NULL and b.compartments == 1
    assert np.array_equal(a.traction_z, b.traction_z) and b.pressure_correction == 0.0


def test_preconditioned_resistance_solves_a_nearby_shape():
    # GMRES on one shape's operator preconditioned by a neighbour's LU gives the LU
    # solution; from a far shape it falls back to factorising
    mer = spheroid(1.0, 0.2)
    near = Meridian(r=mer.r * 1.001, z=mer.z, dr=mer.dr * 1.001, dz=mer.dz)
    op = ResistanceOperator(mer)
    ref = rigid_traction(near)
    pre = PreconditionedResistance(near, op)
    res = rigid_traction(near, operator=pre)
    assert pre.fallback is None and 0 < res.krylov_iterations < 20
    assert np.max(np.abs(res.traction_z - ref.traction_z)) < 1e-12 * np.max(
        np.abs(ref.traction_z))
    assert res.residual < 1e-13
    far = Meridian(r=mer.r * 2.0, z=mer.z, dr=mer.dr * 2.0, dz=mer.dz)   # b = 0.4
    pre = PreconditionedResistance(far, op, max_iter=5)
    res = rigid_traction(far, operator=pre)
    assert pre.fallback is not None
    assert abs(res.drag / spheroid_drag(1.0, 0.4) - 1) < 1e-10
    with pytest.raises(ValueError, match="same nodes"):
        PreconditionedResistance(sphere(1.0, 2), op)


@pytest.mark.parametrize("distance", [1e-8, 1e-6, 1e-5])
def test_preconditioned_resistance_fixes_its_own_shapes_compartment_mode(distance):
    # with the LU of a shape `distance` away as preconditioner (an outer iteration's
    # reused factorisation) the compartment mode must still be this shape's: the
    # preconditioner's own near-null vector has a gain ~10 distance here, so that its
    # mode was taken for near-null when it is not, or the neck was left uncorrected
    # (distance 1e-5: gain 9.1e-7 > NEAR_NULL).  Measured change of t against this
    # shape's LU: 7.1e-11, 7.1e-9, 3.9e-6 so, 2.8e-12 to 6.9e-12 with its own modes
    mer = dumbbell(0.01)
    rng = np.random.default_rng(1)
    other = Meridian(r=mer.r * (1 + distance * rng.standard_normal(mer.r.shape)), z=mer.z,
                     dr=mer.dr, dz=mer.dz)
    ref = rigid_traction(mer, uniform_pressure=True)
    pre = PreconditionedResistance(mer, ResistanceOperator(other))
    res = rigid_traction(mer, operator=pre, uniform_pressure=True)
    assert ref.compartments == 2 and res.compartments == 2 and pre.fallback is None
    scale = np.max(np.abs(ref.traction_z))
    change = max(np.max(np.abs(res.traction_r - ref.traction_r)),
                 np.max(np.abs(res.traction_z - ref.traction_z))) / scale
    assert change < 2e-11, change
    assert abs(res.neck_gain / ref.neck_gain - 1) < 1e-3
    assert res.residual < 1e-12


def test_transpose_inverse_is_the_inverse_of_the_transposed_operator():
    mer = dumbbell(0.1)
    op = ResistanceOperator(mer)
    v = np.random.default_rng(2).standard_normal(2 * mer.n_nodes)
    x = op.transpose_inverse(v)
    A = op.deflated
    # backward error at rounding level (measured 6.4e-14; the first-kind operator is
    # ill-conditioned), where apply_inverse_transpose (the equilibrated matrix's) is O(1)
    def backward_error(y):
        return np.linalg.norm(A.T @ y - v) / (np.linalg.norm(A) * np.linalg.norm(y))

    assert backward_error(x) < 1e-12
    assert backward_error(op.apply_inverse_transpose(v)) > 1e-3
    pre = PreconditionedResistance(mer, op)
    assert np.max(np.abs(pre.rmatvec(x) - A.T @ x)) < 1e-12 * np.max(np.abs(A.T @ x))
