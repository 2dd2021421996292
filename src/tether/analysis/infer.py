r"""A tether's minimal radius r from what a microscope measures (docs/experiments.md).

A tether's radius (~R0/50) is below optical resolution; the daughter's radius R2, the tether
length L and the settling speed v are not.  Two routes from (R2, L, v) to r:

* **Eq. (9)**, the paper's force balance of a model tether in dimensional form,

      2 pi kappa (1/r - 1/R2) = lambda eta L v,

  with the fitted friction prefactor lambda (:mod:`tether.analysis.fit`).  Two intervals:
  lambda's bootstrap interval mapped through the formula (the uncertainty of the *mean*
  lambda), and the interval spanned by the friction coefficients of the computed states
  themselves (the scatter of *one* vesicle about the line): lambda is not a constant of the
  family (docs/lambda.md).
* **The computed family**: the stationary states are a two-parameter family (Delta, Bo);
  a measurement gives three dimensionless numbers, R2/R0, L/R0 and U = v eta R0^2 / kappa.
  (L, U) locate the state (U sets Bo through the mother's drag, L then sets Delta: the
  excess area is what the tether is made of); the local friction coefficient
  lambda_U = 2 pi (1/r - 1/R2) / (L U) of the states is interpolated there (Clough-Tocher,
  C1 piecewise cubic on the Delaunay triangulation of (log L, log U)), and r follows from
  the force balance with the measured R2.  Its error estimate is the distance to the
  piecewise-linear interpolant of the same data, scaled by a factor calibrated by
  leave-one-out over the table so that the interval covers at the nominal rate.  Outside
  the convex hull of the states the route refuses (:class:`OutsideFamily`); it never
  extrapolates.

:func:`leave_one_out` measures both routes (and the alternatives of coordinates, target and
interpolant) over the computed states; ``python -m tether.analysis.infer loo`` writes its
table and summary (rule ``infer_loo``).  Everything here works on SI floats or on
dimensionless numbers; unit parsing is the command line's (:mod:`tether.cli.infer`).

Usage:
    python -m tether.analysis.infer loo TABLE.csv LAMBDA.json OUT.csv OUT.json [--boot N]
    python -m tether.analysis.infer docs LOO.json LONG_TIME.json REST_STATUS.json SPECTRA.json
        (SPECTRA.json: stability/spectra.json of the stability study)
"""
import argparse
import json
import math
import sys
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.interpolate import (CloughTocher2DInterpolator, LinearNDInterpolator,
                               RBFInterpolator)
from scipy.spatial import Delaunay, QhullError

from ..atomic import atomic_output, write_text
from . import fit
from .markdown import markdown_table

#: SI constants: Boltzmann's (exact since 2019), standard gravity
BOLTZMANN = 1.380649e-23
STANDARD_GRAVITY = 9.80665
#: defaults of the command line: 20 C; kappa = 25 kT, a typical lipid bilayer (egg PC,
#: DOPC: 20-25 kT); water's viscosity at 20 C and 0.1 MPa (IAPWS 2008: 1.0016 mPa s)
DEFAULT_TEMPERATURE = 293.15
DEFAULT_KAPPA_KT = 25.0
WATER_VISCOSITY_20C = 1.0016e-3
#: nominal coverage of every interval
LEVEL = 0.95
#: fewest interior leave-one-out states from which the family's error factor is calibrated
MIN_CALIBRATION = 10

#: the measured quantities a family is built from, by definition of R2 (docs/lambda.md):
#: the paper's model length pairs with the R2 of its column
DEFINITIONS = {
    "pole": (fit.length_column(*fit.CHOSEN), "daughter_radius_pole"),
    "equator": (fit.length_column(fit.CHOSEN[0], "daughter_radius"), "daughter_radius"),
}
#: fit JSON key of each definition
FIT_KEYS = {"pole": fit.definition_key(fit.CHOSEN[0], "daughter_radius_pole"),
            "equator": fit.definition_key(fit.CHOSEN[0], "daughter_radius")}

COORDINATES = {"length-velocity": ("length", "velocity"),
               "daughter-velocity": ("daughter_radius", "velocity"),
               "daughter-length": ("daughter_radius", "length")}
TARGETS = ("friction", "radius")
METHODS = ("clough_tocher", "linear", "thin_plate", "nearest")
#: the family route: why these, docs/experiments.md; the alternatives' accuracy is measured
#: by :func:`leave_one_out`
CHOSEN = ("length-velocity", "friction", "clough_tocher")
#: tolerance and iteration cap of the Clough-Tocher gradient estimate
CT_TOL, CT_MAXITER = 1e-12, 10000
#: quantities interpolated beside the target, to describe where the measurement lies
DESCRIBE = ("delta", "bo", "daughter_radius", "mother_radius")


class OutsideFamily(ValueError):
    """A measurement outside the convex hull of the computed states (no extrapolation)."""

    def __init__(self, message, options):
        super().__init__(message)
        self.options = tuple(options)


# ------------------------------------------------------------------ dimensional groups

def velocity_unit(kappa, eta, r0):
    """kappa / (eta R0^2): the velocity unit (m/s from SI inputs)."""
    return kappa / (eta * r0 ** 2)


def time_unit(kappa, eta, r0):
    """eta R0^3 / kappa: the time unit, Fig. 1's clock (s from SI inputs)."""
    return eta * r0 ** 3 / kappa


def bond_number(drho, r0, kappa, g=STANDARD_GRAVITY):
    """Bo = drho g R0^4 / kappa."""
    return drho * g * r0 ** 4 / kappa


def density_difference(bo, r0, kappa, g=STANDARD_GRAVITY):
    """drho = Bo kappa / (g R0^4), the inverse of :func:`bond_number`."""
    return bo * kappa / (g * r0 ** 4)


