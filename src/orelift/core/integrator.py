"""Compiled driver: adaptive Dormand-Prince 5(4) through free flight and wall contacts.

Free flight integrates the contact-free equations; the start of contact (overlap = 0, or
overlap = -eps d in the paper's mode) is located on the dense output by Illinois root finding, the
step is cut there, and the contact phase steps at most t_c / N (t_c the Hertz contact time at the
measured impact speed) or at the paper's fixed step. The contact ends at the located zero of the
overlap. Nothing here runs in the Python interpreter.
"""

import math

import numba
import numpy as np

from orelift._jit import kernel
from orelift.core import contact_record as cr
from orelift.core import status
from orelift.core.borrowed import borrowed
from orelift.core.contact_record import in_impact, record_close, record_open, record_step
from orelift.core.dispersion import N_WALK, walk_on, walk_start
from orelift.core.dopri import N_STAGES, C, dense, dense_rows, stage_state
from orelift.core.geometry import wall
from orelift.core.impact_step import FLUID_EVERY, impact_step, in_verlet_phase
from orelift.core.params import (
    N_STATE,
    N_TERMS,
    S_FLUCTUATION,
    S_HISTORY,
    S_SPIN,
    T_CONTACT,
    T_HISTORY,
    own_params,
)
from orelift.core.rhs import force_terms, overlap, slip_and_rate
from orelift.core.stepper import (
    MAX_ERROR,
    N_CS,
    NAN_RETRIES,
    all_finite,
    controller_start,
    crossing_feed,
    crossing_result,
    crossing_start,
    error_estimate,
    error_norm,
    grown_step,
    impulse_stage,
    impulse_start,
    rejected_step,
    screened_error,
)
from orelift.physics.contact import hertz_contact_time
from orelift.physics.history import HS_G, HS_W, HS_W0, N_HS, commit
from orelift.physics.restitution import damping_for, wet_restitution

# the wall contact record: the shared fields (``orelift.core.contact_record``), then the wall's own
WALL_RECORD = np.dtype(
    cr.RECORD_FIELDS
    + [
        ("y_start", np.float64, (6,)),  # position and velocity at contact start
        ("y_end", np.float64, (6,)),  # at contact end
        ("restitution", np.float64),  # the restitution the dashpot was set for (wet model: per impact)
        ("dashpot", np.float64),  # the dashpot constant C_n used through this contact
        ("w_start", np.float64, (3,)),  # angular velocity at contact start (NaN without rotation)
        ("w_end", np.float64, (3,)),  # at contact end
    ]
)

# the rows of a stepper's working array ``work``: the state, the trial state, the stage state (then
# the error estimate), a dense-output buffer, a scratch derivative, the contact load of the step
# (``_dopri_step``), and the state and first stage at the start of a step that ran past its
# stop (``advance`` with st.overrun: the pending step that ``rewind`` cuts back)
W_STATE, W_TRIAL, W_STAGE, W_DENSE, W_SCRATCH, W_LOAD, W_PEND_Y, W_PEND_K0 = range(8)
N_WORK = 8

# counters returned alongside the status
(C_STEPS, C_REJECTED, C_RHS, C_CONTACT_STEPS) = range(4)
N_COUNTERS = 4


@kernel
def _dopri_step(t, y, h, k, p, o, motion, in_contact, terms, ystage, ynew, hist, hs, load, hold):
    """One DP5(4) step from (t, y) with k[0] = f(t, y) given; fills k[1:7] and ynew, returns the
    unscaled error estimate in ystage. In contact, ``load`` (the contact force at the step start
    in [0:3]) receives the contact force at its end in [3:6] and its impulse over the step in
    [6:9], by the quadrature that gives ynew, so that the impulse is the velocity change the
    contact force made. With ``hold`` (in contact only) stages 1-5 keep the fluid forces of
    ``terms`` as evaluated at the step start, and stage 6 evaluates them afresh at its end."""
    n = y.shape[0]
    if in_contact:
        impulse_start(load, h)
    else:
        load[6:9] = 0.0
    for s in range(1, 7):
        stage_state(y, k, h, s, ystage)  # the state index innermost: 5 % of the collision benchmark
        if s == 6:
            for i in range(n):
                ynew[i] = ystage[i]
        force_terms(
            t + C[s] * h,
            ystage,
            p,
            o,
            motion,
            in_contact,
            terms,
            k[s],
            hist,
            hs,
            not (hold and in_contact and s < 6),
        )
        if in_contact:
            impulse_stage(load, s, h, terms[T_CONTACT, 0], terms[T_CONTACT, 1], terms[T_CONTACT, 2])
    error_estimate(k, h, ystage)


