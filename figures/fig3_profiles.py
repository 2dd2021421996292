"""Fig. 3: top, profile r(z) and tension gamma(z) of one stationary state; bottom, the
profiles of several excess areas at the same Bond number.

Usage: python figures/fig3_profiles.py OUT.pdf OUT.png TOP.h5 BOTTOM.h5 [BOTTOM.h5 ...]
"""
import sys

import numpy as np

from _common import draw_shape, plt, read_profile, save


def main(pdf, png, top, *bottom):
    fig = plt.figure(figsize=(7.0, 6.4))
    ax = fig.add_axes([0.1, 0.58, 0.78, 0.36])
    attrs, s, r, z, g = read_profile(top)
    zz = z - z[0]
    ax.plot(zz, r, "k", lw=1.2, label="r(z)")
    ax.set_xlabel("z [$R_0$]")
    ax.set_ylabel("r [$R_0$]")
    axg = ax.twinx()
    axg.plot(zz, g, "C3", lw=1.0, label=r"$\gamma(z)$")
    axg.axhline(0.0, color="C3", lw=0.5, ls=":")
    axg.set_ylabel(r"tension $\gamma$ [$\kappa/R_0^2$]", color="C3")
    axg.tick_params(axis="y", colors="C3")
    title = f"$\\Delta$ = {attrs['delta']:g}, Bo = {attrs['bo']:g}"
    if np.isfinite(attrs.get("tether_radius", np.nan)):
        title += (f": tether r = {attrs['tether_radius']:.4f}, L = "
                  f"{attrs['tether_length']:.3f}, $2r^2\\gamma_j$ = "
                  f"{2 * attrs['tether_radius'] ** 2 * attrs['junction_tension']:.3f}")
    ax.set_title(title, fontsize=8.5)
    ax.set_ylim(0, 1.1 * np.max(r))
    ax2 = fig.add_axes([0.1, 0.05, 0.85, 0.42])
    data = sorted((read_profile(p) for p in bottom), key=lambda d: d[0]["delta"])
    x = 0.0
    for a, s_, r_, z_, g_ in data:
        draw_shape(ax2, r_, z_ - z_[0], x0=x)
        ax2.text(x, -0.3, f"$\\Delta$ = {a['delta']:g}", ha="center", va="top", fontsize=8)
        x += 2.5
    ax2.set_aspect("equal")
    ax2.axis("off")
    ax2.set_title(f"Bo = {data[0][0]['bo']:g}, increasing excess area", fontsize=8.5)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
