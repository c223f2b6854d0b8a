"""The continuous random walk of the fluid velocity a particle sees (docs/model.md §2.3).

Each component i of the fluctuation is u'_i = sigma_i xi_i with xi_i the normalised Langevin
process d xi_i = (d sigma_i / d x_i - xi_i / T_i) dt + sqrt(2 / T_i) dW_i: for Gaussian
turbulence that is homogeneous along the pipe and whose lateral components share sigma_lat(r),
it is Thomson's (1987) well-mixed model (the drift d sigma / d x is what keeps tracers uniformly
mixed where sigma varies: Wilson, Legg & Thomson 1983). T_i is the time scale the particle sees
(crossing trajectories, ``orelift.physics.turbulence``). A wall touching the particle reflects
the lateral xi towards the axis (Wilson & Flesch 1993).

The integrator never sees the noise: the walk is drawn at refresh times t_k, and the fluid seen
is held over [t_k, t_{k+1}] at sigma_i times the mean of xi_i over the interval (drawn jointly
with xi_i(t_{k+1}): ``ou_interval``), so that between refreshes the right-hand side is smooth
and the adaptive step controls the particle's motion only. sigma, its gradient and T are taken
where the particle will be at the interval's middle (predicted from its velocity): second order,
the well-mixed profile stays flat within 2 % with intervals of T / 20.

The interval is ``forces.dispersion_step`` (c) times the particle's response time tau_p (at most
T_L) where the particle is much slower than the eddies it sees, and c / 20 times their time
scale T where it follows them: c max(T / 20, tau_p (tau_p / (tau_p + T))^2). A particle that
filters the eddies needs its own response resolved, a tracer the walk's. The held means are exact
integrals, so the long-time dispersion is right at any c (the single particle's interval ends at
a step's end within a quarter of it, ``orelift.core.integrator.interval_slack``: a zero-mean e
within half a step, Var(e)/dt^2 of the dispersion); what a coarse interval loses is the
eddies shorter than it: a particle much slower than its eddies keeps 1 - (1 - e^-c)/c over c/2
of its turbulent velocity variance (85 % at c = 0.5, 97 % at 0.1; docs/dispersion.md).
"""

import math

from orelift._jit import kernel
from orelift.core.geometry import axis, fluid_at, wall_at
from orelift.core.params import (
    DISPERSION_PIPE,
)
from orelift.core.random_stream import normal_pair
from orelift.physics.drag import drag_factor_walls
from orelift.physics.turbulence import ou_interval, pipe_turbulence, seen_time_scales

# the walk's state, a float64 row per particle: xi (3), the draws made, its stream, the slip
# relative to the fluid seen averaged over the last T_L (3), the last interval
W_XI, W_COUNT, W_STREAM, W_SLIP, W_DT = 0, 3, 4, 5, 8
N_WALK = 9


@kernel
def walk_start(walk, stream, o):
    """xi at t = 0 from the stationary law (standard normals) of stream ``stream``."""
    walk[:] = 0.0
    walk[W_STREAM] = stream
    draw = _draws(walk, o)
    walk[W_XI], walk[W_XI + 1] = draw[0], draw[1]
    walk[W_XI + 2] = draw[2]


@kernel(inline="always")
def _draws(walk, o):
    """Six standard normals, the walk's next draw."""
    seed, stream, k = o.seed, int(walk[W_STREAM]), int(walk[W_COUNT])
    a, b = normal_pair(seed, stream, 3 * k)
    c, d = normal_pair(seed, stream, 3 * k + 1)
    e, f = normal_pair(seed, stream, 3 * k + 2)
    walk[W_COUNT] = k + 1
    return a, b, c, d, e, f


@kernel
def local_turbulence(t, y, p, o, motion):
    """What the walk needs at the particle: the offset from the axis (dx, dy), r, sigma_lat,
    sigma_axial, d sigma_lat / dr, T_L, and the slip relative to the fluid seen (the mean flow
    and the fluctuation held now: zero for a tracer)."""
    xc, yc, vcx, vcy, acx, acy = axis(t, y[2], motion)
    ux, uy, uz, dx, dy, _, _, _, _ = fluid_at(y, xc, yc, vcx, vcy, acx, acy, p, o)
    r = math.hypot(dx, dy)
    if o.dispersion == DISPERSION_PIPE:
        s_lat, s_ax, ds_dr, t_l = pipe_turbulence(r, p.radius, p.ustar, p.mu_f / p.rho_f)
    else:
        s_lat = s_ax = p.turb_sigma
        ds_dr, t_l = 0.0, p.turb_t
    return (
        dx,
        dy,
        r,
        s_lat,
        s_ax,
        ds_dr,
        t_l,
        ux + p.ut_x - y[3],
        uy + p.ut_y - y[4],
        uz + p.ut_z - y[5],
    )


