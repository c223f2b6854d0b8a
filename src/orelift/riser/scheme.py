"""The compiled finite-volume scheme of the riser's solids conservation law (docs/riser.md §2).

dc/dt + df(c, t)/dz = 0 with the drift flux f = c (j_m(t) - eps w(c)), eps = 1 - c (Wallis 1969),
on cells of size dz: Godunov's flux for a scalar law, exact for a non-convex f through the min/max
of f over the interval between the two edge states (LeVeque 2002, §16.1), evaluated with the
extrema of f located once per pump flux; MUSCL reconstruction limited by minmod or van Leer
(LeVeque 2002, §6.9-6.12) and SSP-RK2 (Heun) time stepping (Gottlieb & Shu 1998), dt from the CFL
condition on the largest |f'| over [0, c_max].

Boundaries: at the foot the solids enter at the feed's flux (solids that fall to the foot stay:
it is closed to them but for the feed); at the top clear water lies above (Godunov's flux against
c = 0: the solids leave, nothing comes back in). The packing limit is a capacity on the face
fluxes: where a forward-Euler stage would take a cell above c_max, the fluxes bringing solids into
it are cut in proportion until it is exactly packed, so that the solids pile up where they are
stopped (a bed on the foot, a plug behind a packed cell; Kynch 1952 with a flux that vanishes in
the packed bed, Bürger et al. 2000). Every change is a face flux: the solids' mass is conserved to
rounding.

The slip law reaches the kernel as (law, work): ``LAW_RICHARDSON_ZAKI`` with work = [v_t, n]
(eps w = v_t eps^n, Richardson & Zaki 1954) or ``LAW_TABLE`` with work = [n, c_1..c_n, w_1..w_n]:
the table's slip at the current j_m, linear in c (``orelift.riser.closure``). A riser whose
vibration differs along it has one flux function per vibration level, each cell its level; a face
between cells of two levels takes the Engquist-Osher flux for a flux discontinuous in z,
f_L^+(u_l) + f_R^-(u_r) with f^+(u) = int_0^u max(f', 0) and f^- = f - f^+ (Buerger, Karlsen &
Towers 2009), which keeps the steady state f_L(c_L) = f_R(c_R) across it.
"""

from __future__ import annotations

import math

import numpy as np

from orelift._jit import kernel

LAW_RICHARDSON_ZAKI, LAW_TABLE = 0, 1
LIMITER_MINMOD, LIMITER_VAN_LEER = 0, 1
N_SCAN = 256  # samples of f over [0, c_top] to find its extrema
MAX_EXTREMA = 8
PACKED_TOL = 1e-9  # a cell within this of c_max is packed
RELEASE_TOL = 1e-6  # a packed cell is released below c_max - RELEASE_TOL
STATUS_OK, STATUS_CLOSURE_RANGE = 0, 1


@kernel
def eps_slip(law, work, c):
    """eps w(c) at the pump flux ``work`` was made for [m/s]."""
    if law == LAW_RICHARDSON_ZAKI:
        return work[0] * (1.0 - c) ** work[1]
    n = int(work[0])
    cs = work[1 : n + 1]
    ws = work[n + 1 : 2 * n + 1]
    if c <= cs[0]:
        w = ws[0]
    elif c >= cs[n - 1]:
        w = ws[n - 1]
    else:
        lo, hi = 0, n - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if cs[mid] <= c:
                lo = mid
            else:
                hi = mid
        s = (c - cs[lo]) / (cs[hi] - cs[lo])
        w = ws[lo] + s * (ws[hi] - ws[lo])
    return (1.0 - c) * w


@kernel
def flux(law, work, c, j):
    """The drift flux f = c (j_m - eps w(c)) [m/s]."""
    return c * (j - eps_slip(law, work, c))


