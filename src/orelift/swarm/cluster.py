"""A group of particles that may touch within a macro step, integrated together: one
Dormand-Prince 5(4) step for all members, its error the largest of the members' norms, every
member's wall contact and the pairs' contacts (``orelift.swarm.pair``) in the right-hand side,
each contact's start and end located on the dense output, and the step held at t_c/N through
the first Hertz times of every impact; the group falls apart as it goes into the parts that
cannot reach each other, each on its own steps (docs/model.md §7.1).
"""

import math
from typing import NamedTuple

import numba
import numpy as np

from orelift._jit import kernel
from orelift.core import contact_record as cr
from orelift.core import impact_step, params, status, stepper
from orelift.core.borrowed import borrowed
from orelift.core.contact_record import in_impact, record_close, record_open, record_step
from orelift.core.dopri import N_STAGES, C, dense, stage_state
from orelift.core.geometry import axis
from orelift.core.integrator import (
    C_CONTACT_STEPS,
    C_REJECTED,
    C_RHS,
    C_STEPS,
    W_LOAD,
    W_STATE,
    advance,
    close_record,
    first_stage,
    may_touch,
    open_record,
    outputs_until,
    rewind,
    sample,
    sample_rows,
    store,
    wall_speed,
)
from orelift.core.rhs import force_terms, overlap, slip_and_rate
from orelift.physics.contact import hertz_contact_time
from orelift.physics.history import commit
from orelift.physics.rotation import SPHERE_INERTIA
from orelift.swarm.neighbours import image_dz
from orelift.swarm.pair import PM_CN, PM_CT, PM_E_EQ, PM_MU, pair_contact, pair_stiffness

# the pair contact record: the shared fields (``orelift.core.contact_record``; the impulse is the
# one on the first particle), then the pair's own
PAIR_RECORD = np.dtype(
    cr.RECORD_FIELDS
    + [
        ("particle_i", np.float64),  # the lower-numbered particle
        ("particle_j", np.float64),  # its partner
        ("elevation", np.float64),  # elevation of the contact point at the contact's start
        ("axis_distance", np.float64),  # its distance from the riser axis
        ("spring", np.float64, (3,)),  # the accumulated tangential displacement (kept for the contact's life)
    ]
)
PAIR_RECORD_TYPE = numba.from_dtype(PAIR_RECORD)

# accepted steps of a group between two looks for the parts it falls into
SPLIT_EVERY = 8
# the parts that cannot meet within this many Hertz times from an impact's start wait it
# out apart, each on its own steps, not at t_c/N in the group
PARK_HERTZ_TIMES = 1.5


@kernel
def accelerated_mass(p, o):
    """Mass that the pair force accelerates (with added mass: (rho_p + rho_f/2) V, eq. 2)."""
    vol = math.pi / 6.0 * p.dp**3
    return (p.rho_p + (0.5 * p.rho_f if o.added_mass else 0.0)) * vol


@kernel
def solid_mass(p):
    """The sphere's own mass rho_p V (its rotation carries no added mass)."""
    return p.rho_p * math.pi / 6.0 * p.dp**3


@kernel
def pair_geometry(ya, yb, ra, rb, length):
    """(gap, n_x, n_y, n_z, closing normal speed, tangential speed) of a pair, n from b towards a,
    z to the nearest image; the closing speed > 0 when the surfaces approach."""
    dx, dy = ya[0] - yb[0], ya[1] - yb[1]
    dz = image_dz(ya[2] - yb[2], length)
    dist = math.sqrt(dx * dx + dy * dy + dz * dz)
    nx, ny, nz = dx / dist, dy / dist, dz / dist
    ux, uy, uz = ya[3] - yb[3], ya[4] - yb[4], ya[5] - yb[5]
    vn = -(ux * nx + uy * ny + uz * nz)
    tx, ty, tz = ux + vn * nx, uy + vn * ny, uz + vn * nz
    return dist - ra - rb, nx, ny, nz, vn, math.sqrt(tx * tx + ty * ty + tz * tz)


@kernel
def _rhs(
    t,
    yy,
    dy,
    members,
    pairs,
    radii,
    p_all,
    o,
    motion,
    terms,
    wall_open,
    pair_rec,
    material,
    length,
    clipped,
    masses,
    hist,
    hs,
    fresh,
    pair_force,
):
    """Derivative of the cluster's stacked state: each member's equation of motion with its wall
    contact while that is open (``orelift.core.rhs.force_terms``; with ``fresh`` False the fluid
    forces held from the last fresh call), plus the forces of the open pair contacts (Newton's
    third law; the force on the first particle into ``pair_force``) and the rates of their
    tangential springs; with spin (a member's state 12 wide) also the torques of the pair
    contacts."""
    n_m = members.shape[0]
    ns = (yy.shape[0] - 3 * pairs.shape[0]) // n_m
    for m in range(n_m):
        i = members[m]
        force_terms(
            t,
            yy[m * ns : (m + 1) * ns],
            p_all[i],
            o,
            motion,
            wall_open[m] != 0,
            terms[m],
            dy[m * ns : (m + 1) * ns],
            hist[i],
            hs[i],
            fresh,
        )
    base = n_m * ns
    for q in range(pairs.shape[0]):
        for c in range(3):
            dy[base + 3 * q + c] = 0.0
            pair_force[q, c] = 0.0
        if pair_rec[q] < 0:
            continue
        a, b = pairs[q, 0], pairs[q, 1]
        ya = yy[a * ns : (a + 1) * ns]
        yb = yy[b * ns : (b + 1) * ns]
        ra, rb = radii[members[a]], radii[members[b]]
        xb = (yb[0], yb[1], ya[2] - image_dz(ya[2] - yb[2], length))  # b's nearest image in z
        kn, kt0, meq, _ = pair_stiffness(ra, rb, masses[a], masses[b], material)
        wa = wb = (0.0, 0.0, 0.0)
        if ns > params.N_STATE:
            wa, wb = (ya[9], ya[10], ya[11]), (yb[9], yb[10], yb[11])
        out = pair_contact(
            ya[0:3],
            ya[3:6],
            wa,
            ra,
            xb,
            yb[3:6],
            wb,
            rb,
            yy[base + 3 * q : base + 3 * q + 3],
            kn,
            kt0,
            material[PM_CN],
            material[PM_CT],
            meq,
            material[PM_MU],
            clipped,
        )
        for c in range(3):
            pair_force[q, c] = out[c]
            dy[a * ns + 3 + c] += out[c] / masses[a]
            dy[b * ns + 3 + c] -= out[c] / masses[b]
            dy[base + 3 * q + c] = out[9 + c]
        if ns > params.N_STATE:  # the torques on the two spheres (moments of inertia of the solid spheres)
            inv_a = 1.0 / (SPHERE_INERTIA * solid_mass(p_all[members[a]]) * (2.0 * ra) ** 2)
            inv_b = 1.0 / (SPHERE_INERTIA * solid_mass(p_all[members[b]]) * (2.0 * rb) ** 2)
            for c in range(3):
                dy[a * ns + 9 + c] += out[3 + c] * inv_a
                dy[b * ns + 9 + c] += out[6 + c] * inv_b


