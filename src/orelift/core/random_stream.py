"""Counter-based random numbers: the k-th normal variate of stream s under seed S is a pure
function of (S, s, k), so a run draws the same numbers whatever the threads or the order in which
particles are stepped. The hash is SplitMix64's finaliser (Steele, Lea & Flood 2014), applied
to the seed, then the stream, then the counter; normals by the Box-Muller transform."""

import math

import numpy as np

from orelift._jit import kernel

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@kernel(inline="always")
def _mix(z):
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@kernel
def uniform(seed, stream, counter):
    """A uniform variate in (0, 1) (53 random bits, never 0 or 1)."""
    h = _mix(np.uint64(seed) + _GOLDEN)
    h = _mix(h ^ (np.uint64(stream) * _GOLDEN))
    h = _mix(h ^ (np.uint64(counter) * _M1))
    return (float(h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@kernel
def normal_pair(seed, stream, counter):
    """Two independent standard normal variates from the uniforms 2 counter and 2 counter + 1."""
    u1 = uniform(seed, stream, 2 * counter)
    u2 = uniform(seed, stream, 2 * counter + 1)
    rad = math.sqrt(-2.0 * math.log(u1))
    return rad * math.cos(2.0 * math.pi * u2), rad * math.sin(2.0 * math.pi * u2)
