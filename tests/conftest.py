"""Shared fixtures. Numba kernels are cached on disk (cache=True): the first run compiles.
Helper functions live in helpers.py."""
import numpy as np
import pytest


@pytest.fixture(scope="session")
def rng():
    return np.random.default_rng(20131)
