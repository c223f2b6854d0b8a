"""The stepping engine that one particle (``orelift.core.integrator.advance``) and a group of
particles (``orelift.swarm.cluster``) share: the embedded error estimate of a Dormand-Prince 5(4)
step and its norm, the step-size controller with its rules after rejections, the search for a
contact's start or end on the dense output, and the stage quadrature of a contact's impulse.

The crossing search works by reverse communication (as ODEPACK's root finders and ARPACK do):
the caller evaluates the gap where the search asks and feeds it back, so that one search serves
any gap function (a particle's wall overlap, a pair's overlap) without passing functions, which
would keep numba from caching the callers on disk.
"""

import math

from orelift._jit import kernel
from orelift.core.dopri import A, E

# the tangential spring of a wall contact, components 6-8 of a particle's state
SPRING_LO, SPRING_HI = 6, 9
# relative error allowed per step; larger is a rejection
MAX_ERROR = 1.0


@kernel(inline="always")
def error_estimate(k, h, out):
    """The embedded error estimate h sum_s E[s] k[s] of a step into ``out`` (the difference of
    the 5th- and 4th-order solutions)."""
    n = out.shape[0]
    for i in range(n):
        out[i] = 0.0
    for s in range(7):
        c = h * E[s]
        for i in range(n):
            out[i] += c * k[s, i]


@kernel(inline="always")
def error_norm(err, y, ynew, lo, hi, rtol, atol, spring_free):
    """RMS of err[lo:hi] scaled by atol + rtol max(|y|, |ynew|). With ``spring_free``, not the
    tangential spring (components lo + 6 to lo + 8): in a sustained contact the spring sits at its
    Coulomb limit, whose projection is not smooth, and its nanometre size against atol would hold
    the step far below what the motion needs."""
    acc = 0.0
    count = 0
    for i in range(lo, hi):
        if spring_free and SPRING_LO <= i - lo < SPRING_HI:
            continue
        sc = atol + rtol * max(abs(y[i]), abs(ynew[i]))
        acc += (err[i] / sc) ** 2
        count += 1
    return math.sqrt(acc / count)


NAN_RETRIES = 8  # trial steps in a row whose state may have NaN (each retried at 0.1 h) before a run fails


@kernel(inline="always")
def any_nan(v):
    """Whether v holds a NaN (a NaN is not cured by smaller steps, an overflow may be)."""
    for i in range(v.shape[0]):
        if math.isnan(v[i]):
            return True
    return False


@kernel(inline="always")
def screened_error(err, ynew, nan_trials, retries):
    """The error of a trial step whose state is ``ynew``, and how many trials in a row had NaN:
    a NaN (a stage off the domain, as beyond the wall in a long step) is taken as an overflow,
    infinite error and a retry at 0.1 h (``shrunk_step``), ``retries`` times in a row at most.
    Returns (err, nan_trials, failed)."""
    if any_nan(ynew):
        return math.inf, nan_trials + 1, nan_trials + 1 > retries
    return err, 0, False


@kernel(inline="always")
def all_finite(v):
    for i in range(v.shape[0]):
        if not math.isfinite(v[i]):
            return False
    return True


@kernel(inline="always")
def shrunk_step(h, err, rejected, h_rejected, err_rejected):
    """The step to retry after a rejection of h with error err: 0.1 h for an overflow; after a
    second rejection in a row, the order the two trials show (below 5 where the solution is not
    smooth, as at the delta^(1/4) onset of the contact dashpot, eq. 19); else the 5th-order rule."""
    if not math.isfinite(err):
        return 0.1 * h
    if rejected and err < err_rejected:
        q = min(5.0, max(1.0, math.log(err_rejected / err) / math.log(h_rejected / h)))
        return h * max(0.01, 0.9 * err ** (-1.0 / q))
    return h * max(0.2, 0.9 * err**-0.2)


@kernel(inline="always")
def controller_start(h):
    """The step-size controller's state at the start of a run of steps from h: (no rejection
    yet, the last rejected trial's h and err, the NaN trials in a row, the step before a cut)."""
    return False, 0.0, 0.0, 0, h


@kernel(inline="always")
def rejected_step(h, err, rejected, h_rejected, err_rejected):
    """After the trial h with error err is rejected: (the step to retry, the last rejected
    trial's h and err), by ``shrunk_step``."""
    return shrunk_step(h, err, rejected, h_rejected, err_rejected), h, err


@kernel(inline="always")
def grown_step(h, err, rejected):
    """The next step after an accepted h with error err (Hairer, Norsett & Wanner, II.4): grown at
    most tenfold, and not grown right after a rejection."""
    fac = 10.0 if err == 0.0 else min(10.0, max(0.2, 0.9 * err**-0.2))
    return h * (min(fac, 1.0) if rejected else fac)


@kernel(inline="always")
def impulse_start(load, h):
    """Open the stage quadrature of a contact's impulse over a step of h: ``load`` holds the
    contact force at the step's start in [0:3], its force at the end in [3:6] and the impulse over
    the step in [6:9], by the weights that advance the velocity (so that the impulse is exactly
    the velocity change the contact force made)."""
    for i in range(3):
        load[6 + i] = h * A[6, 0] * load[i]