@kernel(inline="always")
def _inside(kind, idx, t, h, yy, k, theta, grp, buf_a, buf_b):
    """How far inside its contact an event is at theta on the step's dense output: the wall
    overlap of member ``idx`` (kind 0) or the pair overlap (minus the surface gap) of pair ``idx``."""
    ns = buf_a.shape[0]
    if kind == 0:
        lo = idx * ns
        dense(yy[lo : lo + ns], k[:, lo : lo + ns], h, theta, buf_a)
        return overlap(t + theta * h, buf_a, grp.p_all[grp.members[idx]], grp.o[0], grp.motion)
    a, b = grp.pairs[idx, 0], grp.pairs[idx, 1]
    dense(yy[a * ns : (a + 1) * ns], k[:, a * ns : (a + 1) * ns], h, theta, buf_a)
    dense(yy[b * ns : (b + 1) * ns], k[:, b * ns : (b + 1) * ns], h, theta, buf_b)
    return -pair_geometry(buf_a, buf_b, grp.radii[grp.members[a]], grp.radii[grp.members[b]], grp.length)[0]


@kernel(inline="always")
def _crossing(kind, idx, entering, interior, g0, g1, t, h, yy, k, grp, g):
    """Where in the step the event enters (``entering``) or leaves its contact
    (``orelift.core.stepper.crossing_start``); -1 when it does not. ``g`` is the group's workspace."""
    cs, buf_a, buf_b = g.cs, g.buf_a, g.buf_b
    theta = stepper.crossing_start(cs, g0, g1, entering, interior)
    while theta >= 0.0:
        theta = stepper.crossing_feed(
            cs,
            _inside(kind, idx, t, h, yy, k, theta, grp, buf_a, buf_b),
        )
    return stepper.crossing_result(cs)


@kernel
def _pair_speed(ya, yb):
    return math.sqrt((ya[3] - yb[3]) ** 2 + (ya[4] - yb[4]) ** 2 + (ya[5] - yb[5]) ** 2)


@kernel
def _open_pair(pair_events, n_pair_events, t, ya, yb, ia, ib, ra, rb, ma, mb, material, length, motion):
    """Start the contact record of particles ia < ib at time t from the two states, in the next
    row of ``pair_events[ia]``. Returns (its row, the pair's Hertz time); row -1 where the
    records are full."""
    r = n_pair_events[ia]
    if r >= pair_events.shape[1]:
        return -1, 0.0
    n_pair_events[ia] = r + 1
    ev = pair_events[ia, r]
    _, nx, ny, nz, vn, vt = pair_geometry(ya, yb, ra, rb, length)
    _, _, meq, r_eq = pair_stiffness(ra, rb, ma, mb, material)
    record_open(ev, t, vn, vt, hertz_contact_time(meq, r_eq, material[PM_E_EQ], max(vn, 1e-9)))
    ev.particle_i, ev.particle_j = ia, ib
    ev.elevation = ya[2] - ra * nz  # the contact point, on a's surface towards b
    xc, yc, _, _, _, _ = axis(t, ev.elevation, motion)
    ev.axis_distance = math.hypot(ya[0] - ra * nx - xc, ya[1] - ra * ny - yc)
    return r, ev.t_hertz


class _Group(NamedTuple):
    """What a group's steps read and write besides their workspace: the members (global indices,
    ascending), their candidate pairs (rows of local indices), every particle's radius and
    parameters, the options and axis motion, the pair material and the section's length, and the
    swarm's per-particle arrays: states, stepper records, counters, wall and pair contact records
    (with their counts and where the open ones begin), history modes and state, samples."""

    members: np.ndarray
    pairs: np.ndarray
    radii: np.ndarray
    p_all: np.ndarray
    o: np.ndarray
    motion: np.ndarray
    material: np.ndarray
    length: float
    work: np.ndarray
    st: np.ndarray
    counters: np.ndarray
    events: np.ndarray
    pair_events: np.ndarray
    n_pair_events: np.ndarray
    open_from: np.ndarray
    hist_hs: tuple
    t_out: np.ndarray
    samples: np.ndarray


class _Workspace(NamedTuple):
    """A group's own arrays through a segment: the stacked state (members' states, then the pairs'
    tangential springs), the trial state, the stage state (then the error estimate), a dense-output
    buffer, the stages; per member its mass, force terms, whether its wall contact is open and its
    wall overlap and speed relative to the wall at t and at the end of the step just taken (-1:
    not known); per pair its open record (-1: none), its overlap at t and at the step's end, its
    contact force and impulse quadrature (``orelift.core.stepper.impulse_start``); where in the
    step just taken each wall and pair contact starts or ends (-1: not); scratch for the crossing
    search and the samples."""

    yy: np.ndarray
    ynew: np.ndarray
    ystage: np.ndarray
    buf: np.ndarray
    k: np.ndarray
    masses: np.ndarray
    terms: np.ndarray
    wall_open: np.ndarray
    wall_in: np.ndarray
    wall_end: np.ndarray
    speed_at_t: np.ndarray
    speed_end: np.ndarray
    pair_rec: np.ndarray
    pair_in: np.ndarray
    pair_end: np.ndarray
    pair_force: np.ndarray
    pair_load: np.ndarray
    wall_th: np.ndarray
    pair_th: np.ndarray
    buf_a: np.ndarray
    buf_b: np.ndarray
    cs: np.ndarray
    sample_terms: np.ndarray
    sample_dy: np.ndarray


