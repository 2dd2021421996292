r"""Step-size control of the time stepper.

A trial step is accepted when its normalised error estimate err = max_j |e . n| / tol is at
most 1 (the error's component normal to the surface: tangential errors are
reparametrisation).  The standard controller for an estimate of order p (e = O(h^p): p = 2
for ROS2, 3 for ROS34PW2) sets the next step h <- h min(3, max(0.2, 0.9 err^(-1/p))); a
rejected step is retried at h max(0.2, 0.9 err^(-1/p)).  Two rejections bypass the estimate:

* a stage that fails (non-finite values, a meridian that crosses the axis, a singular
  stage matrix) is retried at ``FAILURE_FACTOR`` h;
* a step that the spectral-tail guard rejects (it multiplies the tail of H by more than
  ``GUARD_GROWTH``: grid-scale modes that a too-long W step amplifies, which the error
  estimate does not see) is retried at ``GUARD_FACTOR`` h, and later steps are capped at
  ``GUARD_CAP`` h, a cap relaxed by ``CAP_RELAX`` per accepted step.

For ROS34PW2 the same cap is also set by a slow growth of the tail (``trend_fires``: by
more than ``TREND_GROWTH`` over the scheme's ``trend_steps`` accepted steps), and the step
after a rejection does not grow.
"""
import numpy as np

SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 3.0
EXPONENT = -0.5             # -1 / order of the estimate of ROS2
FAILURE_FACTOR = 0.25
GUARD_GROWTH = 3.0
GUARD_FACTOR = 0.45         # = SAFETY 4^EXPONENT: the retry of an estimate of 4 tol
GUARD_CAP = 0.7
CAP_RELAX = 1.02
TREND_GROWTH = 2.0


def retry_factor(err, exponent=EXPONENT):
    """Factor of the step size after a rejection with normalised error ``err`` > 1
    (``exponent``: -1 / the order of the estimate)."""
    return max(MIN_FACTOR, SAFETY * err ** exponent)


def next_step(h, err, exponent=EXPONENT):
    """The next step after an accepted step h with normalised error ``err`` <= 1."""
    return h * min(MAX_FACTOR, max(MIN_FACTOR, SAFETY * max(err, 1e-10) ** exponent))


def guard_fires(tail_new, tail_old, tail_max):
    """Does the trial multiply the spectral tail by more than ``GUARD_GROWTH`` (once it is
    above 1e-3 ``tail_max``)?"""
    return tail_new > max(GUARD_GROWTH * tail_old, 1e-3 * tail_max)


def trend_fires(tails, steps, tail_max):
    """Has the spectral tail grown by more than ``TREND_GROWTH`` over the last ``steps``
    accepted steps (``tails``, oldest first, all on one grid), ending above 0.1
    ``tail_max``?  A slow, steady growth that the per-step guard does not see."""
    return (len(tails) >= steps and tails[-1] > 0.1 * tail_max
            and tails[-1] > TREND_GROWTH * min(tails))


class StepCap:
    """The cap the tail guard puts on later steps: GUARD_CAP h at a guard rejection,
    relaxed by CAP_RELAX per accepted step."""

    def __init__(self):
        self.value = np.inf

    def tighten(self, h):
        self.value = GUARD_CAP * h

    def apply(self, dt):
        """The capped step (and relax the cap)."""
        if np.isfinite(self.value):
            dt = min(dt, self.value)
            self.value *= CAP_RELAX
        return dt