@dataclass(frozen=True)
class Measurement:
    """What a microscope measures, in SI units: R0 (the radius of the sphere of the same
    volume), the daughter's radius R2, the tether length L (the paper's model length: the
    vesicle's length less the mother's and the daughter's diameters), the settling speed v
    (positive), the bending rigidity kappa (J) and the outer viscosity eta (Pa s)."""
    r0: float
    daughter_radius: float
    length: float
    velocity: float
    kappa: float
    eta: float

    def groups(self):
        """(R2/R0, L/R0, U): the dimensionless numbers the measurement fixes."""
        return (self.daughter_radius / self.r0, self.length / self.r0,
                self.velocity / velocity_unit(self.kappa, self.eta, self.r0))


# ------------------------------------------------------------------ Eq. (9)

def eq9_radius(daughter_radius, length, velocity, lam, kappa=1.0, eta=1.0):
    """r from 2 pi kappa (1/r - 1/R2) = lam eta L v: SI inputs give metres; with the default
    kappa = eta = 1 it is the dimensionless form (R0 units, U for v)."""
    return 1.0 / (1.0 / np.asarray(daughter_radius, dtype=float)
                  + lam * eta * np.asarray(length) * np.asarray(velocity)
                  / (2.0 * np.pi * kappa))


def friction_coefficient(tether_radius, daughter_radius, length, velocity):
    """lambda_U = 2 pi (1/r - 1/R2) / (L U) of a state (dimensionless): the lambda that Eq.
    (9) needs to give this state's r from its R2, L and its own settling speed U."""
    return (2.0 * np.pi * (1.0 / np.asarray(tether_radius) - 1.0 / np.asarray(daughter_radius))
            / (np.asarray(length) * np.asarray(velocity)))


def eq9_interval(daughter_radius, length, velocity, lam_low, lam_high, kappa=1.0, eta=1.0):
    """(low, high) of r for lambda in [lam_low, lam_high]: r falls as lambda grows."""
    return (eq9_radius(daughter_radius, length, velocity, lam_high, kappa, eta),
            eq9_radius(daughter_radius, length, velocity, lam_low, kappa, eta))


def scatter_interval(friction, level=LEVEL):
    """(low, high) quantiles of the states' friction coefficients lambda_U: the range of
    lambda that holds for one vesicle of the family with probability ``level``."""
    friction = np.asarray(friction, dtype=float)
    friction = friction[np.isfinite(friction)]
    a = (1.0 - level) / 2.0
    return (float(np.quantile(friction, a, method="lower")),
            float(np.quantile(friction, 1.0 - a, method="higher")))


# ------------------------------------------------------------------ the computed family

def family_states(table, r2_definition="pole"):
    """The tethered states of a stationary table, one row each, with the columns the
    inference uses: delta, bo, tether_radius, daughter_radius (of ``r2_definition``),
    length (the matching model length), velocity (the settling speed, > 0), mother_radius,
    aspect_ratio, friction (lambda_U)."""
    length_col, daughter_col = DEFINITIONS[r2_definition]
    t = table[table["has_tether"].astype(bool)]
    out = pd.DataFrame({
        "delta": t["delta"].to_numpy(float), "bo": t["bo"].to_numpy(float),
        "tether_radius": t["tether_radius"].to_numpy(float),
        "daughter_radius": t[daughter_col].to_numpy(float),
        "length": t[length_col].to_numpy(float),
        "velocity": -t["velocity"].to_numpy(float),
        "mother_radius": t["mother_radius"].to_numpy(float),
        "aspect_ratio": t["aspect_ratio"].to_numpy(float)})
    ok = np.isfinite(out.to_numpy()).all(axis=1) & (out.length > 0) & (out.velocity > 0)
    out = out[ok].reset_index(drop=True)
    out["friction"] = friction_coefficient(out.tether_radius, out.daughter_radius,
                                           out.length, out.velocity)
    return out


