"""A grid state as functions of arclength: r, z, psi, gamma for
:mod:`tether.analysis.measure` and the sampled profiles of the output files."""
import numpy as np

from .spectral import cos_coefficients, cos_primitive, cos_series, sin_coefficients


class SpectralProfile:
    """r, z, psi, gamma of a grid state as functions of arclength s (and of theta)."""

    def __init__(self, B, r, z, gamma):
        self.B = B
        self.bs = sin_coefficients(B, r)
        self.az = cos_coefficients(B, z)
        self.ag = cos_coefficients(B, gamma)
        r1, z1 = B.Ds[1] @ r, B.Dc[1] @ z
        self.ags = cos_coefficients(B, np.hypot(r1, z1))
        self.length = float(self.ags[0] * np.pi)
        tf = np.linspace(0.0, np.pi, 16 * B.N + 1)
        self._tf, self._sf = tf, cos_primitive(self.ags, tf)

    def _sin(self, t, p=0):
        k = np.arange(1, len(self.bs) + 1, dtype=float)
        return (k ** p * np.sin(np.outer(t, k) + 0.5 * p * np.pi)) @ self.bs

    def theta_of_s(self, s):
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        t = np.interp(s, self._sf, self._tf)
        for _ in range(20):
            f = cos_primitive(self.ags, t) - s
            d = cos_series(self.ags, t)
            step = f / d
            t = np.clip(t - step, 0.0, np.pi)
            if np.max(np.abs(step)) < 1e-15:
                break
        return t

    def r_theta(self, t, p=0):
        """p-th derivative in theta of r at the parameters t."""
        return self._sin(t, p)

    def z_theta(self, t, p=0):
        """p-th derivative in theta of z at the parameters t."""
        return cos_series(self.az, t, p)

    def gamma_theta(self, t, p=0):
        """p-th derivative in theta of the tension gamma at the parameters t."""
        return cos_series(self.ag, t, p)

    def fun(self, which):
        def f(s):
            scalar = np.ndim(s) == 0
            t = self.theta_of_s(s)
            if which == "r":
                v = self._sin(t)
            elif which == "z":
                v = cos_series(self.az, t)
            elif which == "gamma":
                v = cos_series(self.ag, t)
            else:
                v = np.arctan2(cos_series(self.az, t, 1), self._sin(t, 1))
                v = np.where(v < -0.5 * np.pi, v + 2 * np.pi, v)
            return float(v[0]) if scalar else v
        return f

    def c_m_rear(self):
        t = np.array([np.pi])
        r1, r2 = self._sin(t, 1), self._sin(t, 2)
        z1, z2 = cos_series(self.az, t, 1), cos_series(self.az, t, 2)
        g = np.hypot(r1, z1)
        return float(((r1 * z2 - z1 * r2) / g ** 3)[0])

    def samples(self, count=None):
        """(s, r, z, gamma) at the poles and at ``count`` points uniform in theta."""
        count = 4 * self.B.N if count is None else count
        t = np.linspace(0.0, np.pi, count + 1)
        s = cos_primitive(self.ags, t)
        return (s, self._sin(t), cos_series(self.az, t),
                cos_series(self.ag, t))


def grid_from_curve(B, curve_r, curve_z, length):
    """Grid values of a curve given as functions of arclength (param theta = pi s / L)."""
    s = B.theta * length / np.pi
    return np.asarray(curve_r(s), dtype=float), np.asarray(curve_z(s), dtype=float)