@kernel
def _workspace(n_m, n_p, ns):
    n = n_m * ns + 3 * n_p
    return _Workspace(
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.empty(n),
        np.zeros((N_STAGES, n)),
        np.empty(n_m),
        np.zeros((n_m, params.N_TERMS, 3)),
        np.zeros(n_m, dtype=np.int64),
        np.empty(n_m),
        np.empty(n_m),
        -np.ones(n_m),
        -np.ones(n_m),
        -np.ones(n_p, dtype=np.int64),
        np.empty(n_p),
        np.empty(n_p),
        np.zeros((n_p, 3)),
        np.zeros((n_p, 9)),
        -np.ones(n_m),
        -np.ones(n_p),
        np.empty(ns),
        np.empty(ns),
        np.empty(stepper.N_CS),
        np.zeros((params.N_TERMS, 3)),
        np.empty(ns),
    )


@kernel
def _borrowed(w):
    """The workspace as views without reference counts (``orelift.core.borrowed``): passed to
    every helper at every stage, its arrays would otherwise be counted on each pass."""
    return _Workspace(
        borrowed(w.yy),
        borrowed(w.ynew),
        borrowed(w.ystage),
        borrowed(w.buf),
        borrowed(w.k),
        borrowed(w.masses),
        borrowed(w.terms),
        borrowed(w.wall_open),
        borrowed(w.wall_in),
        borrowed(w.wall_end),
        borrowed(w.speed_at_t),
        borrowed(w.speed_end),
        borrowed(w.pair_rec),
        borrowed(w.pair_in),
        borrowed(w.pair_end),
        borrowed(w.pair_force),
        borrowed(w.pair_load),
        borrowed(w.wall_th),
        borrowed(w.pair_th),
        borrowed(w.buf_a),
        borrowed(w.buf_b),
        borrowed(w.cs),
        borrowed(w.sample_terms),
        borrowed(w.sample_dy),
    )


@kernel
def _gather(t0, grp, g):
    """The group's state at t0 from its members' steppers; a pair contact that goes on from the
    last macro step keeps its record and spring, and a pair found overlapping without an open
    record (its onset missed) is opened at t0. Returns (the first step, the status)."""
    n_m, n_p, ns = grp.members.shape[0], grp.pairs.shape[0], grp.work.shape[2]
    yy = g.yy
    h = 1e300
    for m in range(n_m):
        i = grp.members[m]
        yy[m * ns : (m + 1) * ns] = grp.work[i, W_STATE, :ns]
        g.masses[m] = accelerated_mass(grp.p_all[i], grp.o[0])
        g.wall_open[m] = grp.st[i].touching != 0
        g.wall_in[m] = overlap(t0, yy[m * ns : (m + 1) * ns], grp.p_all[i], grp.o[0], grp.motion)
        h = min(h, grp.st[i].h)
    base = n_m * ns
    for q in range(n_p):
        a, b = grp.pairs[q, 0], grp.pairs[q, 1]
        ia, ib = grp.members[a], grp.members[b]
        ya, yb = yy[a * ns : (a + 1) * ns], yy[b * ns : (b + 1) * ns]
        yy[base + 3 * q : base + 3 * q + 3] = 0.0
        g.pair_in[q] = -pair_geometry(ya, yb, grp.radii[ia], grp.radii[ib], grp.length)[0]
        r = open_pair_record(ia, ib, grp.pair_events, grp.n_pair_events, grp.open_from)
        if r >= 0:
            yy[base + 3 * q : base + 3 * q + 3] = grp.pair_events[ia, r].spring
        elif g.pair_in[q] > 0.0:  # overlapping, unrecorded: a contact whose onset was missed
            args = (
                t0,
                ya,
                yb,
                ia,
                ib,
                grp.radii[ia],
                grp.radii[ib],
                g.masses[a],
                g.masses[b],
                grp.material,
                grp.length,
                grp.motion,
            )
            r = _open_pair(grp.pair_events, grp.n_pair_events, *args)[0]
            if r < 0:
                return h, status.EVENT_OVERFLOW
        g.pair_rec[q] = r
    return h, status.OK


@kernel(inline="always")
def _group_rhs(t, y, dy, grp, g, fresh):
    """``_rhs`` of the group's workspace ``g`` (``hist_hs``: the history modes and states)."""
    hist, hs = grp.hist_hs
    _rhs(
        t,
        y,
        dy,
        grp.members,
        grp.pairs,
        grp.radii,
        grp.p_all,
        grp.o[0],
        grp.motion,
        g.terms,
        g.wall_open,
        g.pair_rec,
        grp.material,
        grp.length,
        grp.o[0].clipped,
        g.masses,
        hist,
        hs,
        fresh,
        g.pair_force,
    )


@kernel(inline="always")
def _start_loads(grp, g, full):
    """The contact forces at the step's start into the impulse quadratures: from the terms and
    pair forces just evaluated (``full``), or the last step's end forces (first same as last)."""
    for m in range(grp.members.shape[0]):
        load = grp.work[grp.members[m], W_LOAD]
        for c in range(3):
            load[c] = g.terms[m, params.T_CONTACT, c] if full else load[3 + c]
    for q in range(g.pair_load.shape[0]):
        for c in range(3):
            g.pair_load[q, c] = g.pair_force[q, c] if full else g.pair_load[q, 3 + c]


@kernel(inline="always")
def _stages(t, h, grp, g, hold):
    """One Dormand-Prince step of the group from (t, g.yy) with g.k[0] given: the stages, the trial
    state in g.ynew, the error estimate in g.ystage, and each open contact's impulse over the step
    by the stage quadrature (``orelift.core.stepper.impulse_stage``); with ``hold``, stages 1-5
    keep the fluid forces of the step's start."""
    n_m = grp.members.shape[0]
    for m in range(n_m):
        if g.wall_open[m]:
            stepper.impulse_start(grp.work[grp.members[m], W_LOAD], h)
        else:
            grp.work[grp.members[m], W_LOAD, 6:9] = 0.0
    for q in range(grp.pairs.shape[0]):
        if g.pair_rec[q] >= 0:
            stepper.impulse_start(g.pair_load[q], h)
        else:
            g.pair_load[q, 6:9] = 0.0
    for s in range(1, 7):
        stage_state(g.yy, g.k, h, s, g.ystage)
        if s == 6:
            g.ynew[:] = g.ystage
        _group_rhs(t + C[s] * h, g.ystage, g.k[s], grp, g, not (hold and s < 6))
        for m in range(n_m):
            if g.wall_open[m]:
                f = g.terms[m, params.T_CONTACT]
                stepper.impulse_stage(grp.work[grp.members[m], W_LOAD], s, h, f[0], f[1], f[2])
        for q in range(grp.pairs.shape[0]):
            if g.pair_rec[q] >= 0:
                stepper.impulse_stage(
                    g.pair_load[q], s, h, g.pair_force[q, 0], g.pair_force[q, 1], g.pair_force[q, 2]
                )
    stepper.error_estimate(g.k, h, g.ystage)


