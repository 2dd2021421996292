r"""Forward-mode differentiation with dense Jacobians: the :class:`Dual` number.

Conventions:

* a Dual is a value ``v`` of shape (N,) and its Jacobian ``d`` of shape (N, m) with
  respect to m independent unknowns (for the time stepper m = 2N, the columns [r; z]);
* plain numbers and numpy arrays are constants (no derivative part); arithmetic with them
  and with other Duals follows the product and quotient rules row by row, so a (N,) array
  times a Dual scales the rows of its Jacobian;
* ``__array_ufunc__ = None`` makes numpy arrays defer to the Dual's reflected operators
  (``array * dual`` is ``dual.__rmul__(array)``, not an element-wise loop over objects);
* linear operators act on both parts: :func:`apply` (D @ v, D @ d); :func:`sqrt` and
  ``**`` use the chain rule.  There are no comparisons: code that branches on values works
  on ``.v``.

Used for the exact linearisation of the bending, tension and gravity force about the
current shape (the W-method Jacobian of :mod:`tether.evolve.stepper`).
"""
import numpy as np


class Dual:
    """Value (N,) and dense Jacobian (N, m) for forward-mode differentiation."""

    __slots__ = ("v", "d")
    __array_ufunc__ = None   # numpy arrays defer to Dual's reflected operators

    def __init__(self, v, d):
        self.v, self.d = v, d

    @staticmethod
    def _parts(o):
        return (o.v, o.d) if isinstance(o, Dual) else (np.asarray(o), None)

    def __add__(self, o):
        v, d = self._parts(o)
        return Dual(self.v + v, self.d if d is None else self.d + d)

    __radd__ = __add__

    def __neg__(self):
        return Dual(-self.v, -self.d)

    def __sub__(self, o):
        v, d = self._parts(o)
        return Dual(self.v - v, self.d if d is None else self.d - d)

    def __rsub__(self, o):
        return (-self) + o

    def __mul__(self, o):
        v, d = self._parts(o)
        dd = self.d * v[..., None] if np.ndim(v) else self.d * v
        if d is not None:
            dd = dd + d * self.v[:, None]
        return Dual(self.v * v, dd)

    __rmul__ = __mul__

    def __truediv__(self, o):
        v, d = self._parts(o)
        inv = 1.0 / v
        out = Dual(self.v * inv, self.d * (inv[..., None] if np.ndim(inv) else inv))
        if d is not None:
            out.d = out.d - d * (self.v * inv * inv)[:, None]
        return out

    def __rtruediv__(self, o):
        inv = 1.0 / self.v
        return Dual(o * inv, -self.d * (o * inv * inv)[:, None])

    def __pow__(self, p):
        return Dual(self.v ** p, self.d * (p * self.v ** (p - 1))[:, None])

    def sqrt(self):
        s = np.sqrt(self.v)
        return Dual(s, self.d * (0.5 / s)[:, None])


def apply(D, x):
    """D @ x for a matrix D and a Dual or an array x."""
    return Dual(D @ x.v, D @ x.d) if isinstance(x, Dual) else D @ x


def sqrt(x):
    """Square root of a Dual or an array."""
    return x.sqrt() if isinstance(x, Dual) else np.sqrt(x)
