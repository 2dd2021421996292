"""The vesicle's scene: its volume, its area from the excess area, the input checks.

Units (docs/theory.md): lengths in R0, the radius of the sphere of the same volume, so
the volume is V = 4 pi / 3 and the area A = 4 pi + Delta with Delta > 0 the excess area.
The Bond number Bo >= 0 measures gravity against bending.  Every solver and every entry
point (the ``tether`` command line, the workflow's configuration check) checks its
(delta, bo) here, against the accepted ranges below, with one wording.
"""
import math

import numpy as np

VOLUME = 4.0 * np.pi / 3.0

#: largest accepted excess area: the prolate branch from which the continuation and the
#: time-dependent runs start is the bending-energy minimum of the free vesicle only for a
#: reduced volume v = (1 + Delta / (4 pi))^(-3/2) > 0.652, i.e. Delta < 4.15 (Seifert,
#: Berndl & Lipowsky, Phys. Rev. A 44, 1182 (1991)), and the Bo = 0 shape solve converges
#: up to Delta = 3.9 (21 s) but not at 4 (measured); 3.5 (v = 0.69) keeps a margin
DELTA_MAX = 3.5
#: largest accepted Bond number: the experiments the model describes span Bo in [0, 5000]
#: (Boedec, Jaeger & Leonetti, Phys. Rev. E 88, 010702(R) (2013)).
BO_MAX = 5000.0


def area(delta):
    """Area A = 4 pi + Delta of the vesicle of excess area ``delta``."""
    return 4.0 * np.pi + delta


def delta_range(allow_sphere=False):
    """The accepted range of the excess area, as text: "(0, 3.5]" or "[0, 3.5]"."""
    return f"{'[' if allow_sphere else '('}0, {DELTA_MAX:g}]"


def bo_range():
    """The accepted range of the Bond number, as text: "[0, 5000]"."""
    return f"[0, {BO_MAX:g}]"


def delta_problem(delta, allow_sphere=False):
    """Why ``delta`` is not an accepted excess area ("" if it is)."""
    ok = math.isfinite(delta) and (0 <= delta if allow_sphere else 0 < delta) \
        and delta <= DELTA_MAX
    if ok:
        return ""
    why = " (Delta = 0 is a sphere, which cannot deform)" if delta == 0 else ""
    return f"must be a finite number in {delta_range(allow_sphere)}, got {delta!r}{why}"


def bo_problem(bo):
    """Why ``bo`` is not an accepted Bond number ("" if it is)."""
    if math.isfinite(bo) and 0 <= bo <= BO_MAX:
        return ""
    return f"must be a finite number in {bo_range()}, got {bo!r}"


def check_case(delta, bo, allow_sphere=False):
    """Raise ValueError naming the parameter and its accepted range unless
    0 < delta <= DELTA_MAX (0 <= delta with ``allow_sphere``) and 0 <= bo <= BO_MAX."""
    why = delta_problem(delta, allow_sphere)
    if why:
        raise ValueError(f"delta (excess area) {why}")
    why = bo_problem(bo)
    if why:
        raise ValueError(f"bo (Bond number) {why}")
