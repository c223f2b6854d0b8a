"""The numba options shared by every compiled function of the package."""

from numba import njit


def kernel(fn=None, **options):
    """``numba.njit`` cached on disk and with NumPy's error model: a division by zero gives inf or
    nan, which the integrator reports as a status, instead of an exception check at every
    division (about 3 % of the run time). Extra numba options pass through (``@kernel(parallel=True)``)."""
    decorate = njit(cache=True, error_model="numpy", **options)
    return decorate if fn is None else decorate(fn)