@kernel(inline="always")
def sample_rest(p, o, n, out):
    """The fields of an output sample besides the state of n components: the history force and
    the angular velocity zero (when they are off), the fluid fluctuation seen (zero without
    dispersion)."""
    out[S_HISTORY : S_HISTORY + 3] = 0.0
    if n == N_STATE:
        out[S_SPIN : S_SPIN + 3] = 0.0
    out[S_FLUCTUATION], out[S_FLUCTUATION + 1], out[S_FLUCTUATION + 2] = 0.0, 0.0, 0.0
    if o.dispersion:
        out[S_FLUCTUATION], out[S_FLUCTUATION + 1], out[S_FLUCTUATION + 2] = p.ut_x, p.ut_y, p.ut_z


@kernel
def sample(t, y, p, o, motion, in_contact, terms, dydt, hist, hs, out):
    """An output sample: the translational state, the history force at that time (zero when it
    is off), the angular velocity (zero without rotation) and the fluid fluctuation seen (zero
    without dispersion): ``orelift.core.params.N_SAMPLE``."""
    out[:N_STATE] = y[:N_STATE]
    out[S_SPIN : S_SPIN + y.shape[0] - N_STATE] = y[N_STATE:]
    sample_rest(p, o, y.shape[0], out)
    if o.history:
        force_terms(t, y, p, o, motion, in_contact, terms, dydt, hist, hs)
        out[S_HISTORY : S_HISTORY + 3] = terms[T_HISTORY]


@kernel
def _gap(t, y, p, o, motion, offset):
    return overlap(t, y, p, o, motion) + offset


@kernel
def _first_crossing(t, h, y, k, d0, d1, p, o, motion, offset, upward, interior, buf, cs):
    """Smallest theta in (0, 1] where overlap + offset changes sign in the given direction
    (``orelift.core.stepper.crossing_start``; overlaps d0, d1 at the step's ends); -1 when none."""
    theta = crossing_start(cs, d0 + offset, d1 + offset, upward, interior)
    while theta >= 0.0:
        dense(y, k, h, theta, buf)
        theta = crossing_feed(cs, _gap(t + theta * h, buf, p, o, motion, offset))
    th = crossing_result(cs)
    return th, th >= 0.0


@kernel
def wall_speed(t, y, p, o, motion):
    """The particle's speed relative to the wall."""
    _, _, _, _, vwx, vwy, vwz = wall(t, y, p, o, motion)
    return math.sqrt((y[3] - vwx) ** 2 + (y[4] - vwy) ** 2 + (y[5] - vwz) ** 2)


@kernel(inline="always")
def may_touch(g0, g1, h, speed0, speed1):
    """False when a contact cannot start inside a step of h: both end gaps g0, g1 (< 0 outside)
    exceed twice the distance covered at the larger end-point speed (in contact steps are short,
    so only free-flight steps use the interior checks this allows to skip)."""
    return max(g0, g1) > -2.0 * h * max(speed0, speed1)


@kernel
def _normal_tangential(t, y, p, o, motion):
    """Normal and tangential speed of the particle relative to the wall; normal > 0 towards the
    wall."""
    _, nx, ny, nz, vwx, vwy, vwz = wall(t, y, p, o, motion)
    ux, uy, uz = y[3] - vwx, y[4] - vwy, y[5] - vwz
    vn = -(ux * nx + uy * ny + uz * nz)
    tx, ty, tz = ux + vn * nx, uy + vn * ny, uz + vn * nz
    return vn, math.sqrt(tx * tx + ty * ty + tz * tz)


