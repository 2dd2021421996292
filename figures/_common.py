"""Shared helpers of the figure scripts: reading cached results, paper-like styling.

Figure scripts read cached files only (HDF5 states, CSV tables, JSON fits); they never run
a simulation.  Shapes are drawn to scale (equal axes), the front (settling direction, -z)
at the bottom.
"""
import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

plt.rcParams.update({"font.size": 9, "axes.linewidth": 0.8, "savefig.bbox": "tight",
                     "figure.dpi": 110})


def read_profile(path):
    """(attrs, s, r, z, tension) of a ``tether steady`` HDF5 file."""
    with h5py.File(path, "r") as f:
        attrs = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()}
        return attrs, f["s"][()], f["r"][()], f["z"][()], f["tension"][()]


def draw_shape(ax, r, z, x0=0.0, z0=0.0, **kw):
    """Both halves of a meridian, centred at x0, shifted by z0."""
    kw = {"color": "k", "lw": 1.0, **kw}
    rr = np.concatenate([-r[::-1], r])
    zz = np.concatenate([z[::-1], z]) + z0
    ax.plot(x0 + rr, zz, **kw)


def save(fig, pdf, png):
    fig.savefig(pdf)
    fig.savefig(png, dpi=160)
    plt.close(fig)
