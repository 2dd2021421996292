"""tether: a settling vesicle pulls a stationary membrane tether (Boedec, Jaeger & Leonetti,
Phys. Rev. E 88, 010702(R), 2013), reproduced with an axisymmetric boundary-integral method.

Units and conventions: ``docs/theory.md`` and ``docs/conventions.md``;
lengths in R0, force densities in kappa/R0^3, velocities in kappa/(eta R0^2).
"""
from .version import __version__, code_version

__all__ = ["__version__", "code_version"]