@kernel
def hertz_step(p, o, speed):
    """Contact step t_c / N from the Hertz contact time at normal impact speed ``speed``."""
    vol = math.pi * p.dp**3 / 6.0
    mass = (p.rho_p + (0.5 * p.rho_f if o.added_mass else 0.0)) * vol
    tc = hertz_contact_time(mass, 0.5 * p.dp, p.e_eq, max(speed, 1e-9))
    return tc, tc / o.contact_steps


@kernel
def open_record(ev, ts, ys, p, o, motion):
    """Start the contact record ``ev`` at time ts, state ys; with a wet model set the dashpot
    constant p.cn for this impact's restitution (``orelift.physics.restitution.wet_restitution``
    at St = rho_p d v/(9 mu_f)). Returns the contact step t_c/N. Shared by both backends."""
    vn, vt = _normal_tangential(ts, ys, p, o, motion)
    tc, h_contact = hertz_step(p, o, vn)
    record_open(ev, ts, vn, vt, tc)
    ev.restitution = p.e_dry
    if o.wet:
        st = p.rho_p * p.dp * max(vn, 1e-12) / (9.0 * p.mu_f)
        ev.restitution = wet_restitution(o.wet, p.e_dry, st, p.st_crit)
        p.cn = damping_for(ev.restitution, o.clipped == 1)
    ev.dashpot = p.cn
    ev.y_start[:] = ys[:6]
    if ys.shape[0] > N_STATE:
        ev.w_start[:] = ys[N_STATE : N_STATE + 3]
    return h_contact


@kernel
def close_record(ev, te, ye, p, o, motion):
    """End the contact record ``ev`` at time te, state ye."""
    vn, vt = _normal_tangential(te, ye, p, o, motion)
    record_close(ev, te, vn, vt)
    ev.y_end[:] = ye[:6]
    if ye.shape[0] > N_STATE:
        ev.w_end[:] = ye[N_STATE : N_STATE + 3]


# The stepper's record ``st``: its scalar state between calls of ``advance`` (one per particle)
STEPPER = np.dtype(
    [
        ("t", np.float64),  # the time reached
        ("h", np.float64),  # the step the controller proposes next
        ("h_contact", np.float64),  # the contact step t_c / N of the current impact
        ("in_phase", np.int64),  # 1 while stepping finely near or in a wall contact
        ("touching", np.int64),  # 1 while the overlap is > 0 (a wall contact record is open)
        ("n_ev", np.int64),  # wall contact records written
        ("i_out", np.int64),  # the next output sample
        ("d_cur", np.float64),  # the overlap at t
        ("fluid_at_t", np.int64),  # 1 when the held fluid forces are those at t
        ("code", np.int64),  # the status (``orelift.core.status``)
        ("soft", np.float64),  # how far t_stop may move to end a step there (the walk's intervals); 0: not
        ("overrun", np.float64),  # the latest end of a free-flight step run past t_stop; 0: none may
        ("pend_t0", np.float64),  # the start of the last step, where it ran past its stop
        ("pend_h", np.float64),  # its length; 0: the last step ended at the stop (nothing pending)
    ]
)
STEPPER_TYPE = numba.from_dtype(STEPPER)


@kernel(inline="always")
def store(st, t, h, h_contact, in_phase, touching, n_ev, i_out, d_cur, fluid_at_t, code):
    """The stepper's scalar state into its record ``st`` (``STEPPER``): by ``advance`` and ``start``, and
    by a group that hands a particle back (``orelift.swarm.cluster``)."""
    st.t = t
    st.h = h
    st.h_contact = h_contact
    st.in_phase = in_phase
    st.touching = touching
    st.n_ev = n_ev
    st.i_out = i_out
    st.d_cur = d_cur
    st.fluid_at_t = fluid_at_t
    st.code = code


@kernel(inline="always")
def interval_slack(t, t_next, t_end):
    """How far the walk's interval [t, t_next] may end early or late to end at a step's end
    (``advance``'s st.soft): a quarter of it, never past t_end. The walk's draws hold for the
    interval drawn; the one realised differs from it by e, zero-mean within half a step, which
    changes the long-time dispersion by Var(e)/dt^2 (docs/dispersion.md)."""
    if t_next >= t_end:
        return 0.0
    return min(0.25 * (t_next - t), t_end - t_next)


