"""The two decorators every numba kernel in this package uses.

``cache=True`` writes compiled machine code next to the sources (``__pycache__``), so the
JIT cost is paid once per machine and not once per process; ``fastmath`` stays off because
several kernels rely on exact IEEE cancellation behaviour (series near the axis, logarithms
of small ratios near the singular point).

``pjit`` is for the few kernels that loop over independent targets in parallel.  Threads
are numba's; set them with ``numba.set_num_threads`` (the command line does so from
``--threads``; Snakemake rules pass their ``threads``).
"""
from numba import njit

jit = njit(cache=True, fastmath=False, error_model="numpy")
pjit = njit(cache=True, parallel=True, fastmath=False, error_model="numpy")