@kernel(inline="always")
def _verlet_stages(t, h, grp, g, fresh):
    """One multirate step of the group from (t, g.yy) with g.k[0] given (``orelift.core.
    impact_step``, for every member alike: the step is t_c/N for an impact in the group): the
    state in g.ynew, the end's derivative in g.k[6], stages 2-5 for the Hermite dense output,
    each open contact's impulse; with ``fresh`` the fluid forces afresh at the end, else held."""
    n_m, ns = grp.members.shape[0], g.buf_a.shape[0]
    impact_step.predicted(g.yy, g.k, h, g.ynew, n_m, ns)
    _group_rhs(t + h, g.ynew, g.k[6], grp, g, fresh)
    impact_step.corrected(g.yy, g.k, h, g.ynew, n_m, ns)
    for m in range(n_m):
        load = grp.work[grp.members[m], W_LOAD]
        impact_step.impulse(load, h, g.terms[m, params.T_CONTACT])
        if not g.wall_open[m]:
            load[6:9] = 0.0
    for q in range(grp.pairs.shape[0]):
        impact_step.impulse(g.pair_load[q], h, g.pair_force[q])
        if g.pair_rec[q] < 0:
            g.pair_load[q, 6:9] = 0.0


@kernel(inline="always")
def _step_error(t, grp, rtol, atol, g):
    """The step's error: the largest of the members' norms (``orelift.core.stepper.error_norm``),
    each as its own stepper would take it (without its wall spring in a sustained contact)."""
    ns = g.buf_a.shape[0]
    err = 0.0
    for m in range(grp.members.shape[0]):
        i = grp.members[m]
        sustained = g.wall_open[m] != 0 and not in_impact(grp.events[i, grp.st[i].n_ev - 1], t)
        err = max(
            err, stepper.error_norm(g.ystage, g.yy, g.ynew, m * ns, (m + 1) * ns, rtol, atol, sustained)
        )
    return err


@kernel(inline="always")
def _step_limit(h, t, grp, h_free, n_steps_contact, g):
    """The step from t: at most h and the free-flight limit, and t_c/N through the impact of each
    open contact. Returns (the step, whether a contact is open, whether one is in its impact,
    whether one is at its impact's edge, its onset or close, stepped by Dormand-Prince:
    ``impact_step.in_verlet_phase``)."""
    h = min(h, h_free)
    contact = impact = edge = False
    for m in range(grp.members.shape[0]):
        if g.wall_open[m]:
            contact = True
            i = grp.members[m]
            ev = grp.events[i, grp.st[i].n_ev - 1]
            if in_impact(ev, t):
                h = min(h, ev.t_hertz / n_steps_contact)
                impact = True
                edge = edge or not impact_step.in_verlet_phase(ev, g.wall_in[m])
    for q in range(grp.pairs.shape[0]):
        if g.pair_rec[q] >= 0:
            contact = True
            ev = grp.pair_events[grp.members[grp.pairs[q, 0]], g.pair_rec[q]]
            if in_impact(ev, t):
                h = min(h, ev.t_hertz / n_steps_contact)
                impact = True
                edge = edge or not impact_step.in_verlet_phase(ev, g.pair_in[q])
    return h, contact, impact, edge


@kernel(inline="always")
def _impact_end(t, grp, g):
    """When the last of the group's impacts open at t is PARK_HERTZ_TIMES Hertz times old (-inf:
    none in its impact); the members of a pair in contact fly apart about one Hertz time after
    they met."""
    end = -math.inf
    for m in range(grp.members.shape[0]):
        if g.wall_open[m]:
            i = grp.members[m]
            ev = grp.events[i, grp.st[i].n_ev - 1]
            if in_impact(ev, t):
                end = max(end, ev.t_start + PARK_HERTZ_TIMES * ev.t_hertz)
    for q in range(grp.pairs.shape[0]):
        if g.pair_rec[q] >= 0:
            ev = grp.pair_events[grp.members[grp.pairs[q, 0]], g.pair_rec[q]]
            if in_impact(ev, t):
                end = max(end, ev.t_start + PARK_HERTZ_TIMES * ev.t_hertz)
    return end


@kernel(inline="always")
def _first_event(t, h, grp, g):
    """The first contacts to start or end inside the step from t (found on the dense output), which
    cut it there: returns their theta (1 where none); where each contact starts or ends in the step
    (-1: not) into g.wall_th and g.pair_th, the gaps at the step's end into g.wall_end and
    g.pair_end."""
    ns = g.buf_a.shape[0]
    yy, ynew, k = g.yy, g.ynew, g.k
    theta_cut = 1.0
    for m in range(grp.members.shape[0]):
        i = grp.members[m]
        y1m = ynew[m * ns : (m + 1) * ns]
        g1 = overlap(t + h, y1m, grp.p_all[i], grp.o[0], grp.motion)
        g.wall_end[m] = g1
        closed = g.wall_open[m] == 0
        interior = False  # interior points only where the wall is in reach
        if closed:
            if g.speed_at_t[m] < 0.0:
                g.speed_at_t[m] = wall_speed(t, yy[m * ns : (m + 1) * ns], grp.p_all[i], grp.o[0], grp.motion)
            g.speed_end[m] = wall_speed(t + h, y1m, grp.p_all[i], grp.o[0], grp.motion)
            interior = may_touch(g.wall_in[m], g1, h, g.speed_at_t[m], g.speed_end[m])
        th = _crossing(0, m, closed, interior, g.wall_in[m], g1, t, h, yy, k, grp, g)
        g.wall_th[m] = th
        if 0.0 <= th < theta_cut:
            theta_cut = th
    for q in range(grp.pairs.shape[0]):
        a, b = grp.pairs[q, 0], grp.pairs[q, 1]
        ya0, yb0 = yy[a * ns : (a + 1) * ns], yy[b * ns : (b + 1) * ns]
        ya1, yb1 = ynew[a * ns : (a + 1) * ns], ynew[b * ns : (b + 1) * ns]
        g1 = -pair_geometry(ya1, yb1, grp.radii[grp.members[a]], grp.radii[grp.members[b]], grp.length)[0]
        g.pair_end[q] = g1
        closed = g.pair_rec[q] < 0
        interior = closed and may_touch(g.pair_in[q], g1, h, _pair_speed(ya0, yb0), _pair_speed(ya1, yb1))
        th = _crossing(1, q, closed, interior, g.pair_in[q], g1, t, h, yy, k, grp, g)
        g.pair_th[q] = th
        if 0.0 <= th < theta_cut:
            theta_cut = th
    return theta_cut