@kernel
def integrate(y0, t_end, p, o, motion, t_out, samples, events, counters, hist, y_final):
    """Integrate from t = 0 to t_end; dense-output samples (state and history force) at ``t_out``
    into ``samples``, contact records into ``events``, the last state (where a failure stopped
    the run) into ``y_final``. ``hist`` is the history-force mode table (empty without it).
    Returns (status code, number of events, final time).

    The working arrays are allocated here and held through the run, so that ``advance`` works
    on views of them without reference counts (``orelift.core.borrowed``)."""
    n = y0.shape[0]  # N_STATE, or N_STATE_SPIN with rotation
    # copies: the wet model resets the dashpot (own[0].cn), the history modes advance; the
    # records are used as own[0] and stepper[0], so that the arrays holding them live through
    # the run (a record read from an array does not keep it)
    own, hist = own_params(p), hist.copy()
    work, k, terms, hs, stepper = (
        np.zeros((N_WORK, n)),
        np.zeros((N_STAGES, n)),
        np.zeros((N_TERMS, 3)),
        np.zeros(N_HS),
        np.zeros(1, dtype=STEPPER_TYPE),
    )
    for c in range(counters.shape[0]):
        counters[c] = 0
    walk = np.zeros(N_WALK)  # the random walk of the fluid seen, held over intervals
    t_next = t_end
    if o.dispersion:
        walk_start(walk, 0, o)
        t_next = walk_on(0.0, y0, own[0], o, motion, walk)
    start(y0, own[0], o, motion, t_out, samples, events, counters, hist, work, k, terms, hs, stepper[0])
    if o.dispersion:
        stepper[0].soft = interval_slack(0.0, t_next, t_end)
    while True:  # one call of advance without the walk
        advance(
            min(t_next, t_end),
            own[0],
            o,
            motion,
            t_out,
            samples,
            events,
            counters,
            hist,
            work,
            k,
            terms,
            hs,
            stepper[0],
        )
        t = stepper[0].t
        if t >= t_end or stepper[0].code != status.OK:
            break
        t_next = walk_on(t, work[W_STATE], own[0], o, motion, walk)
        stepper[0].soft = interval_slack(t, t_next, t_end)
        first_stage(t, own[0], o, motion, hist, work, k, terms, hs, stepper[0])
        counters[C_RHS] += 1
    code = stepper[0].code
    failed_in_trial = code == status.NON_FINITE or code == status.WALL_PENETRATION
    y_final[:] = work[W_TRIAL] if failed_in_trial else work[W_STATE]
    return code, stepper[0].n_ev, stepper[0].t


@kernel
def start(y0, p, o, motion, t_out, samples, events, counters, hist, work, k, terms, hs, st):
    """The stepper's state ``st`` and working arrays at t = 0 from the state ``y0`` (``work``:
    rows ``W_*``)."""
    y, buf2, load = work[W_STATE], work[W_SCRATCH], work[W_LOAD]
    y[:] = y0
    t = 0.0
    in_phase = touching = False  # fine stepping near / in contact; overlap > 0 (an open record)
    n_ev = 0
    h_contact = o.h_free
    d_cur = overlap(t, y, p, o, motion)
    if o.contact == 1 and d_cur + o.contact_margin * p.dp >= 0.0:  # released on (or in) the wall
        in_phase = True
        if d_cur >= 0.0 and events.shape[0] > 0:
            h_contact = open_record(events[0], t, y, p, o, motion)
            touching = True
            n_ev = 1
    w0, _ = slip_and_rate(t, y, k[0], p, o, motion)
    if o.impulsive:
        hs[HS_W0 : HS_W0 + 3] = w0  # impulsive initial-slip term (docs/model.md §2.2)
    hs[HS_W : HS_W + 3] = w0
    force_terms(t, y, p, o, motion, in_phase, terms, k[0], hist, hs)
    counters[C_RHS] += 1
    load[0:3] = terms[T_CONTACT]
    _, g0 = slip_and_rate(t, y, k[0], p, o, motion)
    hs[HS_G : HS_G + 3] = g0
    i_out = 0
    while i_out < t_out.shape[0] and t_out[i_out] <= t:
        sample(t, y, p, o, motion, in_phase, terms, buf2, hist, hs, samples[i_out])
        i_out += 1
    # the fluid rows of ``terms`` are those at (t, y)
    store(
        st,
        t,
        min(o.h_free, 1e-3 * (1.0 / p.freq)),
        h_contact,
        in_phase,
        touching,
        n_ev,
        i_out,
        d_cur,
        True,
        status.OK,
    )


