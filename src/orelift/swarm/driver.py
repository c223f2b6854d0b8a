"""The swarm's time integration (docs/model.md §7.1): synchronised macro steps; in each, the
particles that cannot reach another are advanced by their own adaptive stepper
(``orelift.core.integrator.advance``: the single-particle core, wall contacts included), and
each group that may touch (a cluster of the neighbour pairs found with a skin that covers the
macro step's relative motion) is integrated together (``orelift.swarm.cluster``), in parallel
over groups; the groups of a contact found at the macro step's end that no group resolved are
redone as one from its start (``orelift.swarm.rollback``). A lone particle is never interrupted:
one particle runs exactly as ``orelift.simulate``. The macro-step loop is serial; its parallel
phases are kernels of their own.
"""

import math

import numpy as np
from numba import prange

from orelift._jit import kernel
from orelift.core import status
from orelift.core.dispersion import next_interval, refresh, walk_start
from orelift.core.geometry import axis, wall
from orelift.core.integrator import (
    C_STEPS,
    W_STATE,
    interval_slack,
    pending_state,
    start,
)
from orelift.swarm.cluster import (
    PAIR_RECORD_TYPE,
    advance_cluster,
    component_labels,
    find_root,
    open_pair_record,
    own_stepper_advance,
    own_stepper_first_stage,
    own_stepper_rewind,
)
from orelift.swarm.neighbours import image_dz, largest_drift, neighbour_pairs, pairs_within
from orelift.swarm.rollback import pair_rows_first, restore, save, snapshot_width
from orelift.swarm.section import FLOW_VELOCITY, MIN_VOIDAGE, flow_update, slab_weights
from orelift.swarm.state import Grouping
from orelift.swarm.work_queue import take_next

# diagnostics of a run
(
    D_MACRO_STEPS,
    D_GROUPS,
    D_GROUPED_PARTICLES,
    D_LARGEST_GROUP,
    D_MISSED_CONTACTS,
    D_GROUP_STEPS,
    D_REDONE_CONTACTS,
) = range(7)
N_DIAGNOSTICS = 7

# the macro step is halved, down to this fraction of swarm.macro_step, while a group joins more
# than ``max_group`` contact clusters (particles held together by contacts cannot be split)
MIN_MACRO_FRACTION = 1.0 / 64.0
# the neighbour list's skin beyond the macro step's, as a fraction of the smallest diameter
LIST_MARGIN = 0.3
# a lone particle's step may run on this far past the macro step's end, as a fraction of
# swarm.macro_step (below one: a run pausing before its samples' last row ends inside them)
RUN_ON = 0.9