@kernel
def _refine(law, work, j, a, b, sign):
    """The extremum of f on [a, b] (a minimum for sign = 1, a maximum for -1) by golden section."""
    g = 0.5 * (math.sqrt(5.0) - 1.0)
    x1 = b - g * (b - a)
    x2 = a + g * (b - a)
    f1 = sign * flux(law, work, x1, j)
    f2 = sign * flux(law, work, x2, j)
    for _ in range(200):
        if b - a < 1e-13:
            break
        if f1 < f2:
            b, x2, f2 = x2, x1, f1
            x1 = b - g * (b - a)
            f1 = sign * flux(law, work, x1, j)
        else:
            a, x1, f1 = x1, x2, f2
            x2 = a + g * (b - a)
            f2 = sign * flux(law, work, x2, j)
    return 0.5 * (a + b)


@kernel
def prepare(law, work, j, c_top, ext, fext, dirs, chords):
    """The extrema of f(., j) inside (0, c_top), ascending, into ``ext`` with their values
    ``fext``, the direction (+1 rising, -1 falling) of each monotone piece between them into
    ``dirs``, and |f'| on the N_SCAN intervals of [0, c_top] into ``chords`` (the chord slopes; at
    the two ends the end slope where it is larger); returns the number of extrema."""
    h = c_top / N_SCAN
    m = 0
    f_prev = flux(law, work, 0.0, j)
    f_here = flux(law, work, h, j)
    chords[0] = abs(f_here - f_prev) / h
    for k in range(1, N_SCAN):
        f_next = flux(law, work, (k + 1) * h, j)
        chords[k] = abs(f_next - f_here) / h
        lower = f_here < f_prev and f_here <= f_next
        upper = f_here > f_prev and f_here >= f_next
        if (lower or upper) and m < MAX_EXTREMA:
            e = _refine(law, work, j, (k - 1) * h, (k + 1) * h, 1.0 if lower else -1.0)
            ext[m] = e
            fext[m] = flux(law, work, e, j)
            dirs[m] = -1.0 if lower else 1.0  # the piece before a minimum falls
            m += 1
        f_prev, f_here = f_here, f_next
    d = 1e-7 * c_top  # where the chords fall short of a convex or concave end
    chords[0] = max(chords[0], abs(flux(law, work, d, j) - flux(law, work, 0.0, j)) / d)
    last = abs(flux(law, work, c_top, j) - flux(law, work, c_top - d, j)) / d
    chords[N_SCAN - 1] = max(chords[N_SCAN - 1], last)
    if m == 0:
        dirs[0] = 1.0 if flux(law, work, c_top, j) >= flux(law, work, 0.0, j) else -1.0
    else:
        dirs[m] = -dirs[m - 1]
    return m


@kernel
def wave_speed(chords, c_top, lo, hi):
    """The largest |f'| over the states [lo, hi] (the chords of the scan intervals they touch and
    of one interval either side)."""
    h = c_top / N_SCAN
    k0 = max(0, int(lo / h) - 1)
    k1 = min(N_SCAN - 1, int(hi / h) + 1)
    a = 0.0
    for k in range(k0, k1 + 1):
        a = max(a, chords[k])
    return a


@kernel(inline="always")
def godunov(ul, ur, j, law, work, ext, fext, dirs, m):
    """Godunov's flux: min of f over [ul, ur] if ul <= ur, else max over [ur, ul] (Osher 1984);
    upwind when the interval lies on one monotone piece of f."""
    a, b = min(ul, ur), max(ul, ur)
    pa = 0
    while pa < m and ext[pa] <= a:
        pa += 1
    pb = pa
    while pb < m and ext[pb] < b:
        pb += 1
    if pa == pb:
        return flux(law, work, ul if dirs[pa] > 0 else ur, j)
    fa = flux(law, work, a, j)
    fb = flux(law, work, b, j)
    if ul <= ur:
        r = min(fa, fb)
        for k in range(pa, pb):
            r = min(r, fext[k])
    else:
        r = max(fa, fb)
        for k in range(pa, pb):
            r = max(r, fext[k])
    return r


@kernel(inline="always")
def rising_part(u, j, law, work, ext, fext, dirs, m):
    """f^+(u) = int_0^u max(f', 0): the rises of f over [0, u], piece by piece between its extrema
    (f(0) = 0)."""
    total = 0.0
    fa = 0.0
    for p in range(m + 1):
        last = p == m or ext[p] >= u
        fb = flux(law, work, u, j) if last else fext[p]
        if dirs[p] > 0.0:
            total += fb - fa
        if last:
            break
        fa = fb
    return total