@kernel
def first_stage(t, p, o, motion, hist, work, k, terms, hs, st):
    """The first stage k[0] = f(t, y), the fluid rows of ``terms`` and the step's contact load
    afresh at the stepper's state (with the wall contact it is in), after ``p`` changed between
    calls of ``advance`` or a group handed the particle back."""
    force_terms(t, work[W_STATE], p, o, motion, st.in_phase != 0, terms, k[0], hist, hs)
    work[W_LOAD, 0:3] = terms[T_CONTACT]
    st.fluid_at_t = 1


@kernel(inline="always")
def _step_length(h, t, t_stop, soft, overrun, o, step_fixed, in_phase, impact, touching, h_contact):
    """The trial step from t: the paper's fixed contact step, t_c/N in an impact or while
    approaching the wall, else the error-controlled h (at most the free-flight limit); cut to
    end at t_stop, or with ``soft`` (st.soft) a little early or a whole step late rather than on
    a sliver, or in free flight with ``overrun`` (st.overrun) not cut, up to that time. Returns
    (h, the step before the cut, whether to stop at t instead)."""
    if step_fixed:
        h = o.h_contact_fixed
    elif in_phase and (impact or not touching):
        h = min(h, h_contact)
    else:
        h = min(h, o.h_free)
    if overrun > 0.0 and not in_phase:
        return min(h, overrun - t), 0.0, False  # nothing cut: the controller's next step stands
    h_uncut = h
    early = t_stop - t
    if h > early:
        late = h - early
        if soft > 0.0 and not in_phase and early < 0.5 * h and early <= soft:
            return h, h_uncut, True
        if soft == 0.0 or in_phase or late > soft:
            h = early
    return h, h_uncut, False


@kernel(inline="always")
def _wall_crossings(t, h, y, ynew, k, d_cur, d_new, p, o, motion, in_phase, touching, buf, cs):
    """Where on the dense output of an accepted step from (t, y) to ynew the wall contact
    changes: the step's cut (theta), whether the contact phase starts (``enter``) or ends
    (``leave``) there, and where the overlap turns positive (``start_at``) or back to zero
    (``end_at``), -1 where it does not. In the paper's mode (margin eps d) the phase starts and
    ends at the margin, the record at the wall itself. Returns (theta_cut, enter, leave,
    start_at, end_at)."""
    margin = o.contact_margin * p.dp  # 0 in adaptive mode: the phase starts at the contact itself
    theta_cut, enter, leave, start_at, end_at = 1.0, False, False, -1.0, -1.0
    if o.contact == 1 and not in_phase:
        interior = may_touch(
            d_cur + margin,
            d_new + margin,
            h,
            wall_speed(t, y, p, o, motion),
            wall_speed(t + h, ynew, p, o, motion),
        )
        th, hit = _first_crossing(t, h, y, k, d_cur, d_new, p, o, motion, margin, True, interior, buf, cs)
        if hit:
            theta_cut = th
            enter = True
            if margin == 0.0:
                start_at = th
    elif in_phase:
        if touching:
            th, hit = _first_crossing(t, h, y, k, d_cur, d_new, p, o, motion, 0.0, False, False, buf, cs)
            if hit:
                end_at = th
                if margin == 0.0:
                    theta_cut = th
                    leave = True
        else:
            th, hit = _first_crossing(t, h, y, k, d_cur, d_new, p, o, motion, 0.0, True, False, buf, cs)
            if hit:
                start_at = th
        if margin > 0.0 and not leave:
            th, hit = _first_crossing(t, h, y, k, d_cur, d_new, p, o, motion, margin, False, False, buf, cs)
            if hit and (end_at >= 0.0 or not touching) and th >= max(end_at, start_at):
                theta_cut = th
                leave = True
    return theta_cut, enter, leave, start_at, end_at