class Family:
    """Interpolation over the computed stationary states (a table from
    :func:`family_states`) in the log of two measured groups.

    ``coordinates`` names two of (daughter_radius, length, velocity) (:data:`COORDINATES`);
    ``target`` is "friction" (interpolate lambda_U, r from Eq. (9) with the measured R2) or
    "radius" (interpolate log r); ``method`` one of :data:`METHODS`.  Coordinates are
    standardised by the states' mean and standard deviation, so the triangulation does not
    depend on the units of either axis."""

    def __init__(self, states, coordinates=CHOSEN[0], target=CHOSEN[1], method=CHOSEN[2]):
        if coordinates not in COORDINATES or target not in TARGETS or method not in METHODS:
            raise ValueError(f"unknown family route ({coordinates}, {target}, {method})")
        if len(states) < 3:
            raise ValueError(f"a family needs at least 3 tethered states, got {len(states)}")
        self.states = states.reset_index(drop=True)
        self.coordinates, self.target, self.method = coordinates, target, method
        self.axes = COORDINATES[coordinates]
        raw = np.log(np.column_stack([self.states[a].to_numpy() for a in self.axes]))
        self.mean, self.scale = raw.mean(axis=0), raw.std(axis=0)
        self.points = (raw - self.mean) / self.scale
        self.tri = Delaunay(self.points)
        values = (self.states.friction if target == "friction"
                  else np.log(self.states.tether_radius)).to_numpy()
        self._target = self._interpolant(method, values)
        self._linear = self._interpolant("linear", values)
        self._describe = CloughTocher2DInterpolator(
            self.tri, self.states[list(DESCRIBE)].to_numpy(), tol=CT_TOL, maxiter=CT_MAXITER)

    def _interpolant(self, method, values):
        """A callable of standardised points (m, 2) -> (m,) values."""
        column = values[:, None]   # scipy 1.17 evaluates (n, 1) values 1e4 times faster
        if method == "clough_tocher":
            # the gradient estimate is iterative; scipy's default tolerance (1e-6) leaves
            # errors of ~1e-8 even on linear data, which it should reproduce exactly
            f = CloughTocher2DInterpolator(self.tri, column, tol=CT_TOL, maxiter=CT_MAXITER)
        elif method == "linear":
            f = LinearNDInterpolator(self.tri, column)
        elif method == "thin_plate":
            f = RBFInterpolator(self.points, column, kernel="thin_plate_spline")
        else:
            return lambda x: values[np.argmin(((self.points[None] - x[:, None]) ** 2)
                                              .sum(axis=-1), axis=1)]
        return lambda x: f(x)[:, 0]

    def _point(self, daughter_radius, length, velocity):
        given = dict(daughter_radius=daughter_radius, length=length, velocity=velocity)
        x = np.log(np.column_stack([np.atleast_1d(np.asarray(given[a], dtype=float))
                                    for a in self.axes]))
        return (x - self.mean) / self.scale

    def inside(self, daughter_radius, length, velocity):
        """True where the measurement lies in the convex hull of the states."""
        return self.tri.find_simplex(self._point(daughter_radius, length, velocity)) >= 0

    def _radius(self, value, daughter_radius, length, velocity):
        if self.target == "friction":
            return eq9_radius(daughter_radius, length, velocity, value)
        return np.exp(value)

    def radius(self, daughter_radius, length, velocity):
        """(r, r_linear): the interpolated radius and the piecewise-linear one (its error
        estimate); NaN outside the hull."""
        x = self._point(daughter_radius, length, velocity)
        inside = self.tri.find_simplex(x) >= 0
        value = np.where(inside, self._target(x), np.nan)
        linear = self._linear(x)
        return (self._radius(value, daughter_radius, length, velocity),
                self._radius(linear, daughter_radius, length, velocity))

    def describe(self, daughter_radius, length, velocity):
        """{delta, bo, daughter_radius, mother_radius} of the family at the measurement
        (Clough-Tocher in the same coordinates; NaN outside the hull)."""
        v = self._describe(self._point(daughter_radius, length, velocity))
        return {k: v[:, i] for i, k in enumerate(DESCRIBE)}

    def hull_range(self, axis, daughter_radius, length, velocity):
        """(low, high) of ``axis`` over the hull along the line where the other coordinate
        keeps its measured value (None if that line misses the hull): which measured number
        takes the measurement out of the family."""
        i = self.axes.index(axis)
        j = 1 - i
        x0 = self._point(daughter_radius, length, velocity)[0]
        hits = []
        for a, b in self.tri.convex_hull:
            pa, pb = self.points[a], self.points[b]
            lo, hi = sorted((pa[j], pb[j]))
            if lo <= x0[j] <= hi:
                if pa[j] == pb[j]:
                    hits += [pa[i], pb[i]]
                else:
                    w = (x0[j] - pa[j]) / (pb[j] - pa[j])
                    hits.append(pa[i] + w * (pb[i] - pa[i]))
        if not hits:
            return None

        def to_raw(s):
            return float(np.exp(s * self.scale[i] + self.mean[i]))
        return to_raw(min(hits)), to_raw(max(hits))

    def range(self, axis):
        """(min, max) of ``axis`` over the states."""
        return float(self.states[axis].min()), float(self.states[axis].max())


def loo_radius(states, coordinates=CHOSEN[0], target=CHOSEN[1], method=CHOSEN[2]):
    """Leave-one-out over ``states``: for each state, (r, r_linear) from the family of the
    others at its own R2, L, U (NaN where it lies outside their hull)."""
    n = len(states)
    r = np.full(n, np.nan)
    lin = np.full(n, np.nan)
    for i in range(n):
        others = states.drop(index=i)
        s = states.iloc[i]
        try:
            fam = Family(others, coordinates, target, method)
        except (ValueError, QhullError):  # too few or collinear states: no estimate
            continue
        r[i], lin[i] = (v[0] for v in fam.radius(s.daughter_radius, s.length, s.velocity))
    return r, lin


def error_factor(states, level=LEVEL, route=CHOSEN):
    """k such that |r - r_true| <= k |r - r_linear| for the fraction ``level`` of the states
    in leave-one-out over ``states`` (``level`` quantile of the ratio, rounded up to a
    state); NaN with fewer than :data:`MIN_CALIBRATION` interior states.  Also returns the
    number of states it used."""
    r, lin = loo_radius(states, *route)
    truth = states.tether_radius.to_numpy()
    good = np.isfinite(r) & np.isfinite(lin)
    if good.sum() < MIN_CALIBRATION:
        return float("nan"), int(good.sum())
    err = np.abs(r[good] - truth[good])
    est = np.abs(r[good] - lin[good])
    ratio = np.where(est > 0, err / np.where(est > 0, est, 1.0),
                     np.where(err > 0, np.inf, 0.0))
    return float(np.quantile(ratio, level, method="higher")), int(good.sum())


@dataclass(frozen=True)
class FamilyEstimate:
    """The family route's answer in R0 units: r with its interval, and where the
    measurement lies in the family."""
    radius: float
    low: float
    high: float
    radius_linear: float
    factor: float
    delta: float
    bo: float
    daughter_radius_family: float
    mother_radius_family: float


def family_estimate(fam, factor, daughter_radius, length, velocity):
    """r with the interval r -+ factor |r - r_linear| (dimensionless inputs); raises
    :class:`OutsideFamily` outside the hull, naming the measured numbers that take it out."""
    if not fam.inside(daughter_radius, length, velocity)[0]:
        raise outside_family(fam, daughter_radius, length, velocity)
    r, lin = (float(v[0]) for v in fam.radius(daughter_radius, length, velocity))
    half = factor * abs(r - lin)
    d = {k: float(v[0]) for k, v in fam.describe(daughter_radius, length, velocity).items()}
    return FamilyEstimate(r, r - half, r + half, lin, factor, d["delta"], d["bo"],
                          d["daughter_radius"], d["mother_radius"])


#: which command-line options move each coordinate (the message of OutsideFamily)
AXIS_WORDS = {"length": ("L/R0", "--length"), "velocity": ("U", "--velocity"),
              "daughter_radius": ("R2/R0", "--daughter-radius")}