@kernel
def _slope(limiter, dl, dr):
    if limiter == LIMITER_MINMOD:
        if dl * dr <= 0.0:
            return 0.0
        return dl if abs(dl) < abs(dr) else dr
    if dl * dr <= 0.0:  # van Leer: harmonic mean of the one-sided differences
        return 0.0
    return 2.0 * dl * dr / (dl + dr)


@kernel
def face_fluxes(c, order, limiter, j, q_in, law, works, exts, fexts, dirss, ms, level, slopes, F):
    """The n + 1 face fluxes of state ``c``: the feed q_in at the foot, Godunov's flux of the MUSCL
    edge states inside (piecewise constant for order 1; the end cells and those beside a change of
    level unsloped), Godunov's flux against clear water at the top; cell i's flux function is
    that of its ``level`` (a face between two levels: the Engquist-Osher flux
    f_L^+(u_l) + f_R^-(u_r))."""
    n = c.shape[0]
    slopes[0] = 0.0
    slopes[n - 1] = 0.0
    uniform = ms.shape[0] == 1
    if order == 2:  # first order beside a change of level: the steady state across it is kept
        for i in range(1, n - 1):
            if uniform or (level[i - 1] == level[i] and level[i + 1] == level[i]):
                slopes[i] = _slope(limiter, c[i] - c[i - 1], c[i + 1] - c[i])
            else:
                slopes[i] = 0.0
    else:
        for i in range(1, n - 1):
            slopes[i] = 0.0
    F[0] = q_in
    rising = True
    for lv in range(ms.shape[0]):
        rising = rising and ms[lv] == 0 and dirss[lv, 0] > 0.0
    if rising and uniform:  # the flux rises over [0, c_top]: upwind from below (the lifting riser)
        work = works[0]
        for i in range(1, n + 1):
            F[i] = flux(law, work, c[i - 1] + 0.5 * slopes[i - 1], j)
        return
    if rising:  # so does every level's
        for i in range(1, n + 1):
            F[i] = flux(law, works[level[i - 1]], c[i - 1] + 0.5 * slopes[i - 1], j)
        return
    for i in range(1, n + 1):
        a = level[i - 1]
        b = level[i] if i < n else a
        ul = c[i - 1] + 0.5 * slopes[i - 1]
        ur = c[i] - 0.5 * slopes[i] if i < n else 0.0
        if a == b:
            F[i] = godunov(ul, ur, j, law, works[a], exts[a], fexts[a], dirss[a], ms[a])
        else:
            up = rising_part(ul, j, law, works[a], exts[a], fexts[a], dirss[a], ms[a])
            down = flux(law, works[b], ur, j)
            F[i] = up + down - rising_part(ur, j, law, works[b], exts[b], fexts[b], dirss[b], ms[b])


@kernel
def pack_limit(c, F, lam, c_max):
    """Cut the fluxes into cells that a forward-Euler stage c + lam (F_i - F_i+1) would take above
    c_max, in proportion between the two sides, until none would (alternating sweeps up and down:
    a cut flux fills the neighbour it came from). Returns the number of cuts."""
    n = c.shape[0]
    cuts = 0
    for sweep in range(2 * n + 2):
        changed = False
        up = sweep % 2 == 0
        for k in range(n):
            i = k if up else n - 1 - k
            new = c[i] + lam * (F[i] - F[i + 1])
            if new > c_max + 1e-13:
                below = max(F[i], 0.0)
                above = max(-F[i + 1], 0.0)
                total = below + above
                if total <= 0.0:
                    continue
                frac = min(1.0, (new - c_max) / (lam * total))
                F[i] -= frac * below
                F[i + 1] += frac * above
                cuts += 1
                changed = True
        if not changed:
            break
    return cuts