@kernel
def response_time(p, o, slip):
    """The particle's velocity response time (m_p + m_added) / (3 pi mu d f(Re_p)) at the slip."""
    if not o.drag:
        return math.inf
    dp, mu = p.dp, p.mu_f
    re_p = slip * p.rho_f * dp / mu
    rho_eff = p.rho_p + (0.5 * p.rho_f if o.added_mass else 0.0)
    f = drag_factor_walls(o.drag_law, re_p, p.k, p.kf1, p.kf2)
    return rho_eff * dp * dp / (18.0 * mu * f)


@kernel
def next_interval(t, y, p, o, motion, walk):
    """The walk's next interval at the particle's state (the module's docstring), after its
    mean slip took in the slip now (an exponential mean over T_L: the crossing trajectories
    follow the particle's drift through the eddies, not its lag behind the last draw)."""
    _, _, _, s_lat, s_ax, _, t_l, wx, wy, wz = local_turbulence(t, y, p, o, motion)
    weight = -math.expm1(-walk[W_DT] / t_l)
    walk[W_SLIP] += weight * (wx - walk[W_SLIP])
    walk[W_SLIP + 1] += weight * (wy - walk[W_SLIP + 1])
    walk[W_SLIP + 2] += weight * (wz - walk[W_SLIP + 2])
    mx, my, mz = walk[W_SLIP], walk[W_SLIP + 1], walk[W_SLIP + 2]
    sigma = math.sqrt((2.0 * s_lat * s_lat + s_ax * s_ax) / 3.0)
    tx, ty, tz = seen_time_scales(t_l, sigma, mx, my, mz)
    tau = min(response_time(p, o, math.sqrt(mx * mx + my * my + mz * mz)), t_l)
    t_seen = min(tx, ty, tz)
    return p.disp_step * max(t_seen / 20.0, tau * (tau / (tau + t_seen)) ** 2)


@kernel
def refresh(t, dt, y, p, o, motion, walk):
    """Draw the walk over [t, t + dt] from the particle's state (and the mean slip
    ``next_interval`` left): the held fluctuation into p.ut_x, p.ut_y, p.ut_z, xi at t + dt into
    ``walk``."""
    mid = y[:6].copy()  # the turbulence at the interval's middle, where the particle will be
    for i in range(3):
        mid[i] += 0.5 * dt * y[3 + i]
    dx, dy, r, s_lat, s_ax, ds_dr, t_l, _, _, _ = local_turbulence(t + 0.5 * dt, mid, p, o, motion)
    ex = ey = 0.0
    if r > 0.0:
        ex, ey = dx / r, dy / r
    xi = walk[W_XI : W_XI + 3]
    xc, yc, vcx, vcy, _, _ = axis(t, y[2], motion)
    delta, nx, ny, nz, _, _, _ = wall_at(y, xc, yc, vcx, vcy, p, o)
    towards = xi[0] * nx + xi[1] * ny + xi[2] * nz  # n points from the wall into the fluid
    if delta >= 0.0 and towards < 0.0:
        xi[0] -= 2.0 * towards * nx
        xi[1] -= 2.0 * towards * ny
        xi[2] -= 2.0 * towards * nz
    sigma = math.sqrt((2.0 * s_lat * s_lat + s_ax * s_ax) / 3.0)
    tx, ty, tz = seen_time_scales(t_l, sigma, walk[W_SLIP], walk[W_SLIP + 1], walk[W_SLIP + 2])
    walk[W_DT] = dt
    a, b, c, d, e, f = _draws(walk, o)
    drift = ds_dr  # d sigma_lat / dx_i = (d sigma_lat / dr) e_i, in units of xi per second
    xi[0], mx = ou_interval(xi[0], drift * ex, tx, dt, a, b)
    xi[1], my = ou_interval(xi[1], drift * ey, ty, dt, c, d)
    xi[2], mz = ou_interval(xi[2], 0.0, tz, dt, e, f)
    p.ut_x = s_lat * mx
    p.ut_y = s_lat * my
    p.ut_z = s_ax * mz


@kernel
def walk_on(t, y, p, o, motion, walk):
    """The walk drawn over its next interval from t (``next_interval``, ``refresh``); returns
    the interval's end."""
    dt = next_interval(t, y, p, o, motion, walk)
    refresh(t, dt, y, p, o, motion, walk)
    return t + dt
