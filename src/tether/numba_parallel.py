"""Decorator for the few kernels that loop over independent targets in parallel.

Threads are numba's; set them with ``numba.set_num_threads`` (the command line does so from
``--threads``; Snakemake rules pass their ``threads``).
"""
from numba import njit

pjit = njit(cache=True, parallel=True, fastmath=False, error_model="numpy")