@kernel
def _prepared(law, table, j, c_top, work, ext, fext, dirs, chords):
    """Fill ``work`` for the pump flux j (a table's slip interpolated to j) and locate the extrema."""
    if law == LAW_TABLE:
        # table = [nc, nj, c_1..c_nc, j_1..j_nj, w (nc x nj, c-major)]
        nc, nj = int(table[0]), int(table[1])
        cs = table[2 : 2 + nc]
        js = table[2 + nc : 2 + nc + nj]
        ws = table[2 + nc + nj :]
        if nj == 1 or j <= js[0]:
            lo, s = 0, 0.0
        elif j >= js[nj - 1]:
            lo, s = nj - 2, 1.0
        else:
            lo = 0
            while js[lo + 1] < j:
                lo += 1
            s = (j - js[lo]) / (js[lo + 1] - js[lo])
        work[0] = nc
        for k in range(nc):
            work[1 + k] = cs[k]
            w0 = ws[k * nj + lo]
            w1 = ws[k * nj + min(lo + 1, nj - 1)]
            work[1 + nc + k] = w0 + s * (w1 - w0)
    else:
        work[0] = table[0]
        work[1] = table[1]
    return prepare(law, work, j, c_top, ext, fext, dirs, chords)


@kernel
def _prepared_levels(law, tables, j, c_top, works, exts, fexts, dirss, chordss, ms):
    """``_prepared`` for every vibration level (the rows of ``tables``)."""
    for lv in range(tables.shape[0]):
        ms[lv] = _prepared(law, tables[lv], j, c_top, works[lv], exts[lv], fexts[lv], dirss[lv], chordss[lv])


@kernel
def _wave_speed_levels(chordss, c_top, lo, hi):
    """The largest |f'| over the states [lo, hi] of every level's flux."""
    a = 0.0
    for lv in range(chordss.shape[0]):
        a = max(a, wave_speed(chordss[lv], c_top, lo, hi))
    return a