@kernel(inline="always")
def _sample_step(
    t, h, t_new, i_out, y, k, p, o, motion, in_phase, terms, hist, hs, t_out, samples, buf, buf2
):
    """The samples at the output times in (t, t_new] of the accepted step of h from (t, y), on its
    dense output: with the history force one by one (``sample`` evaluates it at each), else all
    the step's at once (``dense_rows``). Returns the next output's index and whether a sample
    evaluated the fluid forces (``terms`` is then no longer the step end's)."""
    i0 = i_out
    i_out = outputs_until(t_out, i_out, t_new)
    if o.history:
        for i in range(i0, i_out):
            dense(y, k, h, (t_out[i] - t) / h, buf)
            sample(t_out[i], buf, p, o, motion, in_phase, terms, buf2, hist, hs, samples[i])
        return i_out, i_out > i0
    sample_rows(y, k, h, t, t_out[i0:i_out], p, o, samples[i0:i_out])
    return i_out, False


@kernel(inline="always")
def outputs_until(t_out, i_out, t_new):
    """The index of the first output time after t_new, from ``i_out`` on (the outputs of a step
    ending at t_new are t_out[i_out:] up to it). Shared with a group's members."""
    while i_out < t_out.shape[0] and t_out[i_out] <= t_new:
        i_out += 1
    return i_out


@kernel(inline="always")
def sample_rows(y, k, h, t, times, p, o, rows):
    """The samples without the history force at ``times`` inside the step of h from (t, y) with
    stages k, into ``rows``: the state from one set of dense-output coefficients (``dense_rows``),
    then ``sample_rest``. Shared with a group's members (``orelift.swarm.cluster``)."""
    n = y.shape[0]
    dense_rows(y, k, h, t, times, 0, N_STATE, rows, 0)
    dense_rows(y, k, h, t, times, N_STATE, n, rows, S_SPIN)
    for r in range(rows.shape[0]):
        sample_rest(p, o, n, rows[r])


@kernel(inline="always")
def _next_stage(
    t,
    y,
    h,
    err,
    rejected,
    p,
    o,
    motion,
    in_phase,
    changed,
    step_fixed,
    h_contact,
    terms,
    k,
    hist,
    hs,
    load,
    counters,
):
    """Ready the step after an accepted one that ended at (t, y): where the contact phase
    started or ended (``changed``), the tangential spring reset, the first stage and contact
    load afresh, and the step that starts the phase; else the last stage as the first (first
    same as last) and the grown step. The history is committed (on accepted steps only).
    Returns the next h."""
    if changed:
        y[6:9] = 0.0  # tangential displacement is reset at contact start and end
        if in_phase and o.contact_margin > 0.0:
            h = o.h_contact_fixed
        elif in_phase:
            h = h_contact
        force_terms(t, y, p, o, motion, in_phase, terms, k[0], hist, hs)
        counters[C_RHS] += 1
        load[0:3] = terms[T_CONTACT]
    else:
        for i in range(y.shape[0]):
            k[0, i] = k[6, i]
        load[0:3] = load[3:6]
        if not step_fixed:
            h = grown_step(h, err, rejected)
    if o.history:
        w_new, g_new = slip_and_rate(t, y, k[0], p, o, motion)
        commit(hist, hs, t, w_new, g_new, p.re_per_slip, p.ma_unit)
    return h