@kernel
def groups_of(n, pairs):
    """Connected components of the pair graph: (order, start, local, group) with the particles of
    group g at order[start[g]:start[g + 1]] ascending, each particle's index within its group and
    its group."""
    parent = np.arange(n)
    for q in range(pairs.shape[0]):
        a, b = find_root(parent, pairs[q, 0]), find_root(parent, pairs[q, 1])
        if a != b:
            parent[max(a, b)] = min(a, b)
    label, n_groups = component_labels(parent)
    count = np.zeros(n_groups + 1, dtype=np.int64)
    for i in range(n):
        count[label[i] + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    local = np.empty(n, dtype=np.int64)
    for i in range(n):  # ascending i: each group's members come out sorted
        g = label[i]
        local[i] = fill[g] - start[g]
        order[fill[g]] = i
        fill[g] += 1
    return order, start, local, label


@kernel
def local_voidage(z, volumes, pipe_radius, length, slab):
    """The fluid's volume fraction at each particle: the particle volumes shared between axial
    slabs of the periodic section by linear weights in z (cloud in cell, ``slab_weights``), over
    the whole cross-section, and read back at each particle with the same weights."""
    n_s = max(1, int(length / slab))
    width = length / n_s
    solids = np.zeros(n_s)
    for i in range(z.shape[0]):
        s0, s1, w1 = slab_weights(z[i], length, width, n_s)
        solids[s0] += (1.0 - w1) * volumes[i]
        solids[s1] += w1 * volumes[i]
    cell = math.pi * pipe_radius * pipe_radius * width
    eps = np.empty(z.shape[0])
    for i in range(z.shape[0]):
        s0, s1, w1 = slab_weights(z[i], length, width, n_s)
        phi = ((1.0 - w1) * solids[s0] + w1 * solids[s1]) / cell
        eps[i] = max(MIN_VOIDAGE, 1.0 - phi)
    return eps


@kernel
def _wall_gap_speed(t, y, p, o, motion):
    """The particle's overlap with the wall (< 0: the gap) and its speed relative to the wall."""
    delta, _, _, _, vwx, vwy, vwz = wall(t, y, p, o, motion)
    return delta, math.sqrt((y[3] - vwx) ** 2 + (y[4] - vwy) ** 2 + (y[5] - vwz) ** 2)


@kernel
def _rebound(dt, delta, speed, in_contact):
    """A bound on the velocity change a wall contact can give a particle within dt: twice its
    speed relative to the wall (no impact raises that speed; the normal part alone proved too
    optimistic for particles sliding in a wall layer, whose friction and neighbours turn them),
    where it is in contact or may reach the wall within dt; else 0."""
    if in_contact or delta > -dt * speed:
        return 2.0 * speed
    return 0.0


@kernel
def wall_rebound(t, dt, y, st_row, p, o, motion):
    """``_rebound`` of the particle in state y at t."""
    delta, speed = _wall_gap_speed(t, y, p, o, motion)
    return _rebound(dt, delta, speed, st_row.in_phase != 0)


@kernel
def relative_speed_bound(t, dt, swarm, now, pos):
    """A bound on every particle's speed relative to the swarm's mean velocity over the next
    ``dt``: its speed now plus its fluid-driven acceleration (relative to the mean) over dt, and
    what a rebound off the wall could add (``wall_rebound``); ``now``: the states at t
    (``states_at``). Fills ``pos`` with the centres relative to the axis, z wrapped into the
    section."""
    k, st, p_all, o, motion, length = swarm.k, swarm.st, swarm.p_all, swarm.o[0], swarm.motion, swarm.length
    n = now.shape[0]
    mean_v = np.zeros(3)
    mean_a = np.zeros(3)
    n_free = 0
    for i in range(n):
        for c in range(3):
            mean_v[c] += now[i, 3 + c] / n
        if st[i].in_phase == 0:
            n_free += 1
            for c in range(3):
                mean_a[c] += k[i, 0, 3 + c]
    if n_free:
        mean_a /= n_free
    bound = 0.0
    for i in range(n):
        y = now[i]
        xc, yc, vcx, vcy, _, _ = axis(t, y[2], motion)
        pos[i, 0], pos[i, 1], pos[i, 2] = y[0] - xc, y[1] - yc, y[2] - length * math.floor(y[2] / length)
        speed = math.sqrt((y[3] - mean_v[0]) ** 2 + (y[4] - mean_v[1]) ** 2 + (y[5] - mean_v[2]) ** 2)
        if st[i].in_phase == 0:
            speed += dt * math.sqrt(
                (k[i, 0, 3] - mean_a[0]) ** 2 + (k[i, 0, 4] - mean_a[1]) ** 2 + (k[i, 0, 5] - mean_a[2]) ** 2
            )
        bound = max(bound, speed)
        bound = max(bound, speed + wall_rebound(t, dt, y, st[i], p_all[i], o, motion))
    return max(bound, 1e-9)


@kernel
def most_clusters_in_a_group(n, pairs, touching):
    """The largest number of contact clusters (particles joined by the ``touching`` pairs, which
    no shorter macro step can separate) in one group of ``pairs``."""
    group = groups_of(n, pairs)[3]
    cluster = groups_of(n, pairs[touching])[3]
    first_seen = np.ones(n, dtype=np.bool_)
    count = np.zeros(n, dtype=np.int64)
    for i in range(n):
        if first_seen[cluster[i]]:
            first_seen[cluster[i]] = False
            count[group[i]] += 1
    return count.max()


@kernel
def reach_terms(pairs, t, swarm, now):
    """What decides at t which neighbour pairs may touch within a macro step, whatever its
    length (``reachable_pairs``): per pair its surface gap, relative speed and relative
    fluid-driven acceleration (0 where either is in a wall contact); per particle twice the
    speed relative to its partner where in a pair contact, its wall overlap and speed relative
    to the wall, and whether it is in a wall contact; ``now``: the states at t (``states_at``)."""
    k, st, radii = swarm.k, swarm.st, swarm.radii
    n = now.shape[0]
    gaps = np.empty(pairs.shape[0])
    speeds = np.empty(pairs.shape[0])
    accels = np.zeros(pairs.shape[0])
    pair_rebound = np.zeros(n)
    for q in range(pairs.shape[0]):
        i, j = pairs[q, 0], pairs[q, 1]
        yi, yj = now[i], now[j]
        dx, dy = yi[0] - yj[0], yi[1] - yj[1]
        dz = image_dz(yi[2] - yj[2], swarm.length)
        gaps[q] = math.sqrt(dx * dx + dy * dy + dz * dz) - radii[i] - radii[j]
        speeds[q] = math.sqrt((yi[3] - yj[3]) ** 2 + (yi[4] - yj[4]) ** 2 + (yi[5] - yj[5]) ** 2)
        if gaps[q] < 0.0:
            pair_rebound[i] = max(pair_rebound[i], 2.0 * speeds[q])
            pair_rebound[j] = max(pair_rebound[j], 2.0 * speeds[q])
        if st[i].in_phase == 0 and st[j].in_phase == 0:
            accels[q] = math.sqrt(
                (k[i, 0, 3] - k[j, 0, 3]) ** 2
                + (k[i, 0, 4] - k[j, 0, 4]) ** 2
                + (k[i, 0, 5] - k[j, 0, 5]) ** 2
            )
    wall_delta = np.empty(n)
    wall_speed = np.empty(n)
    in_wall = np.empty(n, dtype=np.bool_)
    for i in range(n):
        wall_delta[i], wall_speed[i] = _wall_gap_speed(t, now[i], swarm.p_all[i], swarm.o[0], swarm.motion)
        in_wall[i] = st[i].in_phase != 0
    return gaps, speeds, accels, pair_rebound, wall_delta, wall_speed, in_wall


@kernel
def reachable_pairs(pairs, dt, terms):
    """The neighbour pairs that may touch within ``dt`` (``terms``: ``reach_terms``): surface gap
    at most twice the distance they could close, at their relative speed plus their relative
    fluid-driven acceleration over dt, plus twice the speed relative to the wall of a partner
    that may rebound off it within dt and twice the speed relative to its partner of one in a
    pair contact now. Returns those pairs and which of them overlap now."""
    gaps, speeds, accels, pair_rebound, wall_delta, wall_speed, in_wall = terms
    rebound = np.empty(pair_rebound.shape[0])
    for i in range(rebound.shape[0]):
        rebound[i] = max(pair_rebound[i], _rebound(dt, wall_delta[i], wall_speed[i], in_wall[i]))
    keep = np.zeros(pairs.shape[0], dtype=np.bool_)
    for q in range(pairs.shape[0]):
        i, j = pairs[q, 0], pairs[q, 1]
        keep[q] = gaps[q] <= 2.0 * dt * (speeds[q] + accels[q] * dt + rebound[i] + rebound[j])
    return pairs[keep], gaps[keep] < 0.0


# estimated work of a group within a macro step, per member: a contact in it (a wall contact
# going on, two members overlapping) is stepped at t_c/N, free flight takes a few steps
CONTACT_COST, GROUP_COST = 50.0, 5.0


@kernel
def group_costs(first, order, group, pairs, touching, st):
    """The estimated work of each group in the macro step (by CONTACT_COST, GROUP_COST)."""
    n_groups = first.shape[0] - 1
    in_contact = np.zeros(n_groups, dtype=np.bool_)
    for q in range(pairs.shape[0]):
        if touching[q]:
            in_contact[group[pairs[q, 0]]] = True
    cost = np.empty(n_groups)
    for g in range(n_groups):
        size = first[g + 1] - first[g]
        for r in range(first[g], first[g + 1]):
            if st[order[r]].in_phase != 0:
                in_contact[g] = True
        cost[g] = size * (CONTACT_COST if in_contact[g] else (GROUP_COST if size > 1 else 1.0))
    return cost


@kernel
def set_voidage(eps, rho_solid, voidage_on, mixture_buoyancy, p_all):
    """Each particle's voidage (drag correction) and buoyancy density from the local voidage
    ``eps``: the mixture's eps rho_f + (1 - eps) rho_s, rho_s the swarm's mean solid density."""
    for i in range(eps.shape[0]):
        if voidage_on:
            p_all[i].voidage = eps[i]
        if mixture_buoyancy:
            p_all[i].rho_buoy = eps[i] * p_all[i].rho_f + (1.0 - eps[i]) * rho_solid


@kernel
def group_pairs(n, pairs):
    """The groups of ``pairs`` (``groups_of``) and the pairs of each group as local indices
    (``orelift.swarm.state.Grouping``)."""
    order, first, local, group = groups_of(n, pairs)
    n_groups = first.shape[0] - 1
    pair_count = np.zeros(n_groups + 1, dtype=np.int64)
    for q in range(pairs.shape[0]):
        pair_count[group[pairs[q, 0]] + 1] += 1
    pair_first = np.cumsum(pair_count)
    pair_fill = pair_first[:-1].copy()
    local_pairs = np.empty((pairs.shape[0], 2), dtype=np.int64)
    for q in range(pairs.shape[0]):
        g = group[pairs[q, 0]]
        local_pairs[pair_fill[g], 0] = local[pairs[q, 0]]
        local_pairs[pair_fill[g], 1] = local[pairs[q, 1]]
        pair_fill[g] += 1
    return Grouping(order, first, local, group, pair_first, local_pairs)


@kernel
def advance_group(g, t, t_next, grouping, swarm, kept, alone, together, overrun):
    """Group g of ``grouping`` through the macro step (t, t_next), its members' states first kept
    in ``kept`` (``keep_state``; not with ``together``: a group redone was put back to them): a
    lone particle by its own stepper, its last free-flight step run on past t_next up to
    ``overrun`` (0: cut at t_next), a group together from t, its members' pending steps cut back
    there (``orelift.swarm.cluster.advance_cluster``; with ``together`` no member leaves it).
    Returns the status code."""
    members = grouping.order[grouping.first[g] : grouping.first[g + 1]]
    if not together:
        for i in members:
            keep_state(i, kept, swarm, alone)
    if members.shape[0] == 1:
        return own_stepper_advance(t_next, members[0], swarm, overrun)
    for i in members:
        own_stepper_rewind(t, i, swarm)
    pairs = grouping.local_pairs[grouping.pair_first[g] : grouping.pair_first[g + 1]]
    code = advance_cluster(t, t_next, members, pairs, swarm, alone, together, overrun)
    for i in members:
        if swarm.st[i].t <= t_next:  # not one split off to run on alone (its first stage is its own)
            own_stepper_first_stage(t_next, i, swarm)
    return code


@kernel
def unresolved_contacts(candidates, swarm, now):
    """The candidate pairs that overlap now (``now``: the states, ``states_at``) without an open
    contact record: a contact whose onset no group resolved (the macro step's bound, or a
    group falling apart into parts, did not foresee it)."""
    radii = swarm.radii
    keep = np.zeros(candidates.shape[0], dtype=np.bool_)
    for q in range(candidates.shape[0]):
        i, j = candidates[q, 0], candidates[q, 1]
        yi, yj = now[i], now[j]
        dx, dy = yi[0] - yj[0], yi[1] - yj[1]
        dz = image_dz(yi[2] - yj[2], swarm.length)
        keep[q] = (
            dx * dx + dy * dy + dz * dz < (radii[i] + radii[j]) ** 2
            and open_pair_record(i, j, swarm.pair_events, swarm.n_pair_events, swarm.open_from) < 0
        )
    return candidates[keep]


@kernel
def redoable(unresolved, pairs, held, n):
    """Of the ``unresolved`` contacts, those a redo can resolve: a pair not yet among ``pairs``
    (the two groups become one, or the pair joins its group), or one whose group, not yet
    ``held`` together, fell apart too early. Returns them and, of them, the new pairs."""
    keys = np.sort(pairs[:, 0] * n + pairs[:, 1])
    redo = np.zeros(unresolved.shape[0], dtype=np.bool_)
    new = np.zeros(unresolved.shape[0], dtype=np.bool_)
    for q in range(unresolved.shape[0]):
        key = unresolved[q, 0] * n + unresolved[q, 1]
        at = np.searchsorted(keys, key)
        new[q] = at == keys.shape[0] or keys[at] != key
        redo[q] = new[q] or not held[unresolved[q, 0]]  # a known pair is inside one group
    return unresolved[redo], unresolved[new]


# The parallel phases of a macro step, each a kernel of its own with one explicit parallel loop
# over particles or groups: the driver around them is serial code. (In a parallel function numba
# turns every array expression into a parallel loop too, and got one of them wrong: the redo
# loop's condition ``np.all(codes == OK)``, on an array the loop body makes anew and shorter,
# now and then came out false, and a redo was skipped; docs/model.md §7.1.)


@kernel(parallel=True)
def start_all(y0, swarm):
    """Every particle's stepper at t = 0 (``orelift.core.integrator.start``)."""
    s = swarm
    for i in prange(y0.shape[0]):
        start(
            y0[i], s.p_all[i], s.o[0], s.motion, s.t_out, s.samples[i], s.events[i], s.counters[i], s.hist[i],
            s.work[i], s.k[i], s.terms[i], s.hs[i], s.st[i],
        )  # fmt: skip


@kernel
def keep_state(i, kept, swarm, alone):
    """Particle i's stepper state kept at the macro step's start (``orelift.swarm.rollback.save``,
    inlined), by its group's thread (``advance_group``: no other group writes i's rows), and its
    step count then; ``kept``: (the saved rows, the saved pair records, where each particle's
    begin, the step counts)."""
    saved, pair_saved, pair_first_saved, steps_before = kept
    save(i, saved[i], pair_saved, pair_first_saved, swarm)
    steps_before[i] = swarm.counters[i, C_STEPS]
    alone[i] = 0


@kernel
def restore_marked(back, kept, swarm, alone):
    """The particles marked in ``back`` put back to the macro step's start as ``keep_state`` kept
    them (``orelift.swarm.rollback.restore``, inlined; serial: inlined into a parallel loop, the
    samples' clearing was lost)."""
    saved, pair_saved, pair_first_saved, _ = kept
    for i in range(back.shape[0]):
        if back[i]:
            restore(i, saved[i], pair_saved, pair_first_saved, swarm)
            alone[i] = 0


@kernel
def advance_groups(order, lanes, codes, t, t_next, grouping, swarm, kept, alone, together, overrun):
    """The groups ``order`` through the macro step (``advance_group``) by ``lanes`` threads, each
    taking the next group in that order as it comes free (a dynamic schedule: the groups' work is
    hard to foresee); each group's status code into ``codes``."""
    taken = np.zeros(1, dtype=np.int64)
    _advance_taken(taken, order, lanes, codes, t, t_next, grouping, swarm, kept, alone, together, overrun)


@kernel(parallel=True)
def _advance_taken(taken, order, lanes, codes, t, t_next, grouping, swarm, kept, alone, together, overrun):
    """``advance_groups`` with the shared count of the groups taken (``orelift.swarm.work_queue``;
    made by the caller: numba does not see that ``take_next`` writes it)."""
    for _ in prange(lanes):
        while True:
            r = take_next(taken)
            if r >= order.shape[0]:
                break
            g = order[r]
            codes[g] = advance_group(g, t, t_next, grouping, swarm, kept, alone, together, overrun)


@kernel(parallel=True)
def first_stage_all(t, swarm):
    """Every particle's first stage at t afresh (``orelift.swarm.cluster.own_stepper_first_stage``)."""
    for i in prange(swarm.work.shape[0]):
        own_stepper_first_stage(t, i, swarm)


@kernel(parallel=True)
def walk_all(t, states, p_all, o, motion, walk):
    """Every particle's random walk drawn over one shared interval from t, the shortest any of
    them asks for (``orelift.core.dispersion``); returns the interval's end."""
    n = states.shape[0]
    wanted = np.empty(n)
    for i in prange(n):
        wanted[i] = next_interval(t, states[i], p_all[i], o[0], motion, walk[i])
    dt = wanted.min()
    for i in prange(n):
        refresh(t, dt, states[i], p_all[i], o[0], motion, walk[i])
    return t + dt


@kernel
def states_at(t, swarm, now):
    """Every particle's state at t into ``now``: its stepper's, or on the dense output of its
    pending step, one run past t (``orelift.core.integrator.pending_state``)."""
    for i in range(now.shape[0]):
        pending_state(t, swarm.work[i], swarm.k[i], swarm.st[i], now[i])


@kernel
def rewind_all(t, swarm):
    """Every particle's pending step cut back at t (``orelift.swarm.cluster.own_stepper_rewind``)."""
    for i in range(swarm.work.shape[0]):
        own_stepper_rewind(t, i, swarm)


@kernel
def all_ok(codes):
    """Whether every group's status code is OK."""
    for c in codes:
        if c != status.OK:
            return False
    return True


@kernel
def _candidates(pos, radii, half_width, length, skin, listed):
    """The pairs within ``skin`` (``orelift.swarm.neighbours.neighbour_pairs``), read from the
    neighbour list ``listed`` (its pairs, the positions and the skin they were found with; skin 0:
    none yet), which is found anew with LIST_MARGIN more skin where the particles have drifted too
    far for it. Returns the pairs and the list."""
    _, listed_pos, list_skin = listed
    widest = 0.99 * (0.5 * length - 2.0 * radii.max())  # the nearest image the only one in reach
    wanted = min(skin + LIST_MARGIN * 2.0 * radii.min(), widest)
    if wanted <= skin:
        return neighbour_pairs(pos, radii, half_width, length, skin), listed
    if list_skin == 0.0 or 2.0 * largest_drift(pos, listed_pos, length) + skin >= 0.999 * list_skin:
        listed = (neighbour_pairs(pos, radii, half_width, length, wanted), pos.copy(), wanted)
    return pairs_within(listed[0], pos, radii, length, skin), listed


@kernel
def _macro_step_pairs(t, dt, swarm, settings, now, pos, listed):
    """The macro step from t, at most dt, and the neighbour pairs its groups are made of: short
    enough that the skin it needs stays below ``skin_fraction`` of the smallest diameter, halved
    (down to MIN_MACRO_FRACTION) while a group joins more than ``max_group`` contact clusters.
    The candidates come from the neighbour list ``listed`` (``_candidates``). Returns (dt, the
    candidate pairs within the skin, those that may touch within dt, which of those overlap now,
    how many contacts are missed: overlapping without a record, the neighbour list)."""
    n = swarm.work.shape[0]
    d_min = 2.0 * swarm.radii.min()
    dt = min(dt, settings.macro_step)
    v_bound = relative_speed_bound(t, dt, swarm, now, pos)
    dt = min(dt, settings.skin_fraction * d_min / (4.0 * v_bound))
    skin = 4.0 * v_bound * dt  # two particles closing at twice the bound, with a factor 2 to spare
    candidates, listed = _candidates(pos, swarm.radii, settings.pipe_radius, swarm.length, skin, listed)
    terms = reach_terms(candidates, t, swarm, now)
    pairs, touching = reachable_pairs(candidates, dt, terms)
    while (
        dt > MIN_MACRO_FRACTION * settings.macro_step
        and most_clusters_in_a_group(n, pairs, touching) > settings.max_group
    ):
        dt *= 0.5  # shorter macro steps split the groups, not the clusters held by contacts
        pairs, touching = reachable_pairs(candidates, dt, terms)
    open_from, pair_events = swarm.open_from, swarm.pair_events
    for i in range(n):
        while open_from[i] < swarm.n_pair_events[i] and not math.isnan(pair_events[i, open_from[i]].t_end):
            open_from[i] += 1
    missed = unresolved_contacts(candidates, swarm, now).shape[0]
    return dt, candidates, pairs, touching, missed, listed


@kernel
def _redo_unresolved(
    t,
    t_next,
    candidates,
    pairs,
    grouping,
    codes,
    kept,
    swarm,
    alone,
    overrun,
    now,
    lanes,
):
    """Redo, as one group held together, the groups of each contact found at the macro step's
    end that no group resolved, from the macro step's start (``orelift.swarm.rollback``), until
    none is left or none can be redone so; ``now`` receives the states at its end
    (``states_at``); ``lanes`` threads share them. Returns (the groups, their codes, how many
    contacts were redone)."""
    n = swarm.work.shape[0]
    redone = 0
    held = np.zeros(n, dtype=np.bool_)  # redone with its group held together
    while all_ok(codes):
        states_at(t_next, swarm, now)
        unresolved, new_pairs = redoable(unresolved_contacts(candidates, swarm, now), pairs, held, n)
        if unresolved.shape[0] == 0:
            break
        redo = np.zeros(grouping.first.shape[0] - 1, dtype=np.bool_)
        for q in range(unresolved.shape[0]):
            redo[grouping.group[unresolved[q, 0]]] = redo[grouping.group[unresolved[q, 1]]] = True
        back = np.zeros(n, dtype=np.bool_)
        for i in range(n):
            back[i] = redo[grouping.group[i]]
        restore_marked(back, kept, swarm, alone)
        pairs = np.concatenate((pairs, new_pairs))
        grouping = group_pairs(n, pairs)
        again = np.unique(grouping.group[back])
        codes = np.zeros(grouping.first.shape[0] - 1, dtype=np.int64)
        advance_groups(again, lanes, codes, t, t_next, grouping, swarm, kept, alone, True, overrun)
        held |= back
        redone += unresolved.shape[0]
    return grouping, codes, redone


@kernel
def _tally(grouping, codes, counters, steps_before, alone, missed, redone, diagnostics):
    """The macro step's groups, their steps and its missed and redone contacts into the run's
    ``diagnostics``."""
    first, order = grouping.first, grouping.order
    for g in range(codes.shape[0]):
        size = first[g + 1] - first[g]
        if size > 1:
            for i in order[first[g] : first[g + 1]]:
                diagnostics[D_GROUP_STEPS] += counters[i, C_STEPS] - steps_before[i] - alone[i]
            diagnostics[D_GROUPS] += 1
            diagnostics[D_GROUPED_PARTICLES] += size
            diagnostics[D_LARGEST_GROUP] = max(diagnostics[D_LARGEST_GROUP], size)
    diagnostics[D_MACRO_STEPS] += 1
    diagnostics[D_MISSED_CONTACTS] += missed
    diagnostics[D_REDONE_CONTACTS] += redone


@kernel
def _section_update(t, t_voidage, swarm, settings, now, pos, z, volumes, rho_solid, diagnostics):
    """At the run's end, the contacts its last macro step missed (the others are found by the next
    step's search); else, where the held local voidage is due (every macro_step), each particle's
    voidage and buoyancy density afresh (``set_voidage``), the pending steps cut back at t
    (``rewind_all``: they ran on with the voidage before). ``now``: the states at t. Returns
    (the next voidage update, whether the particles' parameters changed)."""
    length = swarm.length
    for i in range(now.shape[0]):
        y = now[i]
        xc, yc, _, _, _, _ = axis(t, y[2], swarm.motion)
        pos[i, 0], pos[i, 1], pos[i, 2] = y[0] - xc, y[1] - yc, y[2] - length * math.floor(y[2] / length)
        z[i] = y[2]
    if t >= settings.t_end:
        overlapping = neighbour_pairs(pos, swarm.radii, settings.pipe_radius, length, 0.0)
        diagnostics[D_MISSED_CONTACTS] += unresolved_contacts(overlapping, swarm, now).shape[0]
        return t_voidage, False
    rewind_all(t, swarm)
    eps = local_voidage(z, volumes, settings.pipe_radius, length, settings.slab)
    set_voidage(eps, rho_solid, settings.voidage_on, settings.mixture_buoyancy, swarm.p_all)
    return t + settings.macro_step, True


@kernel
def run_swarm(y0, swarm, settings, clock, diagnostics, walk, flow, resume):
    """Integrate the swarm (``orelift.swarm.state.Swarm``, row i of ``y0`` particle i's start) from
    ``clock[0]`` (0, or with ``resume`` where a run stopped for room or paused) to
    ``settings.t_end``, pausing at the end of the first macro step that reaches ``clock[3]`` (a
    checkpoint: the macro steps are those of the run without the pause, which ``resume``
    continues bit for bit). Each macro step (``_macro_step_pairs``) advances every group of the
    neighbour pairs that may touch within it (``advance_group``), the groups shared between
    ``settings.lanes`` threads (``advance_groups``); a contact found at its end that no group
    resolved puts the groups of its pair back to be redone as one (``_redo_unresolved``). A
    macro step that fills a particle's contact records is put back whole and the run returns
    EVENT_OVERFLOW with ``clock`` (the time, the next voidage update, the next walk) set to go on
    from there once the records have room. With ``settings.voidage_on`` each particle's
    p.voidage follows the local solids fraction and with ``mixture_buoyancy`` its p.rho_buoy the
    mixture's density, held for a macro step (the caller sets them for t = 0). With turbulent
    dispersion each particle's random walk (row i of ``walk``, its stream i) is drawn for all at
    once over intervals that end macro steps (``walk_all``). With ``flow``
    (``orelift.swarm.section.SectionFlow``) controlling the flux, the section's fluid velocity and pressure
    gradient follow the particles at every macro step's end (``flow_update``). Returns (status
    code, time reached); any other failure of a particle stops the run."""
    n = y0.shape[0]
    t_end = settings.t_end
    walking = swarm.o[0].dispersion != 0
    lone_walker = walking and n == 1
    flowing = flow.control[0] != FLOW_VELOCITY
    # a lone particle's last step runs on past the macro step's end (its state there from the
    # dense output) unless the fluid it sees changes at every macro step or the history commits
    running_on = n > 1 and not walking and not flowing and swarm.o[0].history == 0
    section_held = n > 1 and (settings.voidage_on or settings.mixture_buoyancy)
    if flowing and not resume:
        flow_update(True, 0.0, y0, swarm, settings.pipe_radius, settings.slab, flow)
    if walking and not resume:
        for i in range(n):
            walk_start(walk[i], i, swarm.o[0])
        clock[2] = walk_all(0.0, y0, swarm.p_all, swarm.o, swarm.motion, walk)
    if not resume:
        start_all(y0, swarm)
    volumes = np.empty(n)
    solid_mass = solid_volume = 0.0
    for i in range(n):
        volumes[i] = math.pi / 6.0 * swarm.p_all[i].dp ** 3
        solid_mass += swarm.p_all[i].rho_p * volumes[i]
        solid_volume += volumes[i]
    rho_solid = solid_mass / solid_volume
    pos = np.empty((n, 3))
    listed = (np.zeros((0, 2), dtype=np.int64), np.empty((n, 3)), 0.0)  # no neighbour list yet
    z = np.empty(n)
    now = np.empty((n, swarm.work.shape[2]))  # the states at t (``states_at``)
    states_at(clock[0], swarm, now)
    saved = np.empty((n, snapshot_width(swarm)))
    steps_before = np.empty(n, dtype=np.int64)
    alone = np.zeros(n, dtype=np.int64)  # steps taken alone by members split off from their group
    t, t_voidage, t_walk = clock[0], clock[1], clock[2]  # the local voidage is held for swarm.macro_step
    code = status.OK
    while t < t_end and code == status.OK:
        dt = t_end - t
        if walking:
            dt = min(dt, t_walk - t)
        candidates = pairs = np.zeros((0, 2), dtype=np.int64)
        touching = np.zeros(0, dtype=np.bool_)
        missed = 0
        if n > 1:
            dt, candidates, pairs, touching, missed, listed = _macro_step_pairs(
                t, dt, swarm, settings, now, pos, listed
            )
        t_next = t + dt if t + dt < t_end else t_end
        if walking and t_walk - t_next <= 1e-12 * t_walk:  # the macro step ends the walk's interval
            t_next = min(t_walk, t_end)
        if lone_walker:  # its interval ends at a step's end, as the single particle's does
            swarm.st[0].soft = interval_slack(t, t_next, t_end)
        overrun = 0.0  # how far a lone particle's step may run on past t_next
        if running_on and t_next < t_end:
            overrun = min(t_end, t_next + RUN_ON * settings.macro_step)
        pair_first_saved = pair_rows_first(swarm.open_from, swarm.n_pair_events)
        kept = (saved, np.empty(pair_first_saved[n], dtype=PAIR_RECORD_TYPE), pair_first_saved, steps_before)
        grouping = group_pairs(n, pairs)
        codes = np.zeros(grouping.first.shape[0] - 1, dtype=np.int64)
        costs = group_costs(grouping.first, grouping.order, grouping.group, pairs, touching, swarm.st)
        by_cost = np.argsort(-costs, kind="mergesort")  # the largest first (Graham 1969)
        advance_groups(
            by_cost, settings.lanes, codes, t, t_next, grouping, swarm, kept, alone, False, overrun
        )
        grouping, codes, redone = _redo_unresolved(
            t, t_next, candidates, pairs, grouping, codes, kept, swarm, alone, overrun, now, settings.lanes
        )
        for g in range(codes.shape[0]):
            if codes[g] != status.OK and code == status.OK:
                code = codes[g]
        if code == status.EVENT_OVERFLOW:  # the whole macro step back, for the caller to make room
            restore_marked(np.ones(n, dtype=np.bool_), kept, swarm, alone)
            break
        _tally(grouping, codes, swarm.counters, steps_before, alone, missed, redone, diagnostics)
        t = t_next
        if lone_walker:
            t = swarm.st[0].t
            t_walk = min(t_walk, t)
        fresh = False  # the particles' values in p_all changed: their first stages afresh
        if n > 1 and (t >= t_end or (t >= t_voidage and section_held)):
            t_voidage, fresh = _section_update(
                t, t_voidage, swarm, settings, now, pos, z, volumes, rho_solid, diagnostics
            )
        if flowing:
            flow_update(False, t, swarm.work[:, W_STATE], swarm, settings.pipe_radius, settings.slab, flow)
            fresh = True
        if walking and t_walk <= t < t_end:
            t_walk = walk_all(t, swarm.work[:, W_STATE], swarm.p_all, swarm.o, swarm.motion, walk)
            fresh = True
        if fresh and t < t_end:
            first_stage_all(t, swarm)  # with the new values
        if t >= clock[3]:
            break
    clock[0], clock[1], clock[2] = t, t_voidage, t_walk
    return code, t
