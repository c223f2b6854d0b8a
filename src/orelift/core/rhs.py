"""Right-hand side of the equation of motion (1)/(2): the undisturbed flow at the particle centre,
every force term, and the wall contact, assembled from the physics modules.
"""

import math

import numpy as np

from orelift._jit import kernel
from orelift.core.geometry import axis, fluid, fluid_at, wall, wall_at
from orelift.core.params import (
    CH_MICHAELIDES_ROIG,
    N_STATE,
    N_STATE_SPIN,
    N_TERMS,
    S_FLUCTUATION,
    S_HISTORY,
    S_SPIN,
    T_ADDED_MASS,
    T_CONTACT,
    T_DRAG,
    T_GRAVITY,
    T_HISTORY,
    T_LIFT,
    T_PRESSURE,
    T_SPIN_LIFT,
    own_options,
    own_params,
)
from orelift.physics.contact import contact_force
from orelift.physics.drag import drag_factor_walls
from orelift.physics.history import (
    HS_G,
    HS_W0,
    N_HS,
    history_integral,
    mei_adrian_beta,
    mei_adrian_kernel,
    michaelides_roig,
)
from orelift.physics.lift import saffman_mei_coefficient
from orelift.physics.rotation import SPHERE_INERTIA, fluid_torque, rolling_torque, spin_lift
from orelift.physics.voidage import VOIDAGE_DI_FELICE, VOIDAGE_NONE, di_felice_exponent

# the rolling resistance torque is regularised below this rolling spin [rad/s]
ROLLING_OMEGA_0 = 1e-3


@kernel(inline="always")
def overlap(t, y, p, o, motion):
    """Overlap (20) with the wall; > 0 in contact."""
    return wall(t, y, p, o, motion)[0]


@kernel(inline="always")
def _fluid_forces(t, y, xc, yc, vcx, vcy, acx, acy, rho, mu, dp, vol, rotating, p, o, terms, hist, hs):
    """The fluid's forces of eq. 1 into their rows of ``terms``, the others zero: drag with the
    wall factors (eqs. 3-6) or in the suspension's voidage, Saffman-Mei lift (eqs. 7-10), the
    pressure gradient, gravity with buoyancy, the history force (C_H of eq. 11), and with
    rotation the spin lift. Returns the fluid velocity (ux, uy), the offset from the axis
    (dx, dy), the shear du_z/dr / r (g), the fluid's lateral acceleration (acx, acy) and the
    viscous torque."""
    tx = ty = tz = 0.0
    ux, uy, uz, dx, dy, g, lap, acx, acy = fluid_at(y, xc, yc, vcx, vcy, acx, acy, p, o)
    if o.dispersion:  # the fluctuation seen enters the slip, not the fluid's acceleration
        ux, uy, uz = ux + p.ut_x, uy + p.ut_y, uz + p.ut_z
    r = math.hypot(dx, dy)

    # slip w = u - v and the fluid derivatives (docs/model.md §1)
    wx = ux - y[3]
    wy = uy - y[4]
    wz = uz - y[5]
    slip = math.sqrt(wx * wx + wy * wy + wz * wz)
    curlx = g * dy  # curl u = (du_z/dy, -du_z/dx, 0), du_z/dx = g dx
    curly = -g * dx
    re_p = slip * (rho * dp / mu)  # parameter groups first: the divisions leave the critical path
    re_s = abs(g) * r * (rho * dp * dp / mu)

    terms[:, :] = 0.0
    c = 0.0
    if o.drag and o.voidage_law == VOIDAGE_NONE:
        c = 3.0 * math.pi * mu * dp * drag_factor_walls(o.drag_law, re_p, p.k, p.kf1, p.kf2)
    elif o.drag:  # in a suspension: eps^-chi F(eps w) (Di Felice 1994, physics/voidage)
        eps = p.voidage
        chi = di_felice_exponent(eps * re_p) if o.voidage_law == VOIDAGE_DI_FELICE else p.chi
        c = (
            3.0
            * math.pi
            * mu
            * dp
            * drag_factor_walls(o.drag_law, eps * re_p, p.k, p.kf1, p.kf2)
            * (eps ** (1.0 - chi))
        )
    if o.drag:
        terms[T_DRAG, 0] = c * wx
        terms[T_DRAG, 1] = c * wy
        terms[T_DRAG, 2] = c * wz
    if o.lift:
        c = 0.75 * vol * rho * saffman_mei_coefficient(re_p, re_s)  # pi d^3/8 = 3V/4
        terms[T_LIFT, 0] = -c * wz * curly  # c (w x curl u), curl u has no z component
        terms[T_LIFT, 1] = c * wz * curlx
        terms[T_LIFT, 2] = c * (wx * curly - wy * curlx)
    if o.pressure:
        terms[T_PRESSURE, 0] = rho * vol * acx
        terms[T_PRESSURE, 1] = rho * vol * acy
        terms[T_PRESSURE, 2] = -rho * vol * (mu / rho) * lap
    if o.gravity:
        terms[T_GRAVITY, 2] = -(p.rho_p - p.rho_buoy) * vol * p.g
    if o.history:
        history_force(t, wx, wy, wz, re_p, slip, p, o, hist, hs, terms[T_HISTORY])
    if rotating:  # spin relative to the fluid's, omega_p - curl u / 2 (docs/model.md §3.1)
        ox, oy, oz = y[9] - 0.5 * curlx, y[10] - 0.5 * curly, y[11]
        if o.drag:  # the viscous torque goes with the drag
            tx, ty, tz = fluid_torque(ox, oy, oz, dp, rho, mu)
        if o.spin_lift:
            terms[T_SPIN_LIFT, 0], terms[T_SPIN_LIFT, 1], terms[T_SPIN_LIFT, 2] = spin_lift(
                wx, wy, wz, ox, oy, oz, dp, rho, mu, o.spin_lift_law
            )
    return ux, uy, dx, dy, g, acx, acy, tx, ty, tz