@kernel
def advance(t_stop, p, o, motion, t_out, samples, events, counters, hist, work, k, terms, hs, st):
    """Step from the stepper's state ``st`` (``start``) until t = t_stop, the last step
    cut to end there (a step cut so keeps the length it had for the next call); stops early at a
    failure (``st.code``). ``p`` and ``hist`` are the stepper's own copies (the wet contact
    model resets the dashpot constant at each impact, the history modes advance with every
    accepted step)."""
    motion, t_out = borrowed(motion), borrowed(t_out)  # the records p, o are not counted
    samples, events, counters, hist = borrowed(samples), borrowed(events), borrowed(counters), borrowed(hist)
    k, terms, hs, work = borrowed(k), borrowed(terms), borrowed(hs), borrowed(work)
    y, ynew, ystage, buf, buf2, load = (
        work[W_STATE], work[W_TRIAL], work[W_STAGE], work[W_DENSE], work[W_SCRATCH], work[W_LOAD]
    )  # fmt: skip
    cs = np.empty(N_CS)  # the crossing search's state (``orelift.core.stepper``)
    fixed = o.fixed_contact_step == 1
    hold = o.hold_fluid == 1  # fluid forces held through the stages of a contact step
    verlet = o.impact_verlet == 1  # impacts by the multirate step (``orelift.core.impact_step``)
    after_verlet = False  # the last step was one: k[0] is its end's derivative at the predicted state

    t, h, h_contact, soft, overrun = st.t, st.h, st.h_contact, st.soft, st.overrun
    in_phase, touching = st.in_phase != 0, st.touching != 0
    n_ev, i_out, d_cur = st.n_ev, st.i_out, st.d_cur
    fluid_at_t = st.fluid_at_t != 0
    code = st.code
    rejected, h_rejected, err_rejected, nan_trials, h_uncut = controller_start(h)

    while t < t_stop and code == status.OK:
        if counters[C_STEPS] >= o.max_steps:
            code = status.MAX_STEPS
            break
        step_fixed = fixed and in_phase
        impact = touching and in_impact(events[n_ev - 1], t)
        h, h_uncut, stop = _step_length(
            h, t, t_stop, soft, overrun, o, step_fixed, in_phase, impact, touching, h_contact
        )
        if stop:
            break
        by_verlet = verlet and impact and not step_fixed and in_verlet_phase(events[n_ev - 1], d_cur)
        if by_verlet:
            fresh = int(events[n_ev - 1].steps) % FLUID_EVERY == 0
            impact_step(t, y, h, k, p, o, motion, terms, ynew, hist, hs, load, fresh)
            counters[C_RHS] += 1
            err = 0.0
        else:
            if after_verlet:  # the first stage exactly at (t, y) again, for the error control
                force_terms(t, y, p, o, motion, in_phase, terms, k[0], hist, hs)
                load[0:3] = terms[T_CONTACT]
                counters[C_RHS] += 1
                after_verlet = False
            elif hold and in_phase and not fluid_at_t:
                force_terms(t, y, p, o, motion, in_phase, terms, buf2, hist, hs)
                counters[C_RHS] += 1
            _dopri_step(t, y, h, k, p, o, motion, in_phase, terms, ystage, ynew, hist, hs, load, hold)
            counters[C_RHS] += 6
            err = error_norm(ystage, y, ynew, 0, y.shape[0], o.rtol, o.atol, touching and not impact)
        fluid_at_t = False  # the step's last evaluation left them at t + h
        err, nan_trials, failed = screened_error(err, ynew, nan_trials, 0 if step_fixed else NAN_RETRIES)
        if failed:
            code = status.NON_FINITE
            break
        if not step_fixed and not err <= MAX_ERROR:
            h, h_rejected, err_rejected = rejected_step(h, err, rejected, h_rejected, err_rejected)
            counters[C_REJECTED] += 1
            rejected = True
            if t + h == t:  # the step no longer moves time: round-off
                code = status.STEP_SIZE_UNDERFLOW
                break
            continue
        if not all_finite(ynew):
            code = status.NON_FINITE
            break

        d_new = overlap(t + h, ynew, p, o, motion)
        theta_cut, enter, leave, start_at, end_at = _wall_crossings(
            t, h, y, ynew, k, d_cur, d_new, p, o, motion, in_phase, touching, buf, cs
        )
        past = overrun > 0.0 and t + h > t_stop  # a free-flight step run past the stop
        at_stop = past and enter and t + theta_cut * h > t_stop  # its contact lies beyond: cut at the stop
        if at_stop:
            theta_cut, enter, start_at = (t_stop - t) / h, False, -1.0
        if start_at >= 0.0 and n_ev < events.shape[0]:
            dense(y, k, h, start_at, buf)
            h_contact = open_record(events[n_ev], t + start_at * h, buf, p, o, motion)
            touching = True
            n_ev += 1
        elif start_at >= 0.0:
            code = status.EVENT_OVERFLOW
            break
        t_new = t_stop if at_stop else t + theta_cut * h
        i_out, sampled_fluid = _sample_step(
            t, h, t_new, i_out, y, k, p, o, motion, in_phase, terms, hist, hs, t_out, samples, buf, buf2
        )
        if theta_cut < 1.0:
            dense(y, k, h, theta_cut, ynew)
            d_new = overlap(t_new, ynew, p, o, motion)
        if touching and in_phase:
            record_step(events[n_ev - 1], theta_cut * h, d_new, load[6:9], impact or step_fixed)
            if d_new > o.max_overlap * p.dp:
                code = status.WALL_PENETRATION
                t = t_new
                y[:] = ynew
                break
        if end_at >= 0.0 and touching:
            dense(y, k, h, end_at, buf)
            close_record(events[n_ev - 1], t + end_at * h, buf, p, o, motion)
            touching = False

        counters[C_STEPS] += 1
        if in_phase:
            counters[C_CONTACT_STEPS] += 1
        st.pend_h = 0.0
        if past and not at_stop:  # pending: kept for ``rewind``
            work[W_PEND_Y, :] = y
            work[W_PEND_K0, :] = k[0]
            st.pend_t0, st.pend_h = t, h
        y[:] = ynew
        t = t_new
        d_cur = d_new
        if enter or leave:
            in_phase = enter
        changed = enter or leave or at_stop  # at_stop: cut on the dense output, the first stage afresh
        h = _next_stage(t, y, h, err, rejected, p, o, motion, in_phase, changed, step_fixed,
                        h_contact, terms, k, hist, hs, load, counters)  # fmt: skip
        fluid_at_t = changed or not sampled_fluid
        after_verlet = by_verlet and not changed
        rejected = False

    if t >= t_stop and h < h_uncut:  # the cut step: the next call goes on at the length before it
        h = h_uncut
    store(st, t, h, h_contact, in_phase, touching, n_ev, i_out, d_cur, fluid_at_t, code)