def outside_family(fam, daughter_radius, length, velocity):
    """The :class:`OutsideFamily` error of a measurement outside the hull of ``fam``."""
    given = dict(daughter_radius=daughter_radius, length=length, velocity=velocity)
    parts, options = [], []
    for axis in fam.axes:
        other = fam.axes[1 - fam.axes.index(axis)]
        name, option = AXIS_WORDS[axis]
        oname = AXIS_WORDS[other][0]
        span = fam.hull_range(axis, daughter_radius, length, velocity)
        value = given[axis]
        if span is None:
            continue
        if not span[0] <= value <= span[1]:
            options.append(option)
            parts.append(f"{name} = {value:.4g}, while the family's states at "
                         f"{oname} = {given[other]:.4g} have {name} in "
                         f"[{span[0]:.4g}, {span[1]:.4g}]")
    if not options:   # the line along one axis misses the hull altogether
        for axis in fam.axes:
            lo, hi = fam.range(axis)
            name, option = AXIS_WORDS[axis]
            if not lo <= given[axis] <= hi:
                options.append(option)
                parts.append(f"{name} = {given[axis]:.4g} is outside the states' "
                             f"[{lo:.4g}, {hi:.4g}]")
    if not options:
        options = [AXIS_WORDS[a][1] for a in fam.axes]
        parts.append("the pair (" + ", ".join(f"{AXIS_WORDS[a][0]} = {given[a]:.4g}"
                                              for a in fam.axes) + ") is outside the hull "
                     "of the states")
    ranges = ", ".join(f"{AXIS_WORDS[a][0]} in [{fam.range(a)[0]:.4g}, {fam.range(a)[1]:.4g}]"
                       for a in fam.axes)
    return OutsideFamily(
        f"{' / '.join(options)}: the measurement lies outside the computed family of "
        f"{len(fam.states)} tethered states ({ranges}): " + "; ".join(parts)
        + "; the family route does not extrapolate", options)


def r0_from_mother_radius(fam, mother_radius, daughter_radius, length, velocity, kappa,
                          eta, tol=1e-12, max_iter=100):
    """R0 (SI) from the mother's measured equatorial radius R: R0 = R / (R/R0)_family at
    the measurement's own groups, by fixed-point iteration (R/R0 is close to 1 and varies
    slowly over the family, so the iteration contracts fast).  Raises :class:`OutsideFamily` if an
    iterate leaves the hull."""
    r0 = mother_radius
    for _ in range(max_iter):
        g = Measurement(r0, daughter_radius, length, velocity, kappa, eta).groups()
        if not fam.inside(*g)[0]:
            raise outside_family(fam, *g)
        new = mother_radius / float(fam.describe(*g)["mother_radius"][0])
        if abs(new - r0) <= tol * r0:
            return new
        r0 = new
    raise ValueError(f"R0 from the mother's radius did not converge in {max_iter} iterations")


def log_sensitivity(func, values, names, step=1e-4):
    """{name: d ln f / d ln x} by central differences in log x, for the positive inputs
    ``values`` (a dict) of a positive function ``func(**values)``."""
    out = {}
    for name in names:
        up, down = dict(values), dict(values)
        up[name] = values[name] * math.exp(step)
        down[name] = values[name] * math.exp(-step)
        out[name] = (math.log(func(**up)) - math.log(func(**down))) / (2.0 * step)
    return out


# ------------------------------------------------------------------ one measurement

#: the measured inputs of :func:`infer_radius` (SI); one of each pair in ``ALTERNATIVES``
INPUTS = ("r0", "mother_radius", "daughter_radius", "length", "vesicle_length", "velocity",
          "kappa", "eta")
ALTERNATIVES = (("r0", "mother_radius"), ("length", "vesicle_length"))
#: the command-line option of each input, for messages
OPTIONS = {k: "--" + k.replace("_", "-") for k in INPUTS}


def tether_length(inputs):
    """L (SI) from the inputs: ``length`` itself, or the model length ``vesicle_length`` -
    2 R - 2 R2 (the vesicle's end-to-end length less the two spheres' diameters)."""
    if inputs.get("length") is not None:
        return inputs["length"]
    length = (inputs["vesicle_length"] - 2.0 * inputs["mother_radius"]
              - 2.0 * inputs["daughter_radius"])
    if not length > 0:
        raise ValueError(f"--vesicle-length must exceed 2 R + 2 R2 = "
                         f"{2 * (inputs['mother_radius'] + inputs['daughter_radius']):.4g} m "
                         f"(the model's two spheres), got {inputs['vesicle_length']:.4g} m")
    return length


def check_inputs(inputs):
    """ValueError naming the option unless exactly one of each alternative pair is given,
    every given input is a finite number > 0, and R2 < R (or R0)."""
    if inputs.get("velocity") is None or inputs.get("daughter_radius") is None:
        raise ValueError("--daughter-radius and --velocity are required")
    for a, b in ALTERNATIVES:
        given = [k for k in (a, b) if inputs.get(k) is not None]
        if len(given) != 1:
            raise ValueError(f"give exactly one of {OPTIONS[a]} and {OPTIONS[b]}"
                             + (" (got both)" if given else ""))
    if inputs.get("vesicle_length") is not None and inputs.get("mother_radius") is None:
        raise ValueError("--vesicle-length needs --mother-radius (L = vesicle length - 2 R "
                         "- 2 R2)")
    for k in INPUTS:
        v = inputs.get(k)
        if v is not None and not (math.isfinite(v) and v > 0):
            raise ValueError(f"{OPTIONS[k]} must be a finite quantity > 0, got {v:g} (SI)")
    big = inputs.get("r0") or inputs.get("mother_radius")
    if not inputs["daughter_radius"] < big:
        which = "--r0" if inputs.get("r0") else "--mother-radius"
        raise ValueError(f"--daughter-radius must be smaller than {which} (the daughter is "
                         f"the small bulb), got {inputs['daughter_radius']:.4g} m against "
                         f"{big:.4g} m")


