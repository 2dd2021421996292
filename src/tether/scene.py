"""The vesicle's scene: its volume, its area from the excess area, the input checks.

Units (docs/theory.md): lengths in R0, the radius of the sphere of the same volume, so
the volume is V = 4 pi / 3 and the area A = 4 pi + Delta with Delta > 0 the excess area.
The Bond number Bo >= 0 measures gravity against bending.  Every solver checks its
(delta, bo) here, with one wording.
"""
import math

import numpy as np

VOLUME = 4.0 * np.pi / 3.0


def area(delta):
    """Area A = 4 pi + Delta of the vesicle of excess area ``delta``."""
    return 4.0 * np.pi + delta


def check_case(delta, bo, allow_sphere=False):
    """Raise ValueError naming the parameter unless delta > 0 (>= 0 with ``allow_sphere``)
    and bo >= 0, both finite."""
    for name, v in (("delta", delta), ("bo", bo)):
        if not math.isfinite(v):
            raise ValueError(f"{name} must be a finite number, got {v!r}")
    if delta < 0 or (delta == 0 and not allow_sphere):
        raise ValueError(f"delta (excess area) must be > 0, got {delta} (Delta = 0 is a "
                         "sphere, which cannot deform)")
    if bo < 0:
        raise ValueError(f"bo (Bond number) must be >= 0, got {bo}")