@kernel(inline="always")
def force_terms(t, y, p, o, motion, in_contact, terms, dydt, hist, hs, fresh=True):
    """Fill ``terms`` (one row per term of ``orelift.core.params.TERMS``, in N) and the state
    derivative ``dydt``.

    The added-mass term's dv/dt is moved to the left (effective mass (rho_p + rho_f/2) V, eq. 2);
    its reported value is the full F_AM = -(rho_f V/2)(dv/dt - Du/Dt) at the resulting dv/dt.
    The contact force acts only while ``in_contact`` and the overlap is positive. ``hist``/``hs``
    are the history-force mode table and committed state (``orelift.physics.history``). With
    ``fresh`` False the fluid-force rows of ``terms`` are kept as they are (held from the last
    fresh call: ``solver.contact_fluid_forces = "held"``, docs/model.md §4) and only the contact
    force and the assembly are evaluated (not with rotation or the path derivative of F_AM).
    """
    rho, mu, dp = p.rho_f, p.mu_f, p.dp
    vol = math.pi / 6.0 * dp * dp * dp
    m_p = p.rho_p * vol

    xc, yc, vcx, vcy, acx, acy = axis(t, y[2], motion)
    rotating = o.rotation == 1
    tx = ty = tz = 0.0  # torque on the particle
    ux = uy = dx = dy = g = 0.0
    if fresh:
        ux, uy, dx, dy, g, acx, acy, tx, ty, tz = _fluid_forces(
            t, y, xc, yc, vcx, vcy, acx, acy, rho, mu, dp, vol, rotating, p, o, terms, hist, hs
        )
    else:  # the rows written below start from zero; the fluid rows stay
        for i in range(3):
            terms[T_CONTACT, i] = 0.0
            terms[T_ADDED_MASS, i] = 0.0

    dydt[6] = 0.0
    dydt[7] = 0.0
    dydt[8] = 0.0
    if o.contact and in_contact:
        delta, nx, ny, nz, vwx, vwy, vwz = wall_at(y, xc, yc, vcx, vcy, p, o)
        if delta > 0.0:
            rx, ry, rz = y[3] - vwx, y[4] - vwy, y[5] - vwz  # relative to the wall
            half = 0.5 * dp
            if rotating:  # the contact point's velocity: + omega x r_c, r_c = -(d/2) n
                rx -= half * (y[10] * nz - y[11] * ny)
                ry -= half * (y[11] * nx - y[9] * nz)
                rz -= half * (y[9] * ny - y[10] * nx)
            fx, fy, fz, dydt[6], dydt[7], dydt[8] = contact_force(
                delta,
                nx,
                ny,
                nz,
                rx,
                ry,
                rz,
                y[6],
                y[7],
                y[8],
                p.kn,
                p.kt0,
                p.cn,
                p.ct,
                p.m_damp,
                p.mu_c,
                o.clipped,
            )
            terms[T_CONTACT, 0] = fx
            terms[T_CONTACT, 1] = fy
            terms[T_CONTACT, 2] = fz
            if rotating:  # torque of the contact force at r_c, -(d/2) n x F, and rolling resistance
                tx -= half * (ny * fz - nz * fy)
                ty -= half * (nz * fx - nx * fz)
                tz -= half * (nx * fy - ny * fx)
                if p.mu_r > 0.0:
                    mx, my, mz = rolling_torque(
                        y[9],
                        y[10],
                        y[11],
                        nx,
                        ny,
                        nz,
                        fx * nx + fy * ny + fz * nz,
                        half,
                        p.mu_r,
                        ROLLING_OMEGA_0,
                    )
                    tx += mx
                    ty += my
                    tz += mz
    if rotating:
        inv_i = 1.0 / (SPHERE_INERTIA * m_p * dp * dp)
        dydt[9] = tx * inv_i
        dydt[10] = ty * inv_i
        dydt[11] = tz * inv_i

    # fluid acceleration in the added-mass term: Du/Dt = dU_c/dt, or along the path (+ (v-U_c).grad u_z)
    m_eff = m_p
    am = 0.0
    az_fluid = 0.0
    if o.added_mass:
        m_eff = m_p + 0.5 * rho * vol
        am = 0.5 * rho * vol
        if o.am_path:
            az_fluid = g * ((y[3] - ux) * dx + (y[4] - uy) * dy)
    dydt[0] = y[3]
    dydt[1] = y[4]
    dydt[2] = y[5]
    inv_m = 1.0 / m_eff
    for i in range(3):
        total = 0.0
        for k in range(terms.shape[0]):
            total += terms[k, i]
        a_fluid = acx if i == 0 else (acy if i == 1 else az_fluid)
        a = (total + am * a_fluid) * inv_m
        dydt[3 + i] = a
        terms[T_ADDED_MASS, i] = -am * (a - a_fluid)