def resolve_r0(inputs, fam):
    """R0 (SI): ``r0`` itself, or from the mother's radius through the family
    (:func:`r0_from_mother_radius`; raises :class:`OutsideFamily`)."""
    if inputs.get("r0") is not None:
        return inputs["r0"]
    return r0_from_mother_radius(fam, inputs["mother_radius"], inputs["daughter_radius"],
                                 tether_length(inputs), inputs["velocity"], inputs["kappa"],
                                 inputs["eta"])


def eq9_si(inputs, lam):
    """Eq. (9)'s r (m) for the inputs and one lambda."""
    return float(eq9_radius(inputs["daughter_radius"], tether_length(inputs),
                            inputs["velocity"], lam, inputs["kappa"], inputs["eta"]))


def family_si(inputs, fam, factor=0.0):
    """(r0, FamilyEstimate) of the family route: the estimate in R0 units."""
    r0 = resolve_r0(inputs, fam)
    m = Measurement(r0, inputs["daughter_radius"], tether_length(inputs), inputs["velocity"],
                    inputs["kappa"], inputs["eta"])
    return r0, family_estimate(fam, factor, *m.groups())


def infer_radius(inputs, states, fit_entry, friction, route="both", level=LEVEL):
    """Both routes for one measurement.

    ``inputs``: SI values of :data:`INPUTS` (None where not given); ``states``: the family's
    table (:func:`family_states`); ``fit_entry``: lambda's fit (value, ci_low, ci_high, n);
    ``friction``: the friction coefficients lambda_U of the fitted states (Eq. (9)'s
    scatter interval).  ``route``: "both", "eq9" or "family".  Raises ValueError naming the
    option for bad inputs and :class:`OutsideFamily` when the family route is asked for a
    measurement outside it.  Returns a dict (SI lengths)."""
    check_inputs(inputs)
    fam = Family(states)
    out = dict(route=route, level=level, length=tether_length(inputs))
    scaled, outside = scaled_measurement(inputs, fam, route == "eq9")
    out.update(scaled)
    out["outside_family"] = str(outside) if outside is not None else None
    if route in ("both", "eq9"):
        out["eq9"] = eq9_result(inputs, fit_entry, friction, level)
    if route in ("both", "family"):
        out["family"] = family_result(inputs, states, fam, level,
                                      out["groups"]["daughter_radius"])
    return out


def scaled_measurement(inputs, fam, allow_outside=False):
    """({r0, and with r0 the dimensionless groups, velocity_unit, time_unit}, why the
    measurement lies outside the family ``fam`` or None).  Without ``allow_outside`` a
    measurement outside raises :class:`OutsideFamily`, as does an r0 that cannot be
    resolved (then r0 is None when it is allowed)."""
    try:
        r0 = resolve_r0(inputs, fam)
    except OutsideFamily as exc:
        if not allow_outside:
            raise
        return dict(r0=None), exc
    m = Measurement(r0, inputs["daughter_radius"], tether_length(inputs),
                    inputs["velocity"], inputs["kappa"], inputs["eta"])
    g = m.groups()
    out = dict(r0=r0, groups=dict(daughter_radius=g[0], length=g[1], velocity=g[2]),
               velocity_unit=velocity_unit(inputs["kappa"], inputs["eta"], r0),
               time_unit=time_unit(inputs["kappa"], inputs["eta"], r0))
    outside = None if fam.inside(*g)[0] else outside_family(fam, *g)
    if outside is not None and not allow_outside:
        raise outside
    return out, outside


def eq9_result(inputs, fit_entry, friction, level=LEVEL):
    """Eq. (9)'s radius with lambda's bootstrap and the states' scatter intervals, and its
    sensitivity to each input given (SI)."""
    given = {k: v for k, v in inputs.items() if v is not None}
    lam = fit_entry["value"]
    lo, hi = scatter_interval(friction, level)
    return dict(
        lam=lam, lam_low=fit_entry["ci_low"], lam_high=fit_entry["ci_high"],
        n_states=fit_entry["n"], radius=eq9_si(inputs, lam),
        bootstrap=(eq9_si(inputs, fit_entry["ci_high"]), eq9_si(inputs, fit_entry["ci_low"])),
        scatter_lam=(lo, hi), scatter=(eq9_si(inputs, hi), eq9_si(inputs, lo)),
        sensitivity=log_sensitivity(lambda **kw: eq9_si(kw, lam), given, list(given)))


def family_result(inputs, states, fam, level, daughter_radius_group):
    """The family route's radius with its calibrated interval, the family state it
    matches, and its sensitivity to each input given (SI); ``daughter_radius_group``:
    the measured R2 / R0."""
    given = {k: v for k, v in inputs.items() if v is not None}
    factor, n_cal = error_factor(states, level)
    r0, est = family_si(inputs, fam, factor)

    def radius(**kw):
        r0_, e = family_si(kw, fam)
        return e.radius * r0_

    try:
        sens = log_sensitivity(radius, given, list(given))
    except OutsideFamily:   # a measurement on the hull's edge
        sens = {k: float("nan") for k in given}
    return dict(
        radius=est.radius * r0, low=est.low * r0, high=est.high * r0,
        radius_linear=est.radius_linear * r0, factor=factor, calibration_states=n_cal,
        n_states=len(states), delta=est.delta, bo=est.bo,
        density_difference=density_difference(est.bo, r0, inputs["kappa"]),
        daughter_radius=est.daughter_radius_family,
        daughter_radius_mismatch=daughter_radius_group / est.daughter_radius_family - 1.0,
        mother_radius=est.mother_radius_family, sensitivity=sens)


# ------------------------------------------------------------------ leave-one-out