@kernel(inline="always")
def _any_at_end(g):
    """Whether a contact starts or ends just at the step's end (theta = 1)."""
    for th in g.wall_th:
        if th == 1.0:
            return True
    for th in g.pair_th:
        if th == 1.0:
            return True
    return False


@kernel(inline="always")
def _sample_members(t, h, t_new, i_out, grp, g):
    """The samples inside the step from t to t_new, each member's as its own stepper writes them
    (``orelift.core.integrator.sample``, with the history force, else ``sample_rows``); returns
    the next sample."""
    hist, hs = grp.hist_hs
    ns = g.buf_a.shape[0]
    i0 = i_out
    i_out = outputs_until(grp.t_out, i_out, t_new)
    if grp.o[0].history == 0:
        for m in range(grp.members.shape[0]):
            i, lo = grp.members[m], m * ns
            y, k = g.yy[lo : lo + ns], g.k[:, lo : lo + ns]
            sample_rows(y, k, h, t, grp.t_out[i0:i_out], grp.p_all[i], grp.o[0], grp.samples[i, i0:i_out])
        return i_out
    for j in range(i0, i_out):
        dense(g.yy, g.k, h, (grp.t_out[j] - t) / h, g.buf)
        for m in range(grp.members.shape[0]):
            i = grp.members[m]
            y = g.buf[m * ns : (m + 1) * ns]
            sample(
                grp.t_out[j],
                y,
                grp.p_all[i],
                grp.o[0],
                grp.motion,
                g.wall_open[m] != 0,
                g.sample_terms,
                g.sample_dy,
                hist[i],
                hs[i],
                grp.samples[i, j],
            )
    return i_out


@kernel(inline="always")
def _record_steps(t, h_step, theta_cut, grp, g):
    """The gaps at the accepted step's end t + h_step (into g.wall_end, g.pair_end where the step
    was cut), and the step in the record of every contact open through it
    (``orelift.core.contact_record.record_step``). Returns the status (a wall overlap beyond
    solver.max_overlap)."""
    ns = g.buf_a.shape[0]
    code = status.OK
    for m in range(grp.members.shape[0]):
        i = grp.members[m]
        if theta_cut < 1.0:
            g.wall_end[m] = overlap(
                t + h_step, g.ynew[m * ns : (m + 1) * ns], grp.p_all[i], grp.o[0], grp.motion
            )
        if g.wall_open[m]:
            ev = grp.events[i, grp.st[i].n_ev - 1]
            record_step(ev, h_step, g.wall_end[m], grp.work[i, W_LOAD, 6:9], in_impact(ev, t))
            grp.counters[i, C_CONTACT_STEPS] += 1
            if g.wall_end[m] > grp.o[0].max_overlap * grp.p_all[i].dp:
                code = status.WALL_PENETRATION
    for q in range(grp.pairs.shape[0]):
        a, b = grp.pairs[q, 0], grp.pairs[q, 1]
        if theta_cut < 1.0:
            ya, yb = g.ynew[a * ns : (a + 1) * ns], g.ynew[b * ns : (b + 1) * ns]
            g.pair_end[q] = -pair_geometry(
                ya, yb, grp.radii[grp.members[a]], grp.radii[grp.members[b]], grp.length
            )[0]
        if g.pair_rec[q] >= 0:
            ev = grp.pair_events[grp.members[a], g.pair_rec[q]]
            record_step(ev, h_step, g.pair_end[q], g.pair_load[q, 6:9], in_impact(ev, t))
    return code


@kernel
def _event(kind, idx, t, h, grp, n_steps_contact, g):
    """The contact (``kind`` 0: member idx's wall contact, 1: pair idx) that starts or ends at t,
    state g.ynew: its record opened or closed, its tangential spring reset. Returns (the step
    t_c/N after a start, h after an end; the status)."""
    ns = g.buf_a.shape[0]
    h_next = h
    if kind == 0:
        i = grp.members[idx]
        ym = g.ynew[idx * ns : (idx + 1) * ns]
        if g.wall_open[idx] == 0:
            n_ev = grp.st[i].n_ev
            if n_ev >= grp.events.shape[1]:
                return h, status.EVENT_OVERFLOW
            h_next = open_record(grp.events[i, n_ev], t, ym, grp.p_all[i], grp.o[0], grp.motion)  # t_c/N
            grp.st[i].n_ev = n_ev + 1
            g.wall_open[idx] = 1
        else:
            close_record(grp.events[i, grp.st[i].n_ev - 1], t, ym, grp.p_all[i], grp.o[0], grp.motion)
            g.wall_open[idx] = 0
        ym[6:9] = 0.0  # the tangential displacement is reset at contact start and end
        return h_next, status.OK
    a, b = grp.pairs[idx, 0], grp.pairs[idx, 1]
    ia, ib = grp.members[a], grp.members[b]
    ya, yb = g.ynew[a * ns : (a + 1) * ns], g.ynew[b * ns : (b + 1) * ns]
    if g.pair_rec[idx] < 0:
        args = (
            t,
            ya,
            yb,
            ia,
            ib,
            grp.radii[ia],
            grp.radii[ib],
            g.masses[a],
            g.masses[b],
            grp.material,
            grp.length,
            grp.motion,
        )
        r, t_c = _open_pair(grp.pair_events, grp.n_pair_events, *args)
        if r < 0:
            return h, status.EVENT_OVERFLOW
        g.pair_rec[idx] = r
        h_next = t_c / n_steps_contact
    else:
        _, _, _, _, vn, vt = pair_geometry(ya, yb, grp.radii[ia], grp.radii[ib], grp.length)
        record_close(grp.pair_events[ia, g.pair_rec[idx]], t, vn, vt)
        g.pair_rec[idx] = -1
    base = grp.members.shape[0] * ns
    g.ynew[base + 3 * idx : base + 3 * idx + 3] = 0.0
    return h_next, status.OK