@kernel
def history_force(t, wx, wy, wz, re_p, slip, p, o, hist, hs, out):
    """F_H = C_H (d^2/4) sqrt(pi rho_f mu_f) [I(t) + w(0) k(t)] into ``out`` (eq. 1 with the
    initial-slip term of docs/model.md §2.2; C_H = 6 or the Michaelides-Roig correlation (11); the kernel
    k Basset's or Mei & Adrian's, ``orelift.physics.history``)."""
    dp = p.dp
    ch = 6.0
    if o.ch_law == CH_MICHAELIDES_ROIG:
        rate = math.sqrt(hs[HS_G] ** 2 + hs[HS_G + 1] ** 2 + hs[HS_G + 2] ** 2)
        ch = michaelides_roig(re_p, slip, rate, dp)
    k = ch * 0.25 * dp * dp * math.sqrt(math.pi * p.rho_f * p.mu_f)
    beta = beta0 = 0.0  # the Basset kernel
    unit = p.ma_unit
    if unit > 0.0:
        beta = mei_adrian_beta(slip, p.re_per_slip, unit)
        beta0 = mei_adrian_beta(
            math.sqrt(hs[HS_W0] ** 2 + hs[HS_W0 + 1] ** 2 + hs[HS_W0 + 2] ** 2), p.re_per_slip, unit
        )
    ix, iy, iz = history_integral(hist, hs, t, wx, wy, wz, beta)
    impulsive = mei_adrian_kernel(max(t, p.t_floor), beta0)  # the run starts at t = 0
    out[0] = k * (ix + hs[HS_W0] * impulsive)
    out[1] = k * (iy + hs[HS_W0 + 1] * impulsive)
    out[2] = k * (iz + hs[HS_W0 + 2] * impulsive)


@kernel
def slip_and_rate(t, y, dydt, p, o, motion):
    """Slip w = u - v at the particle and its rate along the path, du/dt|_p - dv/dt (docs/model.md §1)."""
    ux, uy, uz, dx, dy, g, _, acx, acy = fluid(t, y, p, o, motion)
    if o.dispersion:
        ux, uy, uz = ux + p.ut_x, uy + p.ut_y, uz + p.ut_z
    w = np.empty(3)
    rate = np.empty(3)
    w[0], w[1], w[2] = ux - y[3], uy - y[4], uz - y[5]
    rate[0] = acx - dydt[3]
    rate[1] = acy - dydt[4]
    rate[2] = g * ((y[3] - ux) * dx + (y[4] - uy) * dy) - dydt[5]
    return w, rate


@kernel
def force_history(ts, samples, dashpot, p, o, motion):
    """Every force term (n, N_TERMS, 3) [N] at the output samples, for output; ``dashpot`` is the
    dashpot constant of the contact each sample lies in (NaN outside contacts: no contact force),
    the history force and the fluid fluctuation seen those recorded with each sample during the
    integration."""
    n = ts.shape[0]
    out = np.zeros((n, N_TERMS, 3))
    n_state = N_STATE_SPIN if o.rotation else N_STATE
    y = np.empty(n_state)
    dydt = np.empty(n_state)
    no_hist = np.zeros((0, 5))
    hs = np.zeros(N_HS)
    # copies of the records, changed per sample (used as own_p[0]: the array holds the record)
    own_o, own_p = own_options(o), own_params(p)
    own_o[0].history = 0
    for i in range(n):
        in_contact = not math.isnan(dashpot[i])
        if in_contact:
            own_p[0].cn = dashpot[i]
        own_p[0].ut_x, own_p[0].ut_y, own_p[0].ut_z = samples[i, S_FLUCTUATION : S_FLUCTUATION + 3]
        y[:N_STATE] = samples[i, :N_STATE]
        y[N_STATE:] = samples[i, S_SPIN : S_SPIN + n_state - N_STATE]
        force_terms(ts[i], y, own_p[0], own_o[0], motion, in_contact, out[i], dydt, no_hist, hs)
        out[i, T_HISTORY, :] = samples[i, S_HISTORY : S_HISTORY + 3]
    return out