def _summary(err, covered=None, low=None, high=None, truth=None, level=LEVEL):
    err = np.asarray(err, dtype=float)
    good = np.isfinite(err)
    e = err[good]
    out = dict(n=int(good.sum()), outside=int((~good).sum()))
    if e.size:
        a = np.abs(e)
        out.update(median_abs=float(np.median(a)), p90_abs=float(np.quantile(a, 0.9)),
                   max_abs=float(a.max()), mean=float(e.mean()))
    if covered is not None and e.size:
        c = np.asarray(covered)[good]
        width = ((np.asarray(high) - np.asarray(low)) / (2.0 * np.asarray(truth)))[good]
        ok = np.isfinite(width)
        out.update(level=level, coverage=float(np.mean(c[ok])) if ok.any() else float("nan"),
                   n_intervals=int(ok.sum()),
                   median_half_width=float(np.median(width[ok])) if ok.any() else float("nan"))
    return out


def leave_one_out(table, fit_result, n_boot=2000, seed=1, level=LEVEL, r2_definition="pole",
                  alternatives=True):
    """Both routes over the tethered states of ``table``, each state inferred from its own
    R2, L and U (and Bo for the Eq. (9) variant that knows it) with that state removed from
    the table: lambda refitted (with its bootstrap) and the family rebuilt and its error
    factor recalibrated without it.  Returns (rows, summary): one row per state, method and
    interval; a summary per method."""
    states = family_states(table, r2_definition)
    length_col, daughter_col = DEFINITIONS[r2_definition]
    min_aspect = fit_result["min_aspect_ratio"]
    fit_states = fit.tether_states(table, min_aspect)
    n = len(states)
    rows = []
    for i in range(n):
        s = states.iloc[i]
        others = fit_states[~((fit_states.delta == s.delta) & (fit_states.bo == s.bo))]
        rows += loo_eq9_rows(s, others, daughter_col, r2_definition, n_boot, seed, level)
        rows.append(loo_family_row(states, i, level))
    if alternatives:
        rows += loo_alternative_rows(states)
    df = pd.DataFrame(rows)
    k_full, n_cal = error_factor(states, level)
    meta = dict(level=level, n_states=n, r2_definition=r2_definition,
                length_column=length_col, daughter_column=daughter_col,
                chosen=dict(zip(("coordinates", "target", "method"), CHOSEN)),
                error_factor=k_full, error_factor_states=n_cal, bootstrap=n_boot, seed=seed,
                fit_min_aspect_ratio=min_aspect)
    return df, dict(meta=meta, methods=loo_summary(df, level))


def loo_row(s, method, interval, r, low=np.nan, high=np.nan):
    """One row of :func:`leave_one_out`: the radius ``r`` (NaN: no answer) inferred for
    the state ``s`` by ``method`` with the interval [low, high] of kind ``interval``."""
    truth = s.tether_radius
    inside = bool(np.isfinite(r))
    covered = (bool(low <= truth <= high) if np.isfinite(low) and np.isfinite(high)
               else None)
    return dict(delta=s.delta, bo=s.bo, aspect_ratio=s.aspect_ratio,
                method=method, interval=interval, inside=inside,
                tether_radius=truth, inferred=r,
                rel_error=(r / truth - 1.0) if inside else np.nan,
                low=low, high=high, covered=covered)


def loo_eq9_rows(s, others, daughter_col, r2_definition, n_boot, seed, level):
    """Eq. (9)'s rows for the state ``s`` with lambda fitted to the states ``others``: with
    the measured U and lambda's bootstrap or the states' scatter interval, and with
    (2/9) Bo for U."""
    f = fit.fit_lambda(others, fit.CHOSEN[0], daughter_col, n_boot=n_boot, seed=seed)
    r = float(eq9_radius(s.daughter_radius, s.length, s.velocity, f["value"]))
    lo, hi = eq9_interval(s.daughter_radius, s.length, s.velocity, f["ci_low"], f["ci_high"])
    rows = [loo_row(s, "eq9", "bootstrap", r, float(lo), float(hi))]
    fr = family_states(others, r2_definition).friction
    slo, shi = scatter_interval(fr, level)
    lo, hi = eq9_interval(s.daughter_radius, s.length, s.velocity, slo, shi)
    rows.append(loo_row(s, "eq9", "scatter", r, float(lo), float(hi)))
    r_bo = float(eq9_radius(s.daughter_radius, s.length, (2.0 / 9.0) * s.bo, f["value"]))
    lo, hi = eq9_interval(s.daughter_radius, s.length, (2.0 / 9.0) * s.bo, f["ci_low"],
                          f["ci_high"])
    rows.append(loo_row(s, "eq9_bo", "bootstrap", r_bo, float(lo), float(hi)))
    return rows


def loo_family_row(states, i, level):
    """The family route's row for state ``i`` of ``states``, from the family of the others
    (no answer outside their hull, or with too few or collinear states)."""
    s = states.iloc[i]
    rest = states.drop(index=i).reset_index(drop=True)
    try:
        fam = Family(rest)
    except (ValueError, QhullError):
        return loo_row(s, "family", "calibrated", np.nan)
    if not fam.inside(s.daughter_radius, s.length, s.velocity)[0]:
        return loo_row(s, "family", "calibrated", np.nan)
    k, _ = error_factor(rest, level)
    est = family_estimate(fam, k, s.daughter_radius, s.length, s.velocity)
    return loo_row(s, "family", "calibrated", est.radius, est.low, est.high)


def loo_alternative_rows(states):
    """The rows of the alternative routes (coordinates, target, method; no interval)."""
    rows = []
    for coords in COORDINATES:
        for target in TARGETS:
            for method in METHODS:
                route = (coords, target, method)
                if route == CHOSEN or (method == "nearest" and target == "radius"):
                    continue
                r, _ = loo_radius(states, *route)
                rows += [loo_row(states.iloc[i], route_name(route), "none", r[i])
                         for i in range(len(states))]
    return rows


