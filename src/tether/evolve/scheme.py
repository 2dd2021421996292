r"""Rosenbrock W-methods: second order ROS2 and third order ROS34PW2.

**ROS2** (Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci. Comput. 20 (1999) 1456): second
order for any approximation W of the Jacobian, L-stable when W is exact.

    (I - g h W) k1 = V(x_n),   (I - g h W) k2 = V(x_n + h k1) - 2 k1,   g = 1 + 1/sqrt(2),
    x_{n+1} = x_n + h (3 k1 + k2) / 2,     error estimate e = h (k1 + k2) / 2

(the difference to the embedded first-order solution x_n + h k1): in the form below,
with h k_i for k_i, the tableau a21 = 1, gamma21 = -2 g, b = (1/2, 1/2), b_hat = (1, 0).

**ROS34PW2** (Rang & Angermann, BIT 45 (2005) 761): four stages, third order for any W
(the W-method order conditions hold to order 3), stiffly accurate and L-stable when W is
exact, with an embedded second-order solution for the error estimate.

A scheme is its tableau (A, Gamma, b, b_hat), a :class:`RosenbrockW` instance, written for

    (I - g h W) k_i = h V(x_n + sum_j a_ij k_j) + h W sum_{j<i} gamma_ij k_j,
    x_{n+1} = x_n + sum_i b_i k_i;

it is applied in the transformed variables u = Gamma k (Hairer & Wanner, Solving ODEs II,
section IV.7), which need only the stage solve and no product with W:

    (I - g h W) u_i = g h V(x_n + sum_j (A Gamma^-1)_ij u_j) - g sum_{j<i} (Gamma^-1)_ij u_j,
    x_{n+1} = x_n + (b Gamma^-1) u,   e = ((b - b_hat) Gamma^-1) u.

Each step costs one factorisation (the stage matrix is the same for all stages) and s - 1
new velocities.  The schemes know nothing of the vesicle: the caller passes the stage solve
and the velocity.
"""
import numpy as np


class RosenbrockW:
    """A Rosenbrock W-method given by its tableau (A, Gamma with the constant diagonal
    gamma, b, b_hat), applied in the transformed variables (module docstring), and the step
    controller's policy for it:

    * ``deflate_every``: the stepper's default for ``EvolveSettings.deflate_every``;
    * ``hold_after_reject``: after a rejected step, do not let the next step grow;
    * ``trend_steps``: how many accepted steps the slow-growth guard looks back over
      (:func:`tether.evolve.control.trend_fires`; 0: no such guard).
    """

    def __init__(self, name, order, A, Gamma, b, b_hat, deflate_every=0,
                 hold_after_reject=True, trend_steps=10):
        self.name, self.order = name, order
        self.deflate_every = deflate_every
        self.hold_after_reject = hold_after_reject
        self.trend_steps = trend_steps
        self.estimate_order = order          # e = x - x_hat = O(h^order)
        self.A, self.Gamma = np.asarray(A, float), np.asarray(Gamma, float)
        self.b, self.b_hat = np.asarray(b, float), np.asarray(b_hat, float)
        self.stages = len(self.b)
        self.gamma = float(self.Gamma[0, 0])
        if not np.allclose(np.diag(self.Gamma), self.gamma):
            raise ValueError("Gamma must have a constant diagonal")
        Gi = np.linalg.inv(self.Gamma)
        self.stage_weights = self.A @ Gi               # stage points from u
        self.coupling = -self.gamma * np.tril(Gi, -1)  # right-hand sides from earlier u
        self.m = self.b @ Gi
        self.m_error = (self.b - self.b_hat) @ Gi

    def step(self, solve, velocity, X0, h, u0):
        """(x_{n+1}, error estimate e) of one step of size h from X0.

        ``solve(v)`` returns k with (I - gamma h W) k = v; ``velocity(X)`` is V(X); ``u0``
        is V(X0), usually known already.
        """
        g = self.gamma
        u = []
        for i in range(self.stages):
            if i == 0:
                v = u0
            else:
                Xi = X0
                for j in range(i):
                    if self.stage_weights[i, j] != 0.0:
                        Xi = Xi + self.stage_weights[i, j] * u[j]
                v = velocity(Xi)
            rhs = g * h * v
            for j in range(i):
                rhs = rhs + self.coupling[i, j] * u[j]
            u.append(solve(rhs))
        X1 = X0 + sum(self.m[i] * u[i] for i in range(self.stages))
        e = sum(self.m_error[i] * u[i] for i in range(self.stages))
        return X1, e


# Verwer et al. (1999), ROS2 (module docstring) as a tableau: a21 = 1, gamma21 = -2 g,
# b = (1/2, 1/2), and b_hat = (1, 0) the first-order solution x_n + h k1
_G2 = 1.0 + 1.0 / np.sqrt(2.0)
ROS2 = RosenbrockW(
    "ros2", 2,
    A=[[0.0, 0.0],
       [1.0, 0.0]],
    Gamma=[[_G2, 0.0],
           [-2.0 * _G2, _G2]],
    b=[0.5, 0.5],
    b_hat=[1.0, 0.0],
    # the step controller as it always was for ROS2: no hold after a reject, no trend guard
    deflate_every=0, hold_after_reject=False, trend_steps=0)

# Rang & Angermann (2005), ROS34PW2; gamma = 0.435866521508459 is the root of
# 6 g^3 - 18 g^2 + 9 g - 1 for which R(-inf) = 0 (L-stability; tests/test_evolve_scheme.py)
_G = 0.435866521508459
ROS34PW2 = RosenbrockW(
    "ros34pw2", 3,
    A=[[0.0, 0.0, 0.0, 0.0],
       [0.87173304301691801, 0.0, 0.0, 0.0],
       [0.84457060015369423, -0.11299064236484185, 0.0, 0.0],
       [0.0, 0.0, 1.0, 0.0]],
    Gamma=[[_G, 0.0, 0.0, 0.0],
           [-0.87173304301691801, _G, 0.0, 0.0],
           [-0.90338057013044082, 0.054180672388095326, _G, 0.0],
           [0.24212380706095346, -1.2232505839045147, 0.54526025533510214, _G]],
    b=[0.24212380706095346, -1.2232505839045147, 1.5452602553351020, _G],
    b_hat=[0.37810903145819369, -0.096042292212423178, 0.5, 0.2179332607542295],
    # its small gamma puts the singular step h = 1 / (gamma lam) of a spurious positive
    # eigenvalue lam of W inside the steps it takes (docs/dynamics.md): reflect them
    deflate_every=10)

SCHEMES = {ROS2.name: ROS2, ROS34PW2.name: ROS34PW2}