@kernel
def pending_state(t, work, k, st, out):
    """The state at t (st.t >= t) into ``out``: the stepper's, or where its last step ran past
    t (``advance`` with st.overrun), that step's dense output at t."""
    if st.pend_h == 0.0 or st.t <= t:
        out[:] = work[W_STATE]
        return
    for i in range(out.shape[0]):  # the step's own first stage in row 0 for a moment
        k[0, i], work[W_PEND_K0, i] = work[W_PEND_K0, i], k[0, i]
    dense(work[W_PEND_Y], k, st.pend_h, (t - st.pend_t0) / st.pend_h, out)
    for i in range(out.shape[0]):
        k[0, i], work[W_PEND_K0, i] = work[W_PEND_K0, i], k[0, i]


@kernel
def rewind(t, p, o, motion, t_out, hist, work, k, terms, hs, st, counters):
    """Cut the stepper's pending step (one that ran past its stop, ``advance`` with st.overrun)
    back at t by its dense output, as the step cut at a contact's start is: the state at t, the
    first stage afresh there, the samples after t to be written again. Nothing else a step in
    free flight changes is left behind it (without the history force, which commits each step)."""
    if st.pend_h == 0.0 or st.t <= t:
        return
    pending_state(t, work, k, st, work[W_TRIAL])
    work[W_STATE, :] = work[W_TRIAL, :]
    st.t, st.pend_h = t, 0.0
    st.d_cur = overlap(t, work[W_STATE], p, o, motion)
    while st.i_out > 0 and t_out[st.i_out - 1] > t:
        st.i_out -= 1
    first_stage(t, p, o, motion, hist, work, k, terms, hs, st)
    counters[C_RHS] += 1
