"""Dormand-Prince 5(4) step with Shampine's quartic dense output (Dormand & Prince 1980;
Shampine 1986; the tableau as in Hairer, Norsett & Wanner, Solving ODEs I, and SciPy's RK45).
"""

import numpy as np

from orelift._jit import kernel

N_STAGES = 7  # the last the derivative at the step's end (first same as last)
C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
A = np.array(
    [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
        [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
        [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
        [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
        [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
    ]
)
E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])
P = np.array(
    [
        [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
        [0.0, 0.0, 0.0, 0.0],
        [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
        [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
        [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408, 701980252875 / 199316789632],
        [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
        [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
    ]
)


@kernel(inline="always")
def stage_state(y, k, h, s, out):
    """The state of stage s, y + h sum_j A[s, j] k[j], into ``out`` (the state index innermost:
    independent updates instead of one dependent sum per component)."""
    n = y.shape[0]
    for i in range(n):
        out[i] = y[i]
    for j in range(s):
        c = h * A[s, j]
        for i in range(n):
            out[i] += c * k[j, i]


@kernel
def dense(y, k, h, theta, out):
    """Quartic continuous extension on a step of size h from y with stages k (7 x n)."""
    n = y.shape[0]
    for i in range(n):
        out[i] = y[i]
    for s in range(7):
        b = theta * (P[s, 0] + theta * (P[s, 1] + theta * (P[s, 2] + theta * P[s, 3])))
        if b != 0.0:
            for i in range(n):
                out[i] += h * b * k[s, i]


@kernel(inline="always")
def dense_rows(y, k, h, t, times, lo, hi, rows, col):
    """``dense`` of the components lo to hi - 1 at each of ``times`` (in [t, t + h]) into the
    columns col, col + 1, ... of ``rows``: each component's four polynomial coefficients are summed
    once for all the times (as DOPRI5's ``CONTD5``, Hairer, Norsett & Wanner), a quarter of
    ``dense``'s work per time when a step holds many output times."""
    for i in range(lo, hi):
        b1 = b2 = b3 = b4 = 0.0
        for s in range(7):
            b1 += P[s, 0] * k[s, i]
            b2 += P[s, 1] * k[s, i]
            b3 += P[s, 2] * k[s, i]
            b4 += P[s, 3] * k[s, i]
        c = col + i - lo
        for r in range(times.shape[0]):
            theta = (times[r] - t) / h
            rows[r, c] = y[i] + h * theta * (b1 + theta * (b2 + theta * (b3 + theta * b4)))


def _hermite_weights() -> np.ndarray:
    """(4, 3): stage s = 2..5 as HERMITE[s - 2] . (f0, f1, (y1 - y0)/h), so that ``dense`` of a
    step whose stages 0 and 6 hold the derivatives f0, f1 at its ends is the cubic Hermite
    interpolant of (y0, f0) and (y1, f1). Rows 2-5 of ``P`` have rank 2 and the cubic's
    coefficients lie in their span, so that the least-squares solution is exact (asserted)."""
    cubic = np.array(
        [[1.0, -2.0, 1.0, 0.0], [0.0, -1.0, 1.0, 0.0], [0.0, 3.0, -2.0, 0.0]]
    )  # f0, f1, D by theta power
    rhs = cubic - np.array([P[0], P[6], np.zeros(4)])
    weights = np.linalg.lstsq(P[2:6].T, rhs.T, rcond=None)[0]
    assert np.allclose(P[2:6].T @ weights, rhs.T, atol=1e-13)
    return weights


HERMITE = _hermite_weights()


@kernel(inline="always")
def hermite_stages(y, ynew, k, h):
    """Stages 2-5 of a step from y to ynew whose k[0], k[6] hold the derivatives at its ends, so
    that ``dense`` and ``dense_rows`` give the cubic Hermite interpolant over it (the dense output
    of a step that is not a Dormand-Prince step: ``orelift.core.impact_step``)."""
    for i in range(y.shape[0]):
        d = (ynew[i] - y[i]) / h
        for s in range(4):
            k[2 + s, i] = HERMITE[s, 0] * k[0, i] + HERMITE[s, 1] * k[6, i] + HERMITE[s, 2] * d
