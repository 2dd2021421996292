"""Anderson mixing (type II) for the outer fixed point t <- t_rig(shape(t)).

With memory m the next iterate is x + f - (dX + dF) gamma, gamma the least-squares
solution of dF gamma = f over the last m differences dX of iterates and dF of residuals
f = g(x) - x; m = 0 is the plain fixed point x <- g(x).
"""
import numpy as np


class Anderson:
    """Anderson mixing (type II) for the fixed point x = g(x)."""

    def __init__(self, memory):
        self.memory = memory
        self.dx, self.df = [], []
        self.x_prev = self.f_prev = None

    def step(self, x, gx):
        f = gx - x
        if self.memory == 0:
            return gx
        if self.x_prev is not None:
            self.dx.append(x - self.x_prev)
            self.df.append(f - self.f_prev)
            if len(self.dx) > self.memory:
                self.dx.pop(0)
                self.df.pop(0)
        self.x_prev, self.f_prev = x.copy(), f.copy()
        if not self.dx:
            return gx
        dF = np.column_stack(self.df)
        dX = np.column_stack(self.dx)
        gamma, *_ = np.linalg.lstsq(dF, f, rcond=1e-12)
        return x + f - (dX + dF) @ gamma

