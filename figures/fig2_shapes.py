"""Fig. 2: stationary shapes at fixed excess area as the Bond number grows.

Usage: python figures/fig2_shapes.py OUT.pdf OUT.png STATE.h5 [STATE.h5 ...]
(one file per Bo, any order).  Shapes to scale, side by side, mother bulbs aligned at the
front pole; each labelled with Bo and, when a tether exists, its radius and aspect ratio.
"""
import sys

import numpy as np

from _common import draw_shape, plt, read_profile, save


def main(pdf, png, *paths):
    data = sorted((read_profile(p) for p in paths), key=lambda d: d[0]["bo"])
    fig, ax = plt.subplots(figsize=(1.15 * len(data) + 1.0, 5.2))
    x = 0.0
    for attrs, s, r, z, g in data:
        draw_shape(ax, r, z - z[0], x0=x)
        label = f"Bo = {attrs['bo']:g}"
        if np.isfinite(attrs.get("tether_radius", np.nan)):
            label += f"\nr = {attrs['tether_radius']:.3f}\nL/2r = {attrs['aspect_ratio']:.0f}"
        ax.text(x, -0.35, label, ha="center", va="top", fontsize=7)
        x += 2.4
    ax.set_aspect("equal")
    ax.set_xlim(-1.3, x - 1.1)
    ax.set_ylim(-1.4, max(np.max(d[3] - d[3][0]) for d in data) + 0.2)
    ax.axis("off")
    d0 = data[0][0]["delta"]
    ax.set_title(f"Stationary shapes at $\\Delta$ = {d0:g} (settling downward; lengths in "
                 "$R_0$)", fontsize=9)
    save(fig, pdf, png)


if __name__ == "__main__":
    main(*sys.argv[1:])