@kernel
def solve(
    c,
    dz,
    t_out,
    pump_t,
    pump_j,
    feed_t,
    feed_q,
    law,
    tables,
    level,
    c_max,
    c_top,
    order,
    limiter,
    cfl,
    max_events,
):
    """March ``c`` (cell averages, foot first, changed in place) from t = 0 through the output times
    ``t_out`` (t_out[0] = 0). Pump flux j_m and feed flux q (solids volume per pipe area and time)
    are piecewise linear in time. Cell i's flux is that of row level[i] of ``tables`` (the
    closure's table at each vibration level; one row when the riser vibrates alike along its
    length). States above ``c_top`` (a table's largest c, when below c_max)
    stop the run with STATUS_CLOSURE_RANGE.

    Returns (status, samples filled (all but after a stop: the last is then the state at the
    stop), samples (len(t_out), n), cumulative feed, outflow and refused feed at the samples [m of
    solids volume per pipe area], events (time, cell, kind: 1 packed, 0 released; the first
    ``max_events``), number of events, steps, flux cuts, stop (time, cell))."""
    n = c.shape[0]
    n_out = t_out.shape[0]
    samples = np.full((n_out, n), np.nan)
    fed = np.full(n_out, np.nan)
    out = np.full(n_out, np.nan)
    refused = np.full(n_out, np.nan)
    events = np.zeros((max_events, 3))
    n_ev = 0
    packed = np.zeros(n, dtype=np.bool_)
    levels = tables.shape[0]
    work0 = np.zeros((levels, max(2, tables.shape[1])))
    work1 = np.zeros((levels, max(2, tables.shape[1])))
    ext0, fext0 = np.zeros((levels, MAX_EXTREMA)), np.zeros((levels, MAX_EXTREMA))
    ext1, fext1 = np.zeros((levels, MAX_EXTREMA)), np.zeros((levels, MAX_EXTREMA))
    dirs0, dirs1 = np.zeros((levels, MAX_EXTREMA + 1)), np.zeros((levels, MAX_EXTREMA + 1))
    chords0, chords1 = np.zeros((levels, N_SCAN)), np.zeros((levels, N_SCAN))
    m0, m1 = np.zeros(levels, dtype=np.int64), np.zeros(levels, dtype=np.int64)
    slopes = np.zeros(n)
    F = np.zeros(n + 1)
    c1 = np.zeros(n)
    c2 = np.zeros(n)
    for i in range(n):
        if c[i] >= c_max - PACKED_TOL:
            packed[i] = True
    samples[0, :] = c
    fed[0] = out[0] = refused[0] = 0.0
    cum_in = cum_out = cum_ref = 0.0
    t = 0.0
    k_out = 1
    steps = 0
    cuts = 0
    status = STATUS_OK
    stop_t, stop_cell = np.nan, -1.0
    j_last = np.nan
    t_end = t_out[n_out - 1]
    while k_out < n_out:
        j0 = np.interp(t, pump_t, pump_j)
        if j0 == j_last:  # the previous step's second stage was made for this flux
            work0[:] = work1
            ext0[:], fext0[:], dirs0[:], chords0[:] = ext1, fext1, dirs1, chords1
            m0[:] = m1
        else:
            _prepared_levels(law, tables, j0, c_top, work0, ext0, fext0, dirs0, chords0, m0)
        lo, hi = c.min(), c.max()
        a0 = _wave_speed_levels(chords0, c_top, lo, hi)
        dt = cfl * dz / max(a0, 1e-12)
        j1 = np.interp(t + dt, pump_t, pump_j)
        if j1 == j0:
            work1[:] = work0
            ext1[:], fext1[:], dirs1[:], chords1[:] = ext0, fext0, dirs0, chords0
            m1[:] = m0
        else:  # the CFL condition for the faster of the two stages' fluxes
            _prepared_levels(law, tables, j1, c_top, work1, ext1, fext1, dirs1, chords1, m1)
            a1 = _wave_speed_levels(chords1, c_top, lo, hi)
            if a1 > a0:
                dt = cfl * dz / a1
        t_next = t_out[k_out]
        hit = t + dt >= t_next - 1e-12 * max(t_end, 1.0)
        if hit:
            dt = t_next - t
        j1_now = np.interp(t + dt, pump_t, pump_j)
        if j1_now != j1:
            j1 = j1_now
            _prepared_levels(law, tables, j1, c_top, work1, ext1, fext1, dirs1, chords1, m1)
        j_last = j1
        lam = dt / dz
        # stage 1: forward Euler at t
        q0 = np.interp(t, feed_t, feed_q)
        face_fluxes(c, order, limiter, j0, q0, law, work0, ext0, fext0, dirs0, m0, level, slopes, F)
        cuts += pack_limit(c, F, lam, c_max)
        in1, out1, ref1 = F[0], F[n], q0 - F[0]
        for i in range(n):
            c1[i] = c[i] + lam * (F[i] - F[i + 1])
        # stage 2: forward Euler at t + dt from the first stage, averaged with the start
        q1 = np.interp(t + dt, feed_t, feed_q)
        face_fluxes(c1, order, limiter, j1, q1, law, work1, ext1, fext1, dirs1, m1, level, slopes, F)
        cuts += pack_limit(c1, F, lam, c_max)
        for i in range(n):
            c2[i] = c1[i] + lam * (F[i] - F[i + 1])
            c[i] = 0.5 * (c[i] + c2[i])
        cum_in += 0.5 * dt * (in1 + F[0])
        cum_out += 0.5 * dt * (out1 + F[n])
        cum_ref += 0.5 * dt * (ref1 + q1 - F[0])
        t = t_next if hit else t + dt
        steps += 1
        for i in range(n):
            if c[i] > c_top + 1e-12 and status == STATUS_OK:
                status = STATUS_CLOSURE_RANGE
                stop_t, stop_cell = t, float(i)
            if not packed[i] and c[i] >= c_max - PACKED_TOL:
                packed[i] = True
                if n_ev < max_events:
                    events[n_ev, 0], events[n_ev, 1], events[n_ev, 2] = t, i, 1.0
                n_ev += 1
            elif packed[i] and c[i] < c_max - RELEASE_TOL:
                packed[i] = False
                if n_ev < max_events:
                    events[n_ev, 0], events[n_ev, 1], events[n_ev, 2] = t, i, 0.0
                n_ev += 1
        if hit or status != STATUS_OK:
            samples[k_out, :] = c
            fed[k_out], out[k_out], refused[k_out] = cum_in, cum_out, cum_ref
            k_out += 1
        if status != STATUS_OK:
            break
    return status, k_out, samples, fed, out, refused, events, n_ev, steps, cuts, stop_t, stop_cell