def loo_summary(df, level=LEVEL):
    """{method: summary} of the rows ``df`` of :func:`leave_one_out`, and Eq. (9)'s on the
    states where the family answers (``eq9|bootstrap|family_states``)."""
    summary = {}
    for (method, interval), g in df.groupby(["method", "interval"], sort=False):
        key = method if interval in ("none", "calibrated") else f"{method}|{interval}"
        if interval == "none":
            summary[key] = _summary(g.rel_error)
        else:
            summary[key] = _summary(g.rel_error, g.covered.fillna(False).astype(bool), g.low,
                                    g.high, g.tether_radius, level)
    inside = df[(df.method == "family")].set_index(["delta", "bo"]).inside
    common = df[(df.method == "eq9") & (df.interval == "bootstrap")]
    common = common[[bool(inside.get((d, b), False)) for d, b in zip(common.delta, common.bo)]]
    summary["eq9|bootstrap|family_states"] = _summary(
        common.rel_error, common.covered.fillna(False).astype(bool), common.low, common.high,
        common.tether_radius, level)
    return summary


def route_name(route):
    coords, target, method = route
    a, b = COORDINATES[coords]
    return f"{target}({a},{b}):{method}"


# ------------------------------------------------------------------ generated tables

#: the rows of :func:`loo_table`: the two routes with their intervals
ROUTE_LABELS = {
    "eq9|bootstrap": "Eq. (9), fitted lambda, measured U; lambda's bootstrap interval",
    "eq9|scatter": "Eq. (9), fitted lambda, measured U; the states' scatter interval",
    "eq9_bo|bootstrap": "Eq. (9) with (2/9) Bo for U (density known); lambda's bootstrap",
    "family": "**family: lambda_U in (L, U), Clough-Tocher; calibrated interval**",
}


def percent(x):
    """A fraction in per cent, two significant digits (whole per cents from 100 % on)."""
    v = 100.0 * x
    return f"{v:.0f} %" if abs(v) >= 100 else f"{v:.2g} %"


def _density(x):
    return f"{x:.0f} kg/m^3" if x >= 1000 else f"{x:.3g} kg/m^3"


def loo_table(loo):
    """Markdown rows: the accuracy and interval coverage of each route (a leave-one-out
    summary of :func:`leave_one_out`)."""
    m = loo["methods"]
    nan = float("nan")
    rows = []
    for key, label in ROUTE_LABELS.items():
        r = m[key]
        if r["n"]:
            rows.append((label, r["n"], r["median_abs"], r["p90_abs"], r["max_abs"],
                         f"{r['mean'] * 100:+.2g} %", r.get("coverage", nan),
                         r.get("median_half_width", nan)))
    return markdown_table(["route", "states", "median abs. error", "90th percentile", "max",
                           "mean", f"{percent(loo['meta']['level'])} interval covers",
                           "median half-width"], rows,
                          formats=[None, None, percent, percent, percent, None, ".2f",
                                   percent])


def alternatives_table(loo):
    """Markdown rows: every family interpolation compared, best median first."""
    m = loo["methods"]
    chosen = route_name(CHOSEN)
    alt = [(k, v) for k, v in m.items() if ":" in k and v["n"]]
    alt.append((chosen, m["family"]))
    alt.sort(key=lambda kv: kv[1]["median_abs"])
    rows = []
    for k, v in alt:
        mark = "**" if k == chosen else ""
        rows.append((f"{mark}{k}{mark}", v["n"], v["median_abs"], v["p90_abs"], v["max_abs"]))
    return markdown_table(["target (coordinates): interpolant", "states", "median abs. error",
                           "90th percentile", "max"], rows,
                          formats=[None, None, percent, percent, percent])


def groups_table(r0s=(5e-6, 10e-6, 20e-6, 40e-6), bos=(100.0, 300.0, 1000.0),
                 kappa=DEFAULT_KAPPA_KT * BOLTZMANN * DEFAULT_TEMPERATURE,
                 eta=WATER_VISCOSITY_20C):
    """Markdown rows: the units and the density difference of a few Bond numbers, by R0
    (kappa, eta: the command line's defaults)."""
    rows = [(f"{r0 * 1e6:g} um", f"{velocity_unit(kappa, eta, r0) * 1e6:.3g} um/s",
             f"{time_unit(kappa, eta, r0):.3g} s",
             *(_density(density_difference(b, r0, kappa)) for b in bos)) for r0 in r0s]
    return markdown_table(["R0", "velocity unit kappa / (eta R0^2)",
                           "time unit eta R0^3 / kappa",
                           *(f"drho at Bo = {b:g}" for b in bos)], rows)


# ------------------------------------------------------------------ relaxation times

def relaxation_times(long_time, rest_status, spectra):
    """The measured and predicted times toward rest, in units of eta R0^3 / kappa, from the
    committed results: the grid run from the prolate shape at the long-time case (its
    stationarity time), the Fig. 1 run from the prolate shape to rest on the panels (its
    stationarity time, the e-folding time of its final approach) and the slowest mode of
    the linearisation of each stationary state of the stability study.  Each entry: case,
    what, value, source."""
    lt = (long_time["delta"], long_time["bo"])
    ci = rest_status["closing_in"]
    stat = rest_status["stationarity"]
    state = ("to the stationarity test" if rest_status["stationary"] else
             "not yet stationary at")
    out = [dict(case=lt, what="from the prolate shape to stationary (Fourier grid; the "
                "run's test: co-moving velocity <= 1e-6 abs(U), shape-change rate <= 1e-3)",
                value=long_time["final_time"],
                source="benchmarks/long_time_comparison.json: final_time"),
           dict(case="fig1", what=f"from the prolate shape {state} (panels; co-moving "
                f"velocity <= {stat['stat_tol']:g} abs(U), shape-change rate <= "
                f"{stat['stat_rate']:g})", value=rest_status["final_time"],
                source="evolve/fig1_rest_status.json: final_time"),
           dict(case="fig1", what="e-folding time of abs(U / U_steady - 1) over that run's "
                "second half", value=ci["velocity_gap_efold"],
                source="evolve/fig1_rest_status.json: closing_in.velocity_gap_efold")]
    for case in spectra.get("cases", []):
        if case.get("relaxation_time"):
            out.append(dict(case=(case["delta"], case["bo"]),
                            what="slowest mode of the linearised evolution, -1/lambda",
                            value=case["relaxation_time"],
                            source="stability/spectra.json: relaxation_time"))
    return out


