"""What the linear stability study (studies/stability_spectra.py) says of one stationary
state: its spectra on every grid computed and whether the grids agree.

The summary JSON of the study has one row per (Delta, Bo, N) with the leading and the
slowest decaying eigenvalue, the number of eigenvalues with positive real part and the
co-moving velocity of the state on that grid (max |u - U e_z| / |U|: how far the state
is from a fixed point of the grid's own equations).  A spectrum is only meaningful on a
grid where the state is a fixed point, so the verdict compares the two finest such grids
(docs/stability.md, "Convergence").
"""
import numpy as np
import scipy.linalg
from scipy.fft import dct

FIXED_POINT_MAX = 1e-3   # co-moving velocity / |U| below which a grid's state is a fixed point
AGREEMENT = 0.1          # relative difference of two grids' eigenvalues called agreement


def state_rows(spectra, delta, bo):
    """The study's rows for (delta, bo), finest grid first."""
    return sorted((r for r in spectra["rows"] if r["delta"] == delta and r["bo"] == bo),
                  key=lambda r: -r["N"])


def grid_verdict(rows, fixed_point_max=FIXED_POINT_MAX, agreement=AGREEMENT):
    """(verdict, the two grids compared) for rows of one state (finest first).

    verdict is "converged" when the two finest grids on which the state is a fixed point
    have the same number of unstable eigenvalues and their leading and slowest decaying
    eigenvalues (real parts) agree to ``agreement`` relative; "not converged" when they
    do not; "one grid" when fewer than two grids have the state as a fixed point; "not
    computed" without rows.
    """
    if not rows:
        return "not computed", []
    fixed = [r for r in rows if r["comoving"] < fixed_point_max]
    if len(fixed) < 2:
        return "one grid", fixed

    def close(a, b):
        return abs(a - b) <= agreement * max(abs(a), abs(b))
    fine, coarse = fixed[:2]
    same = (fine["unstable"] == coarse["unstable"]
            and close(fine["leading"][0], coarse["leading"][0])
            and close(fine["slowest_decaying"][0], coarse["slowest_decaying"][0]))
    return ("converged" if same else "not converged"), [fine, coarse]


def spectrum_summary(spectra, delta, bo):
    """A dict for the figure and the write-up: the rows (finest first), the verdict, the
    grids it compares, and the relaxation time -1/lambda of the slowest decaying mode on
    each of them."""
    rows = state_rows(spectra, delta, bo)
    verdict, compared = grid_verdict(rows)
    return dict(rows=rows, verdict=verdict, compared=[r["N"] for r in compared],
                relaxation_time=[-1.0 / r["slowest_decaying"][0] for r in compared])


def mode_extent(r, z, zeta, level=0.5):
    """How wide an eigenmode is on the meridian, and how much of it is grid-scale.

    ``r, z`` are the grid nodes (front pole to rear pole), ``zeta`` the mode's normal
    displacement at them.  Returns (half_width, high_share): the arclength (polyline
    through the nodes) from the node of largest |zeta| to the farthest node where
    |zeta| >= ``level`` max |zeta|; and the share of zeta's energy in the upper half of
    its cosine spectrum over the node index (DCT-II, orthonormal): near 1 for a
    node-to-node oscillation, tiny for a mode resolved by many nodes.  A width that stays
    the same as N grows, with a tiny high share, is not a node-to-node mode.
    """
    r, z, zeta = (np.asarray(v, dtype=float) for v in (r, z, zeta))
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(r), np.diff(z)))])
    a = np.abs(zeta)
    peak = int(np.argmax(a))
    wide = np.nonzero(a >= level * a[peak])[0]
    half_width = float(np.max(np.abs(s[wide] - s[peak])))
    return half_width, high_share(zeta)


def high_share(values):
    """The share of the energy of ``values`` (over the node index) in the upper half of
    their cosine spectrum (DCT-II, orthonormal): near 1 for a node-to-node oscillation,
    tiny for a function resolved by many nodes (complex values: both parts).  On the grid
    theta_j = (j + 1/2) pi / N of the time stepper the DCT-II is the cosine series of an
    even function such as a normal displacement.  The transform is orthogonal, so the
    same number measures a functional on node values (a left eigenvector): its weight on
    the upper half of the spectrum of what it is applied to."""
    v = np.asarray(values)
    energy = dct(v.real.astype(float), type=2, norm="ortho") ** 2
    if np.iscomplexobj(v):
        energy = energy + dct(v.imag.astype(float), type=2, norm="ortho") ** 2
    return float(np.sum(energy[len(energy) // 2:]) / np.sum(energy))


def eigen_sensitivity(A, count):
    """The ``count`` eigenvalues of the square matrix A with the largest real parts, with
    unit right and left eigenvectors (columns of V and Wl: A v = lam v, w^H A = lam w^H) and
    the condition number 1 / |w^H v| of each eigenvalue: a perturbation E of A moves lam
    by about (w^H E v) / (w^H v), so a large condition whose w lives where v does not
    says that lam is set by what A does to the part of the space that w reads."""
    lam, vl, vr = scipy.linalg.eig(np.asarray(A), left=True, right=True)
    order = np.argsort(-lam.real)[:count]
    V = vr[:, order] / np.linalg.norm(vr[:, order], axis=0)
    Wl = vl[:, order] / np.linalg.norm(vl[:, order], axis=0)
    condition = 1.0 / np.abs(np.sum(Wl.conj() * V, axis=0))
    return lam[order], V, Wl, condition