@kernel
def _events(theta, t, h, grp, n_steps_contact, g):
    """Every contact that starts or ends at theta of the step (``_event``; contacts at the same
    instant are taken together, as one stepper alone would take each). Returns (the next step: the
    shortest t_c/N of the contacts started, else h; whether one started; the status)."""
    started = False
    h_next = h
    for kind, at in ((0, g.wall_th), (1, g.pair_th)):
        for idx in range(at.shape[0]):
            if at[idx] == theta:
                opening = (g.wall_open[idx] == 0) if kind == 0 else (g.pair_rec[idx] < 0)
                h_event, code = _event(kind, idx, t, h, grp, n_steps_contact, g)
                if code != status.OK:
                    return h, started, code
                if opening:
                    h_next = h_event if not started else min(h_next, h_event)
                    started = True
    return h_next, started, status.OK


@kernel(inline="always")
def _accepted(t, grp, g, history, cut):
    """Past an accepted step ending at t: each member's step counted and its history committed
    (on accepted steps only, as its own stepper does); the end's gaps and wall speeds become those
    at t (the speeds unknown after a cut)."""
    hist, hs = grp.hist_hs
    ns = g.buf_a.shape[0]
    for m in range(grp.members.shape[0]):
        i = grp.members[m]
        grp.counters[i, C_STEPS] += 1
        if history:
            w_new, g_new = slip_and_rate(
                t,
                g.yy[m * ns : (m + 1) * ns],
                g.k[0, m * ns : (m + 1) * ns],
                grp.p_all[i],
                grp.o[0],
                grp.motion,
            )
            commit(
                hist[i],
                hs[i],
                t,
                w_new,
                g_new,
                grp.p_all[i].re_per_slip,
                grp.p_all[i].ma_unit,
            )
        g.wall_in[m] = g.wall_end[m]
        g.speed_at_t[m] = g.speed_end[m] if g.wall_open[m] == 0 and not cut else -1.0
    g.pair_in[:] = g.pair_end


@kernel
def _scatter(t, h, i_out, code, grp, n_steps_contact, g):
    """Hand the members back to their own steppers at t with the next step h; the open pair
    contacts keep their springs (in the first particle's record)."""
    ns = grp.work.shape[2]
    base = grp.members.shape[0] * ns
    for q in range(grp.pairs.shape[0]):
        if g.pair_rec[q] >= 0:
            grp.pair_events[grp.members[grp.pairs[q, 0]], g.pair_rec[q]].spring[:] = g.yy[
                base + 3 * q : base + 3 * q + 3
            ]
    for m in range(grp.members.shape[0]):
        i = grp.members[m]
        grp.work[i, W_STATE, :ns] = g.yy[m * ns : (m + 1) * ns]
        row = grp.st[i]
        n_ev, h_contact = row.n_ev, row.h_contact
        if g.wall_open[m]:
            h_contact = grp.events[i, n_ev - 1].t_hertz / n_steps_contact
        touching = g.wall_open[m] != 0
        row_code = code if code != status.OK else row.code
        store(
            row,
            t,
            h,
            h_contact,
            touching,
            touching,
            n_ev,
            i_out,
            g.wall_in[m],
            row.fluid_at_t != 0,
            row_code,
        )