def relaxation_table(long_time, rest_status, spectra, fig1_case, r0s=(5e-6, 10e-6, 20e-6),
                     kappa=DEFAULT_KAPPA_KT * BOLTZMANN * DEFAULT_TEMPERATURE,
                     eta=WATER_VISCOSITY_20C):
    """Markdown rows: each measured time toward rest in time units and in seconds for
    vesicles of radius ``r0s`` (kappa, eta: the command line's defaults), and its source."""
    rows = relaxation_times(long_time, rest_status, spectra)
    units = [time_unit(kappa, eta, r0) for r0 in r0s]
    cells = []
    for row in rows:
        case = fig1_case if row["case"] == "fig1" else row["case"]
        cells.append((f"({case[0]:g}, {case[1]:g})", row["what"], f"{row['value']:.3g}",
                      *(_seconds(row["value"] * u) for u in units)))
    lines = markdown_table(["(Delta, Bo)", "time", "in eta R0^3 / kappa",
                            *(f"R0 = {r0 * 1e6:g} um" for r0 in r0s)], cells)
    lines += ["", "Read from data/full/: " + "; ".join(
        f"`{r['source'].split(': ')[0]}` ({r['source'].split(': ')[1]})" for r in rows) + "."]
    return lines


#: the generated blocks of docs/experiments.md, each between these two lines
BLOCK_BEGIN = "<!-- generated by python -m tether.analysis.infer docs: {name} -->"
BLOCK_END = "<!-- end of the generated block -->"


def replace_blocks(text, blocks):
    """``text`` with the lines between each block's begin and end markers replaced by
    ``blocks[name]``; ValueError if a block's markers are missing."""
    for name, lines in blocks.items():
        begin = BLOCK_BEGIN.format(name=name)
        i = text.find(begin)
        j = text.find(BLOCK_END, i)
        if i < 0 or j < 0:
            raise ValueError(f"no generated block {name!r} in the page")
        text = text[:i + len(begin)] + "\n" + "\n".join(lines) + "\n" + text[j:]
    return text


def docs_blocks(loo, long_time, rest_status, spectra, fig1_case=(0.97, 490.0)):
    """{name: lines} of the generated blocks of docs/experiments.md."""
    return {"groups": groups_table(),
            "loo": loo_table(loo) + ["", "Every family interpolation compared (no "
                                     "interval):", ""] + alternatives_table(loo),
            "relaxation": relaxation_table(long_time, rest_status, spectra, fig1_case)}


def _seconds(t):
    if t < 120:
        return f"{t:.3g} s"
    if t < 7200:
        return f"{t / 60:.3g} min"
    return f"{t / 3600:.3g} h"


# ------------------------------------------------------------------ command line

def main(argv=None):
    ap = argparse.ArgumentParser(description="leave-one-out accuracy of the inference of "
                                 "the tether radius; the generated blocks of "
                                 "docs/experiments.md")
    sub = ap.add_subparsers(dest="what", required=True)
    lo = sub.add_parser("loo", help="leave-one-out table and summary of both routes")
    lo.add_argument("table")
    lo.add_argument("fit")
    lo.add_argument("csv_out")
    lo.add_argument("json_out")
    lo.add_argument("--boot", type=int, default=2000,
                    help="bootstrap resamplings of each refit (default 2000)")
    lo.add_argument("--seed", type=int, default=1)
    do = sub.add_parser("docs", help="print the generated blocks of docs/experiments.md")
    do.add_argument("loo", help="the leave-one-out summary (fit/inference_loo.json)")
    do.add_argument("long_time", help="benchmarks/long_time_comparison.json")
    do.add_argument("rest_status", help="evolve/fig1_rest_status.json")
    do.add_argument("spectra", help="stability/spectra.json")
    do.add_argument("--fig1", nargs=2, type=float, default=(0.97, 490.0),
                    metavar=("DELTA", "BO"), help="the Fig. 1 case (default 0.97 490)")
    do.add_argument("--write", metavar="PAGE",
                    help="replace the blocks in PAGE (docs/experiments.md) instead of printing")
    args = ap.parse_args(argv)
    if args.what == "docs":
        loaded = [json.load(open(p)) for p in (args.loo, args.long_time, args.rest_status,
                                                args.spectra)]
        blocks = docs_blocks(*loaded, fig1_case=tuple(args.fig1))
        if args.write:
            with open(args.write) as f:
                write_text(args.write, replace_blocks(f.read(), blocks))
            return 0
        for name, lines in blocks.items():
            print("\n".join([BLOCK_BEGIN.format(name=name), *lines, BLOCK_END, ""]))
        return 0
    if args.boot < 10:
        ap.error(f"--boot must be an integer >= 10 (got {args.boot})")
    try:
        table = pd.read_csv(args.table)
        fit_result = json.load(open(args.fit))
        rows, summary = leave_one_out(table, fit_result, n_boot=args.boot, seed=args.seed)
    except (OSError, KeyError, ValueError) as exc:
        print(f"tether.analysis.infer: {exc}", file=sys.stderr)
        return 2
    with atomic_output(args.csv_out) as tmp:
        rows.to_csv(tmp, index=False)
    write_text(args.json_out, json.dumps(summary, indent=2) + "\n")
    m = summary["methods"]
    print(f"leave-one-out over {summary['meta']['n_states']} states: Eq. (9) median |error| "
          f"{m['eq9|bootstrap']['median_abs']:.3g} (bootstrap interval covers "
          f"{m['eq9|bootstrap']['coverage']:.2f}); family median |error| "
          f"{m['family'].get('median_abs', float('nan')):.3g} "
          f"(covers {m['family'].get('coverage', float('nan')):.2f})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
