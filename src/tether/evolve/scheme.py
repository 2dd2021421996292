r"""The two-stage Rosenbrock W-method ROS2 (Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci.
Comput. 20 (1999) 1456): second order for any approximation W of the Jacobian, L-stable
when W is exact.

    (I - g h W) k1 = V(x_n),   (I - g h W) k2 = V(x_n + h k1) - 2 k1,   g = 1 + 1/sqrt(2),
    x_{n+1} = x_n + h (3 k1 + k2) / 2,     error estimate e = h (k1 + k2) / 2

(the difference to the embedded first-order solution x_n + h k1).  The scheme knows
nothing of the vesicle: the caller passes the stage solve and the velocity.
"""
import numpy as np


class ROS2:
    """One step of ROS2 with a given stage solve and velocity."""

    gamma = 1.0 + 1.0 / np.sqrt(2.0)
    order = 2

    @staticmethod
    def step(solve, velocity, X0, h, u0):
        """(x_{n+1}, error estimate e) of one step of size h from X0.

        ``solve(v)`` returns k with (I - gamma h W) k = v; ``velocity(X)`` is V(X); ``u0``
        is V(X0), usually known already.
        """
        k1 = solve(u0)
        k2 = solve(velocity(X0 + h * k1) - 2.0 * k1)
        return X0 + 0.5 * h * (3.0 * k1 + k2), 0.5 * h * (k1 + k2)
