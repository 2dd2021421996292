r"""The drainage of the daughter through the tether's lumen: the Poiseuille law against the
slowest mode of the linearised evolution.

Near rest a tethered vesicle relaxes by exchanging fluid between its two bulbs through the
tether: the daughter's volume V2 changes as the interior pressure difference between the
bulbs, dp = p_daughter - p_mother, drives a Poiseuille flow through the lumen,

    dV2/dt = -G dp,     1/G = (8 / pi) Int dz / r(z)^4     (eta = 1),

the integral along the tether from the neck to the flare (for a uniform tube of radius r
and length L, G = pi r^4 / (8 L)).  On the slowest mode of the linearisation about a
stationary state (:mod:`tether.dynamics.stability`), perturbation e^{lambda t} (dX, zeta),
both sides are linear in the mode: lambda dV2 = -G d(dp), so the Poiseuille law predicts

    tau_P = dV2 / (G d(dp))

against tau = -1 / lambda.  dV2 is the mode's normal displacement integrated over the
daughter (beyond the tether's midpoint), d(dp) the change of the interior pressure
difference between the bulbs' centres on the axis, from the mode's traction jump
Df = -f_m + Bo z n (:func:`tether.surface.membrane.traction_jump`) by the pressure of the
single layer,

    p(x0) = -(1/(8 pi)) Int_S P(x0, x) . Df(x) dS(x),    P = 2 (x0 - x) / |x0 - x|^3,

which on the axis (r0 = 0) needs no azimuthal integral: (x0 - x) . Df = -r Df_r + (z0 - z)
Df_z for every angle.  Units: docs/theory.md.

Usage: python -m tether.dynamics.drainage OUT.json OUT.md STATE.h5 [STATE.h5 ...]
"""
import argparse
import json

import numpy as np

from ..analysis.markdown import markdown_table
from ..analysis.measure import measure, profile_from_state
from ..atomic import atomic_output
from ..bie.quadrature import gauss_legendre
from ..steady.files import read_state
from ..surface.membrane import traction_jump
from ..version import code_version
from . import equations as eq
from . import handover, stability
from .step import layout, meridian_of


def axis_pressure(mer, Df, z0):
    """The pressure of the single layer of the traction jump ``Df`` ([Df_r; Df_z] at the
    nodes of ``mer``) at the points (0, z0) of the axis, away from the surface."""
    z0 = np.atleast_1d(np.asarray(z0, dtype=float))
    M = mer.n_nodes
    r, z = mer.r.ravel(), mer.z.ravel()
    w = (2.0 * np.pi * mer.r * mer.ds).ravel()
    fr, fz = Df[:M], Df[M:]
    dz = z0[:, None] - z[None, :]
    num = -r[None, :] * fr[None, :] + dz * fz[None, :]
    den = (r[None, :] ** 2 + dz ** 2) ** 1.5
    return -(1.0 / (8.0 * np.pi)) * np.sum(w[None, :] * 2.0 * num / den, axis=1)


def conductance(s, r, z, neck_s, flare_s):
    """G of the tube between arclengths neck_s and flare_s of a profile (s, r, z sampled
    densely): 1/G = (8/pi) Int dz / r^4 (the lubrication approximation), and pi r_min^4 /
    (8 L) with L the axial length between the two points (the uniform tube)."""
    s, r, z = (np.asarray(v, dtype=float) for v in (s, r, z))
    keep = (s >= neck_s) & (s <= flare_s)
    resistance = (8.0 / np.pi) * np.trapezoid(1.0 / r[keep] ** 4, z[keep])
    length = float(z[keep][-1] - z[keep][0])
    return 1.0 / resistance, np.pi * float(np.min(r[keep])) ** 4 / (8.0 * length)


def daughter_volume(mer, z_cut, zeta=None):
    """The volume enclosed beyond z > z_cut, or with ``zeta`` (normal displacement at the
    nodes) its first-order change Int_{z > z_cut} zeta dA."""
    r, z = mer.r.ravel(), mer.z.ravel()
    beyond = z > z_cut
    if zeta is not None:
        w = (2.0 * np.pi * mer.r * mer.ds).ravel()
        return float(np.sum((w * np.ravel(zeta))[beyond]))
    dzdu = mer.dz.ravel()
    wq = np.tile(gauss_legendre(mer.n)[1], mer.n_panels)
    return float(np.pi * np.sum((wq * r * r * dzdu)[beyond]))