@kernel
def _segment(t0, t1, members, pairs, swarm, label, together, park, workspace):
    """Integrate the particles ``members`` (global indices, ascending) together from t0 towards
    t1; ``pairs`` are the candidate pairs as rows (a, b), a < b, of local member indices. In
    ``swarm`` (``orelift.swarm.state.Swarm``) each member's state is ``work[i, 0]`` (in, and
    out), its stepper record ``st[i]`` is read for its
    open wall contact and left ready for ``orelift.core.integrator.advance``, its history
    (``hs[i]``, modes ``hist[i]``) committed on every accepted step. The steps are the core's
    (``orelift.core.stepper``): every contact's start and end is located on the dense output and
    the step cut there, the contact force acts only inside the contact, its first
    SUSTAINED_CONTACT t_c are stepped at t_c/N, and each member's error is taken as its own
    stepper takes it. Wall contacts go to ``events[i]``, pair contacts to ``pair_events[first
    particle]`` (``open_from[i]``: where i's open pair records begin). Unless ``together``, every
    SPLIT_EVERY steps the group is split into the parts that cannot reach each other before t1
    (``group_parts``, each member's part into ``label``) and the segment ends there if there are
    several; with ``park`` too, where a contact starts and every SPLIT_EVERY steps in an
    impact, into the parts that cannot reach each other before the impact's end
    (``_impact_end``). ``workspace``: the group's arrays (``_workspace``). Returns (status code,
    time reached, the time the parts go on apart to: t1, or the impact's end; the number of
    parts)."""
    # views without reference counts (orelift.core.borrowed): these arrays, shared by all threads,
    # are passed on at every stage, each pass an atomic count on one shared cache line
    grp = _Group(
        borrowed(members), borrowed(pairs), borrowed(swarm.radii), borrowed(swarm.p_all), borrowed(swarm.o),
        borrowed(swarm.motion), borrowed(swarm.material), swarm.length, borrowed(swarm.work),
        borrowed(swarm.st), borrowed(swarm.counters), borrowed(swarm.events), borrowed(swarm.pair_events),
        borrowed(swarm.n_pair_events), borrowed(swarm.open_from), (borrowed(swarm.hist), borrowed(swarm.hs)),
        borrowed(swarm.t_out), borrowed(swarm.samples),
    )  # fmt: skip
    members, pairs, radii, p_all, motion = grp.members, grp.pairs, grp.radii, grp.p_all, grp.motion
    o = grp.o[0]
    st, counters, length = grp.st, grp.counters, grp.length
    g = _borrowed(workspace)  # held by the caller through the call
    h, code = _gather(t0, grp, g)
    rtol, atol, h_free, n_steps_contact = o.rtol, o.atol, o.h_free, o.contact_steps
    t = t0
    _group_rhs(t, g.yy, g.k[0], grp, g, True)
    _start_loads(grp, g, True)
    hold_option, history = o.hold_fluid == 1, o.history != 0
    verlet, after_verlet, n_verlet = o.impact_verlet == 1, False, 0
    i_out = st[members[0]].i_out
    accepted = 0
    t_stop = t1
    rejected, h_rejected, err_rejected, nan_trials, h_uncut = stepper.controller_start(h)
    n_parts = 1
    while t < t1 and code == status.OK:
        h, contact_step, impact, edge = _step_limit(h, t, grp, h_free, n_steps_contact, g)
        h_uncut = h
        h = min(h, t1 - t)
        hold = hold_option and contact_step  # ``solver.contact_fluid_forces``
        by_verlet = verlet and impact and not edge  # ``solver.impact_step``
        if by_verlet:
            _verlet_stages(t, h, grp, g, n_verlet % impact_step.FLUID_EVERY == 0)
            err = 0.0
        else:
            if after_verlet:  # the first stage exactly at (t, g.yy) again, for the error control
                _group_rhs(t, g.yy, g.k[0], grp, g, True)
                _start_loads(grp, g, True)
                after_verlet = False
            _stages(t, h, grp, g, hold)
            err = _step_error(t, grp, rtol, atol, g)
        for m in range(members.shape[0]):
            counters[members[m], C_RHS] += 1 if by_verlet else 6
        err, nan_trials, failed = stepper.screened_error(err, g.ynew, nan_trials, stepper.NAN_RETRIES)
        if failed:
            code = status.NON_FINITE
            break
        if not err <= stepper.MAX_ERROR:
            h, h_rejected, err_rejected = stepper.rejected_step(h, err, rejected, h_rejected, err_rejected)
            rejected = True
            for m in range(members.shape[0]):
                counters[members[m], C_REJECTED] += 1
            if t + h == t:
                code = status.STEP_SIZE_UNDERFLOW
            elif hold:  # stage 6 left the fluid rows at t + h: back to the step start's
                _group_rhs(t, g.yy, g.k[0], grp, g, True)
            continue
        if not stepper.all_finite(g.ynew):
            code = status.NON_FINITE
            break
        theta_cut = _first_event(t, h, grp, g)
        event = theta_cut < 1.0 or _any_at_end(g)
        t_new = t + theta_cut * h
        i_out = _sample_members(t, h, t_new, i_out, grp, g)
        if theta_cut < 1.0:
            dense(g.yy, g.k, h, theta_cut, g.ynew)
        code = _record_steps(t, theta_cut * h, theta_cut, grp, g)
        h_next = stepper.grown_step(h, err, rejected)
        started = False
        if event and code == status.OK:
            h_next, started, code = _events(theta_cut, t_new, h, grp, n_steps_contact, g)
        g.yy[:] = g.ynew
        t = t_new
        if event:  # the contacts changed: the first stage afresh
            _group_rhs(t, g.yy, g.k[0], grp, g, True)
            for m in range(members.shape[0]):
                counters[members[m], C_RHS] += 1
        else:  # stage 6 was the derivative at the step's end (first same as last)
            g.k[0, :] = g.k[6, :]
        _start_loads(grp, g, event)
        _accepted(t, grp, g, history, theta_cut < 1.0)
        h, rejected = h_next, False
        accepted += 1
        after_verlet = by_verlet and not event
        n_verlet += 1 if by_verlet else 0
        if code != status.OK or together:
            continue
        args = (g.pair_rec, g.wall_open, g.wall_in, radii, p_all, o, motion, length, label)
        if accepted % SPLIT_EVERY == 0:
            n_parts = group_parts(t, t1, g.yy, g.k[0], members, pairs, *args)
            if n_parts > 1:
                break
        if park and (started or accepted % SPLIT_EVERY == 1):  # parts that can wait out an impact apart
            t_park = min(t1, _impact_end(t, grp, g))
            if t_park > t:
                n_parts = group_parts(t, t_park, g.yy, g.k[0], members, pairs, *args)
                if n_parts > 1:
                    t_stop = t_park
                    break
    if t >= t1 and h < h_uncut:  # the cut step: the next goes on at the length before it
        h = h_uncut
    _scatter(t, h, i_out, code, grp, n_steps_contact, g)
    return code, t, t_stop, n_parts


@kernel
def open_pair_record(i, j, pair_events, n_pair_events, open_from):
    """The row of the open contact record of particles i < j in ``pair_events[i]``, or -1."""
    for r in range(open_from[i], n_pair_events[i]):
        ev = pair_events[i, r]
        if math.isnan(ev.t_end) and int(ev.particle_j) == j:
            return r
    return -1


@kernel
def find_root(parent, i):
    """The root of i's tree in the union-find forest ``parent`` (paths halved on the way)."""
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@kernel
def component_labels(parent):
    """Each node's tree in the union-find forest ``parent``, numbered from 0 in the order of its
    first node; returns (the labels, the number of trees)."""
    n = parent.shape[0]
    of_root = -np.ones(n, dtype=np.int64)
    label = np.empty(n, dtype=np.int64)
    count = 0
    for i in range(n):
        r = find_root(parent, i)
        if of_root[r] < 0:
            of_root[r] = count
            count += 1
        label[i] = of_root[r]
    return label, count


