r"""Variable-step BDF formulas: the time derivative, the predictor, the local error.

For the accepted times t_n > t_{n-1} > ... and a new time t_{n+1} = t_n + h, the BDF
formula of order k is the derivative at t_{n+1} of the polynomial through
(t_{n+1}, x_{n+1}), ..., (t_{n+1-k}, x_{n+1-k}):

    x'(t_{n+1}) ~ (1/h) sum_{i=0}^{k} a_i x_{n+1-i}.

Order 1 is backward Euler; order 2, with the step ratio w = h_n / h_{n-1}, has
a = ((1 + 2w)/(1 + w), -(1 + w), w^2/(1 + w)).  Both are L-stable (order 2 is zero-stable
for w < 1 + sqrt(2)).

Local error (the leading term of the difference between the formula and the exact
derivative, carried to the solution through the leading coefficient):

    e ~ (h / a_0) x[t_{n+1}, ..., t_{n-k}] prod_{i=1}^{k} (t_{n+1} - t_{n+1-i}),

with the divided difference of order k + 1 estimated from the new solution and the
predictor p, the polynomial through the k + 1 previous solutions extrapolated to t_{n+1}.
Since the new solution carries the error e itself, x_{n+1} - p = e + x[...] prod_{i=1}^{k+1}
(t_{n+1} - t_{n+1-i}), and

    e ~ (x_{n+1} - p) / (1 + a_0 (t_{n+1} - t_{n-k}) / h).
"""
import numpy as np


def derivative_weights(times):
    """Weights a_i (i = 0..k) of x'(times[0]) ~ sum_i a_i x(times[i]) for the polynomial
    through the k + 1 points ``times`` (newest first), scaled by h = times[0] - times[1]:
    x'(t_{n+1}) ~ (1/h) sum a_i x_{n+1-i}."""
    t = np.asarray(times, dtype=float)
    k = len(t) - 1
    if k < 1:
        raise ValueError("a BDF formula needs at least two times")
    h = t[0] - t[1]
    a = np.zeros(k + 1)
    # derivative at t[0] of the Lagrange basis l_i
    for i in range(k + 1):
        others = [j for j in range(k + 1) if j != i]
        if i == 0:
            a[0] = sum(1.0 / (t[0] - t[j]) for j in others)
        else:
            a[i] = np.prod([(t[0] - t[j]) for j in others if j != 0]) / np.prod(
                [(t[i] - t[j]) for j in others])
    return a * h


def extrapolation_weights(times, t_new):
    """Weights b_i of p(t_new) = sum_i b_i x(times[i]) for the polynomial through
    ``times`` (any order)."""
    t = np.asarray(times, dtype=float)
    b = np.ones(len(t))
    for i in range(len(t)):
        for j in range(len(t)):
            if j != i:
                b[i] *= (t_new - t[j]) / (t[i] - t[j])
    return b


def local_error_factor(times_new_first):
    """The factor f with e ~ f (x_{n+1} - p), for the order k = len(times) - 2 formula
    (``times_new_first`` = t_{n+1}, t_n, ..., t_{n-k}: the k + 1 past times of the
    predictor and the new one)."""
    t = np.asarray(times_new_first, dtype=float)
    k = len(t) - 2
    a0 = derivative_weights(t[:k + 1])[0]
    h = t[0] - t[1]
    return 1.0 / (1.0 + a0 * (t[0] - t[k + 1]) / h)
