"""What limits the time step of the grid stepper on a slow manifold (docs/dynamics.md; the
study ``studies/slow_manifold_step.py`` applies it to the Fig. 1 run's slow drift).

From a run's state: the ROS2 error estimate of one trial step against the step size
(:func:`trial_error`), the true local error against fixed substeps (:func:`substep_errors`),
a run at a loosened tolerance (:func:`loose_run`), and the same estimates with the single
layer's geometric derivative K in the W-method's Jacobian (:func:`with_kernel_derivative`,
checked against central differences by :func:`kernel_derivative_check`).

Everything is computed in the centroid pressure gauge (``pressure_gauge = "none"``: Df with
Bo z n, z from the centroid; tether.evolve.frame.PRESSURE_GAUGES), the frozen-kernel W
examined; docs/dynamics.md, "The pressure gauge", says what the other gauges change.
"""
import copy
import dataclasses
import time

import numpy as np

from .frame import Frame
from .mechanics import grid_velocity, kernel_derivative
from .scheme import ROS2
from .settings import EvolveError
from .spectral import basis
from .stepper import Evolver

#: the pressure gauge of every frame here
PRESSURE = "none"

#: the trial step sizes of the error estimates
STEPS = (7.5e-4, 1.5e-3, 3e-3, 6e-3, 1e-2, 3e-2, 1e-1)


def trial_error(fr, X0, h, bond):
    """Normal error estimate of one ROS2 trial step of size h from frame ``fr`` (its
    W-method Jacobian, with the frame's ``jacobian_correction`` if it has one)."""
    B = fr.B
    N = B.N
    c = ROS2.gamma * h
    _, e = ROS2.step(lambda v: fr.stage_solve(c, v),
                     lambda X: Frame(B, X[:N], X[N:], bond, 0.0, pressure=PRESSURE).u, X0, h,
                     fr.u)
    en = np.abs(e[:N] * fr.terms0["n_r"] + e[N:] * fr.terms0["n_z"])
    i = int(np.argmax(en))
    kappa = max(abs(fr.terms0["c_m"][i]), abs(fr.terms0["c_phi"][i]))
    return dict(h=h, max_normal_error=float(en[i]), node=i, r=float(fr.r[i]),
                z=float(fr.z[i]), kappa_max=float(kappa))


def substep_errors(rec, h, counts=(1, 2, 4, 8)):
    """One step of h against substeps (fixed steps, no remeshing): max normal difference."""
    st0 = rec.state
    B = basis(st0.N, rec.settings.q, rec.settings.n)
    fr = Frame(B, st0.r, st0.z, rec.bond, 0.0, pressure=PRESSURE)
    ends = []
    for m in counts:
        s = dataclasses.replace(rec.settings, fixed_dt=h / m, remesh=False, adapt_N=False,
                                pressure_gauge=PRESSURE)
        evo = Evolver(rec.delta, rec.bond, copy.deepcopy(st0), s)
        for _ in range(m):
            evo.step()
        ends.append((evo.state.r.copy(), evo.state.z + evo.state.z_offset))
    ref = ends[-1]
    out = []
    for m, (r, z) in zip(counts[:-1], ends[:-1]):
        dn = np.abs((r - ref[0]) * fr.terms0["n_r"] + (z - ref[1]) * fr.terms0["n_z"])
        out.append(dict(h=h, substeps=m, reference_substeps=counts[-1],
                        max_normal_difference=float(dn.max()), node=int(np.argmax(dn))))
    return out


def loose_run(rec, tol, steps=40, n_max=704):
    """Up to ``steps`` steps from the record's state at the tolerance ``tol`` (N_max
    ``n_max``): each step's size, shape-change rate, N and U, and the stop message if the
    stepper stops."""
    s = dataclasses.replace(rec.settings, tol=tol, N_max=n_max, pressure_gauge=PRESSURE)
    evo = Evolver(rec.delta, rec.bond, copy.deepcopy(rec.state), s)
    rows, message = [], None
    try:
        for _ in range(steps):
            h = evo.step()
            d = evo.last_diag
            rows.append(dict(h=h, shape_rate=d["shape_rate"], N=evo.state.N,
                             velocity=d["velocity"]))
    except EvolveError as exc:
        message = str(exc)
    return dict(tol=tol, steps=rows, stopped=message, guard_rejections=evo.guard_rejections)


def kernel_derivative_check(B, r, z, Df, columns, K):
    """Relative difference of K's columns (one-sided, eps 1e-7) to central differences
    with eps 1e-6: is the difference derivative accurate (smooth quadrature)?"""
    N = B.N
    X0 = np.concatenate([r, z])
    rows = []
    for j in columns:
        Xp, Xm = X0.copy(), X0.copy()
        Xp[j] += 1e-6
        Xm[j] -= 1e-6
        central = (grid_velocity(B, Xp[:N], Xp[N:], Df)
                   - grid_velocity(B, Xm[:N], Xm[N:], Df)) / 2e-6
        rows.append(dict(column=int(j), node=int(j % N), coordinate="r" if j < N else "z",
                         relative_difference=float(np.abs(K[:, j] - central).max()
                                                   / np.abs(central).max())))
    return rows


def with_kernel_derivative(rec, fr, X0):
    """The error estimates of :data:`STEPS` with the single layer's geometric derivative K
    added to the W-method's Jacobian of the frame ``fr`` (grid values ``X0``), a check of
    some of K's columns, and five steps with it."""
    t0 = time.perf_counter()
    K = kernel_derivative(fr.B, fr.r, fr.z, fr.Df)
    seconds = time.perf_counter() - t0
    N = fr.B.N
    check = kernel_derivative_check(fr.B, fr.r, fr.z, fr.Df,
                                    (N - 1, N - 4, N - 37, 2 * N - 1, 2 * N - 37), K)
    Z, _ = fr.jacobian()
    fr_k = Frame(fr.B, fr.r, fr.z, fr.bond, 0.0, jacobian_correction=K, pressure=PRESSURE)
    errors = [trial_error(fr_k, X0, h, rec.bond) for h in STEPS]
    # five steps with K in the Jacobian (fixed N, so K stays conformable)
    s = dataclasses.replace(rec.settings, adapt_N=False, pressure_gauge=PRESSURE)
    evo = Evolver(rec.delta, rec.bond, copy.deepcopy(rec.state), s, jacobian_correction=K)
    hs = [evo.step() for _ in range(5)]
    return dict(seconds=seconds, difference_check=check, norm2_K=float(np.linalg.norm(K, 2)),
                norm2_frozen=float(np.linalg.norm(Z, 2)), errors=errors,
                five_steps=dict(h=hs, guard_rejections=evo.guard_rejections,
                                rejected=evo.state.rejected - rec.state.rejected))