def bulb_centres(profile, meas):
    """(z of the mother's centre, z of the daughter's centre, z of the tether's midpoint)
    of a tethered profile: the mother's centre at its widest point before the neck, the
    daughter's at its equator, the midpoint halfway in arclength from neck to flare."""
    s = np.linspace(0.0, meas["neck_s"], 2001)
    z_mother = float(profile.z(s[np.argmax(profile.r(s))]))
    z_daughter = float(profile.z(meas["daughter_s"]))
    z_mid = float(profile.z(0.5 * (meas["neck_s"] + meas["daughter_junction_s"])))
    return z_mother, z_daughter, z_mid


def mode_drainage(state, eps=1e-6):
    """The Poiseuille law on the slowest mode of a tethered stationary state: a dict with
    lambda, tau = -1/lambda, the mode's dV2 and d(dp), the tube's conductance G (the
    lubrication integral and the uniform tube of the same length and least radius) and
    tau_P = dV2 / (G d(dp)) for both."""
    profile = profile_from_state(state)
    meas = measure(profile)
    if not meas["has_tether"]:
        raise ValueError(f"(Delta, Bo) = ({state.delta:g}, {state.bond:g}) has no tether")
    z_m, z_d, z_cut = bulb_centres(profile, meas)
    mesh, X = handover.from_steady_state(state)
    info = stability.spectrum(state.delta, state.bond, mesh, X, count=4)
    lam = info["eigenvalues"][0]
    dX, zeta = stability.mode_unknowns(info)
    lay = layout(mesh)

    def pressure_difference(Y):
        _, nodes, p = lay.split(Y)
        mer = meridian_of(mesh, nodes, p[eq.P_LEN])
        Df = traction_jump(mer, nodes[..., eq.GAMMA], state.bond)
        p_m, p_d = axis_pressure(mer, Df, [z_m, z_d])
        return p_d - p_m, mer
    step = eps / np.max(np.abs(dX) / np.maximum(np.abs(X), 1.0))
    dp0, mer0 = pressure_difference(X)
    dp_plus, _ = pressure_difference(X + step * dX)
    dp_minus, _ = pressure_difference(X - step * dX)
    d_dp = (dp_plus - dp_minus) / (2.0 * step)
    dV2 = daughter_volume(mer0, z_cut, zeta)
    s = np.linspace(meas["neck_s"], meas["daughter_junction_s"], 4001)
    G, G_uniform = conductance(s, profile.r(s), profile.z(s), s[0], s[-1])
    tau = -1.0 / lam.real
    return dict(delta=float(state.delta), bo=float(state.bond), eigenvalue=float(lam.real),
                eigenvalue_imag=float(lam.imag), relaxation_time=float(tau),
                tether_radius=meas["tether_radius"], tether_length=meas["tether_length"],
                daughter_radius=meas["daughter_radius"], stationary_pressure_difference=dp0,
                mode_volume=dV2, mode_pressure_difference=float(d_dp), conductance=G,
                conductance_uniform=G_uniform, tau_poiseuille=float(dV2 / (G * d_dp)),
                tau_poiseuille_uniform=float(dV2 / (G_uniform * d_dp)))


#: (key of a mode_drainage row, column title, format) of the table
COLUMNS = (("bo", "Bo", "g"), ("tether_radius", "r", ".4f"), ("tether_length", "L", ".3f"),
           ("relaxation_time", "tau = -1/lambda", ".4g"),
           ("tau_poiseuille", "tau_P (lubrication)", ".4g"),
           ("tau_poiseuille_uniform", "tau_P (uniform tube)", ".4g"),
           ("stationary_pressure_difference", "stationary dp", ".1e"))


def markdown(rows):
    """The table of :func:`mode_drainage` rows, with each Poiseuille estimate's ratio to
    tau."""
    header = [title for _, title, _ in COLUMNS] + ["tau_P / tau"]
    cells = [[row[key] for key, _, _ in COLUMNS]
             + [row["tau_poiseuille"] / row["relaxation_time"]] for row in rows]
    formats = [spec for _, _, spec in COLUMNS] + [".3f"]
    return "\n".join(markdown_table(header, cells, formats)) + "\n"


def main(argv=None):
    p = argparse.ArgumentParser(description="The Poiseuille drainage law against the "
                                "slowest mode of tethered stationary states.")
    p.add_argument("out_json")
    p.add_argument("out_md")
    p.add_argument("states", nargs="+", help="stationary states (tether steady's HDF5)")
    a = p.parse_args(argv)
    rows = sorted((mode_drainage(read_state(path)) for path in a.states),
                  key=lambda row: (row["delta"], row["bo"]))
    with atomic_output(a.out_json) as tmp, open(tmp, "w") as f:
        json.dump(dict(rows=rows, version=code_version()), f, indent=1)
    with atomic_output(a.out_md) as tmp, open(tmp, "w") as f:
        f.write(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