@kernel
def group_parts(
    t, t1, yy, dy, members, pairs, pair_rec, wall_open, wall_in, radii, p_all, o, motion, length, label
):
    """The parts the group falls into until t1: members joined by an open pair contact, or by a
    candidate pair whose partners may reach each other by t1 by the macro step's bound
    (``orelift.swarm.driver.reachable_pairs``: twice the gap they can close at their relative
    speed and acceleration, plus twice the speed of a partner that may rebound off the wall or is
    in a contact). Each member's part, numbered from 0 in the order of its first member, into
    ``label``; returns the number of parts. ``dy`` is the group's derivative at t."""
    n_m = members.shape[0]
    ns = (yy.shape[0] - 3 * pairs.shape[0]) // n_m
    dt = t1 - t
    rebound = np.zeros(n_m)
    busy = np.zeros(n_m, dtype=np.bool_)  # in a contact: its acceleration is the contact's
    for m in range(n_m):
        ym = yy[m * ns : (m + 1) * ns]
        speed = wall_speed(t, ym, p_all[members[m]], o, motion)
        busy[m] = wall_open[m] != 0
        if busy[m] or wall_in[m] > -dt * speed:
            rebound[m] = 2.0 * speed
    for q in range(pairs.shape[0]):
        if pair_rec[q] >= 0:
            a, b = pairs[q, 0], pairs[q, 1]
            speed = _pair_speed(yy[a * ns : (a + 1) * ns], yy[b * ns : (b + 1) * ns])
            busy[a] = busy[b] = True
            rebound[a] = max(rebound[a], 2.0 * speed)
            rebound[b] = max(rebound[b], 2.0 * speed)
    for m in range(n_m):
        label[m] = m
    for q in range(pairs.shape[0]):
        a, b = pairs[q, 0], pairs[q, 1]
        ra, rb = find_root(label, a), find_root(label, b)
        if ra == rb:
            continue
        linked = pair_rec[q] >= 0
        if not linked:
            ya, yb = yy[a * ns : (a + 1) * ns], yy[b * ns : (b + 1) * ns]
            gap = pair_geometry(ya, yb, radii[members[a]], radii[members[b]], length)[0]
            da = 0.0
            if not (busy[a] or busy[b]):
                lo_a, lo_b = a * ns + 3, b * ns + 3
                da = math.sqrt(
                    (dy[lo_a] - dy[lo_b]) ** 2
                    + (dy[lo_a + 1] - dy[lo_b + 1]) ** 2
                    + (dy[lo_a + 2] - dy[lo_b + 2]) ** 2
                )
            linked = gap <= 2.0 * dt * (_pair_speed(ya, yb) + da * dt + rebound[a] + rebound[b])
        if linked:
            label[max(ra, rb)] = min(ra, rb)
    parts, n_parts = component_labels(label)
    label[:] = parts
    return n_parts


@kernel
def own_stepper_first_stage(t, i, swarm):
    """Ready particle i's own stepper at t after a group handed it back
    (``orelift.core.integrator.first_stage`` on its rows of ``swarm``)."""
    s = swarm
    first_stage(t, s.p_all[i], s.o[0], s.motion, s.hist[i], s.work[i], s.k[i], s.terms[i], s.hs[i], s.st[i])


@kernel
def own_stepper_advance(t_stop, i, swarm, overrun):
    """Particle i on its own stepper to t_stop (``orelift.core.integrator.advance`` on its rows of
    ``swarm``), its last free-flight step run past t_stop up to ``overrun`` (0: cut at t_stop);
    returns its status code."""
    s = swarm
    s.st[i].overrun = overrun
    advance(
        t_stop, s.p_all[i], s.o[0], s.motion, s.t_out, s.samples[i], s.events[i], s.counters[i], s.hist[i],
        s.work[i], s.k[i], s.terms[i], s.hs[i], s.st[i],
    )  # fmt: skip
    s.st[i].overrun = 0.0
    return s.st[i].code


@kernel
def own_stepper_rewind(t, i, swarm):
    """Particle i's pending step (run past an earlier stop) cut back at t
    (``orelift.core.integrator.rewind`` on its rows of ``swarm``)."""
    s = swarm
    rewind(t, s.p_all[i], s.o[0], s.motion, s.t_out, s.hist[i], s.work[i], s.k[i], s.terms[i], s.hs[i], s.st[i],
           s.counters[i])  # fmt: skip


@kernel
def _alone(t, t_stop, i, swarm, alone, overrun):
    """Member i from t to t_stop on its own stepper, its last free-flight step run on up to
    ``overrun`` (0: cut at t_stop; ``alone[i]`` receives the steps it took so). Returns its
    status code."""
    own_stepper_first_stage(t, i, swarm)
    before = swarm.counters[i, C_STEPS]
    code = own_stepper_advance(t_stop, i, swarm, overrun)
    alone[i] += swarm.counters[i, C_STEPS] - before
    return code


@kernel
def _kept(members, pairs, keep):
    """The members ``keep`` marks and the candidate pairs between them, in their new local indices."""
    local = np.cumsum(keep) - 1
    in_both = np.zeros(pairs.shape[0], dtype=np.bool_)
    for q in range(pairs.shape[0]):
        in_both[q] = keep[pairs[q, 0]] and keep[pairs[q, 1]]
    kept = pairs[in_both]
    for q in range(kept.shape[0]):
        kept[q, 0], kept[q, 1] = local[kept[q, 0]], local[kept[q, 1]]
    return members[keep], kept


@kernel
def advance_cluster(t0, t1, members, pairs, swarm, alone, together, overrun):
    """Integrate the group ``members`` (global indices, ascending; ``pairs`` its candidate pairs
    as local indices) from t0 to t1 (``_segment``), falling apart as it goes (unless ``together``)
    into the parts that cannot reach each other (``group_parts``), each on its own steps: a part that
    cannot meet the others before t1 goes on apart to t1, and where an impact starts the parts
    that cannot meet before it ends go apart to its end and join again there, so that a member
    near a contact is not stepped at t_c/N for it. A part of one member goes on with its own
    stepper (``orelift.core.integrator.advance``), its last step to t1 run on up to ``overrun``
    (0: cut at t1); ``alone[i]`` receives the steps member i took so. Returns the status code."""
    # the work left: (members, their pairs, from, to, whether a part may wait an impact out apart),
    # the last taken first
    work = [(members.copy(), pairs.copy(), t0, t1, True)]
    code = status.OK
    while len(work) > 0 and code == status.OK:
        m, q, t, t_to, park = work.pop()
        if m.shape[0] == 1:
            code = _alone(t, t_to, m[0], swarm, alone, overrun if t_to == t1 else 0.0)
            continue
        label = np.zeros(m.shape[0], dtype=np.int64)
        ws = _workspace(m.shape[0], q.shape[0], swarm.work.shape[2])
        code, t, t_stop, n_parts = _segment(t, t_to, m, q, swarm, label, together, park, ws)
        if code != status.OK or t >= t_to:
            continue
        if t_stop < t_to:  # the parts apart through the impact, then together again
            work.append((m, q, t_stop, t_to, park))
        for part in range(n_parts):
            m_part, q_part = _kept(m, q, label == part)
            work.append((m_part, q_part, t, t_stop, park and t_stop == t_to))
    return code
