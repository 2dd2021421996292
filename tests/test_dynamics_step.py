"""The step equations of the panel stepper (tether.dynamics.step, .condensed, .equations):
the condensed solve, the stationary state as a fixed point of every step, the exact
Jacobian against differences, Newton."""
import pickle
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from tether.dynamics import equations as eq
from tether.dynamics import handover, step
from tether.dynamics.condensed import CondensedJacobian
from tether.steady.collocation import collocation_jacobian
from tether.steady.state import state_scale


@pytest.fixture(scope="module")
def steady100(pear_continuation):
    state, _ = pickle.loads(pear_continuation)
    return state


def step_equations(state, h, mesh=None, X=None):
    """BDF1 step equations whose history is the state itself."""
    if mesh is None:
        mesh, X = handover.from_steady_state(state)
    nodes = step.layout(mesh).split(X)[1]
    return step.StepEquations(mesh, state.delta, state.bond, 1.0 / h,
                              -nodes[..., eq.R] / h, -nodes[..., eq.Z] / h), mesh, X


def test_condensed_solve_equals_the_sparse_lu(steady100, rng):
    eqs, mesh, X = step_equations(steady100, 1e-2)
    ev = eqs.evaluate(X)
    jac = eqs.local_jacobians(X, ev)
    lay = eqs.layout
    A = sp.vstack([collocation_jacobian(lay, jac["JY"], jac["JP"]), eqs.bc_matrix]).tocsc()
    cj = CondensedJacobian(lay, jac["JY"], jac["JP"], eq.boundary_jacobian_entries())
    R = rng.standard_normal((lay.size, 2))
    ref = spla.splu(A).solve(R)
    assert np.max(np.abs(cj.solve(R) - ref)) <= 1e-8 * np.max(np.abs(ref))


@pytest.mark.parametrize("h", [1e-3, 1.0, 1e8])
def test_a_stationary_state_is_a_fixed_point_of_every_step(steady100, h):
    eqs, mesh, X = step_equations(steady100, h)
    F = eqs.residual(X)
    assert np.max(np.abs(F)) < 1e-8
    # the traction of w = 0 is U t_rig: the normal balance of tether steady
    ev = eqs.evaluate(X)
    assert np.max(np.abs(ev["w_n"])) < 1e-10   # (x - x) / h in rounding
    assert np.allclose(ev["t_r"] * np.sin(steady100.nodes[..., 2])
                       - ev["t_z"] * np.cos(steady100.nodes[..., 2]),
                       steady100.velocity * steady100.t_n, rtol=1e-7,
                       atol=1e-7 * np.max(np.abs(steady100.velocity * steady100.t_n)))


def test_newton_returns_to_the_stationary_state(steady100):
    eqs, mesh, X = step_equations(steady100, 0.1)
    lay = eqs.layout
    ends, nodes, p = lay.split(X.copy())
    nodes = nodes.copy()
    nodes[..., eq.GAMMA] *= 1.01
    nodes[..., eq.R] *= 1.0 + 1e-4 * np.sin(7 * mesh.nodes)
    guess = lay.join(ends, nodes, p * np.array([1.0, 1.01, 1.0, 1.0]))
    Xs, info = eqs.newton(guess, tol=1e-11)
    assert info["iterations"] <= 6
    assert np.max(np.abs(Xs - X) / state_scale(lay, X)) < 1e-8


def test_exact_jacobian_product_against_differences(steady100, rng):
    """J v against a central difference of the residual along a smooth direction."""
    eqs, mesh, X = step_equations(steady100, 0.05)
    lay = eqs.layout
    ev = eqs.evaluate(X)
    jac = eqs.local_jacobians(X, ev)
    ends, nodes, p = lay.split(np.zeros_like(X))
    nodes = nodes.copy()
    sig = mesh.nodes
    for comp in (eq.R, eq.Z, eq.PSI, eq.GAMMA, eq.FLUX):
        nodes[..., comp] = np.sin(np.pi * sig) * rng.standard_normal()
    v = lay.join(ends, nodes, np.array([0.0, 0.3, 2.0, 0.1]))
    v *= state_scale(lay, X)
    Jv = eqs.jacobian_product(X, ev, jac, v)
    eps = 1e-6
    fd = (eqs.residual(X + eps * v) - eqs.residual(X - eps * v)) / (2 * eps)
    assert np.max(np.abs(Jv - fd)) <= 1e-5 * np.max(np.abs(fd))


def test_kernel_columns_equal_whole_assemblies(steady100):
    """The panel-local columns of d(S~ t)/dX against differences of whole assemblies."""
    from tether.bie.rigid import deflated_single_layer
    from tether.dynamics.kernel import kernel_columns
    from tether.dynamics.step import geometric_columns
    mesh, X = handover.from_steady_state(steady100)
    lay = step.layout(mesh)
    ends, nodes, p = lay.split(X)
    t = np.concatenate([steady100.velocity * steady100.t_n.ravel(),
                        steady100.velocity * steady100.t_tau.ravel()])
    K = kernel_columns(mesh, X, t)
    cols = geometric_columns(mesh)
    eps = 1e-6
    for j in (0, 5, 3 * mesh.n + 4, len(cols) - 8, len(cols) - 1):
        e = np.zeros(lay.size)
        e[cols[j]] = eps * max(1.0, abs(X[cols[j]]))
        diff = []
        for sgn in (1, -1):
            E, N_, P_ = lay.split(X + sgn * e)
            diff.append(deflated_single_layer(step.meridian_of(mesh, N_, P_[eq.P_LEN]))[0] @ t)
        ref = (diff[0] - diff[1]) / (2 * e[cols[j]])
        assert np.max(np.abs(K[:, j] - ref)) <= 1e-6 * np.max(np.abs(ref)) + 1e-9, j