@kernel(inline="always")
def impulse_stage(load, s, h, fx, fy, fz):
    """Add stage s's contact force (fx, fy, fz) to the quadrature (``impulse_start``); stage 6
    (first same as last) is the force at the step's end."""
    if s < 6:
        load[6] += h * A[6, s] * fx
        load[7] += h * A[6, s] * fy
        load[8] += h * A[6, s] * fz
    else:
        load[3], load[4], load[5] = fx, fy, fz


# the crossing search's state (``crossing_start``, ``crossing_feed``)
(
    CS_MODE,
    CS_UPWARD,
    CS_Q,
    CS_LO,
    CS_G_LO,
    CS_G_END,
    CS_A,
    CS_B,
    CS_GA,
    CS_GB,
    CS_SIDE,
    CS_M,
    CS_TRIES,
    CS_RESULT,
) = range(14)
N_CS = 14
_PROBING, _LOCATING = 0.0, 1.0
# the bracket's width where a located crossing stops, and the most trial points it takes
_TOLERANCE, _MAX_TRIES = 1e-13, 200


@kernel(inline="always")
def illinois_point(a, b, ga, gb):
    """The next trial point of the Illinois method in the bracket [a, b] with values ga, gb (the
    false-position point, or the midpoint where round-off puts it outside)."""
    m = (a * gb - b * ga) / (gb - ga)
    return m if a < m < b else 0.5 * (a + b)


@kernel(inline="always")
def illinois_update(a, b, ga, gb, m, gm, side):
    """The bracket after the trial (m, gm), halving the value kept on the same side twice running
    (Dowell & Jarratt 1971). Returns (a, b, ga, gb, side)."""
    if (gm < 0.0) == (ga < 0.0):
        if side == -1:
            gb *= 0.5
        return m, b, gm, gb, -1
    if side == 1:
        ga *= 0.5
    return a, m, ga, gm, 1


@kernel(inline="always")
def _bracketed(cs):
    """The next trial point in the located bracket, or -1 with the crossing in CS_RESULT: just
    before an entry (``upward``), just after an exit."""
    if cs[CS_B] - cs[CS_A] < _TOLERANCE or cs[CS_TRIES] >= _MAX_TRIES:
        cs[CS_RESULT] = cs[CS_A] if cs[CS_UPWARD] != 0.0 else cs[CS_B]
        return -1.0
    cs[CS_M] = illinois_point(cs[CS_A], cs[CS_B], cs[CS_GA], cs[CS_GB])
    cs[CS_TRIES] += 1.0
    return cs[CS_M]


@kernel(inline="always")
def _probe(cs, g):
    """The gap g at probe CS_Q (at theta = CS_Q / 4) against the last one: a sign change in the
    search's direction brackets the crossing; returns the next point to evaluate, or -1."""
    while True:
        theta = 0.25 * cs[CS_Q]
        g_lo = cs[CS_G_LO]
        crossed = (g_lo < 0.0 <= g) if cs[CS_UPWARD] != 0.0 else (g_lo > 0.0 >= g)
        if crossed:
            cs[CS_MODE] = _LOCATING
            cs[CS_A], cs[CS_B], cs[CS_GA], cs[CS_GB] = cs[CS_LO], theta, g_lo, g
            cs[CS_SIDE] = 0.0
            return _bracketed(cs)
        if cs[CS_Q] >= 4.0:
            return -1.0
        cs[CS_LO], cs[CS_G_LO] = theta, g
        cs[CS_Q] += 1.0
        if cs[CS_Q] < 4.0:
            return 0.25 * cs[CS_Q]
        g = cs[CS_G_END]  # the step's end: its gap is known


@kernel(inline="always")
def crossing_start(cs, g0, g1, upward, interior):
    """Start the search for the smallest theta in (0, 1] of a step where a gap (> 0 inside the
    contact) goes from g0 to g1 through zero upwards (``upward``: a contact starts) or downwards
    (it ends), on the dense output: at the step's end, and where ``interior`` at three interior
    points too, so that a brief contact inside a long step is not jumped over; the crossing found
    is located by the Illinois method to 1e-13. Returns the first theta at which the caller must
    evaluate the gap and feed it to ``crossing_feed``, or -1 when the search is over without one.
    ``crossing_result`` then gives the crossing, or -1 where there is none."""
    cs[CS_MODE] = _PROBING
    cs[CS_UPWARD] = 1.0 if upward else 0.0
    cs[CS_LO], cs[CS_G_LO], cs[CS_G_END] = 0.0, g0, g1
    cs[CS_TRIES] = 0.0
    cs[CS_RESULT] = -1.0
    if interior:
        cs[CS_Q] = 1.0
        return 0.25
    cs[CS_Q] = 4.0
    return _probe(cs, g1)


@kernel(inline="always")
def crossing_feed(cs, g):
    """Give the search the gap g at the point it asked for; returns the next point, or -1."""
    if cs[CS_MODE] == _PROBING:
        return _probe(cs, g)
    if g == 0.0:
        cs[CS_RESULT] = cs[CS_M]
        return -1.0
    a, b, ga, gb, side = illinois_update(
        cs[CS_A], cs[CS_B], cs[CS_GA], cs[CS_GB], cs[CS_M], g, int(cs[CS_SIDE])
    )
    cs[CS_A], cs[CS_B], cs[CS_GA], cs[CS_GB], cs[CS_SIDE] = a, b, ga, gb, side
    return _bracketed(cs)


@kernel(inline="always")
def crossing_result(cs):
    return cs[CS_RESULT]
