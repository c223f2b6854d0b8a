"""Hertzian spring-dashpot wall contact with Mindlin tangential spring and Coulomb limit.

Paper eqs (12)-(25) with the decisions of MODEL.md section 3: damping from the restitution
coefficient (closed form when attraction is kept, calibrated when the normal force is clipped at
zero), and a tangential displacement accumulated over the contact as part of the ODE state.
"""

import math
from functools import lru_cache

from numba import njit
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def equivalent_modulus(e1, nu1, e2, nu2):
    """E_eq of eq. (22)."""
    return 1.0 / ((1.0 - nu1 ** 2) / e1 + (1.0 - nu2 ** 2) / e2)


def equivalent_shear_modulus(e1, nu1, e2, nu2):
    """G_eq of eq. (23) (Mindlin)."""
    return 1.0 / (2.0 * (2.0 + nu1 - nu1 ** 2) / e1 + 2.0 * (2.0 + nu2 - nu2 ** 2) / e2)


def hertz_stiffness(e_eq, r_eq):
    """k_n = (4/3) E_eq sqrt(R_eq), eq. (17)."""
    return 4.0 / 3.0 * e_eq * math.sqrt(r_eq)


def hertz_contact_time(mass, r_eq, e_eq, speed):
    """Elastic Hertz contact duration t_c = 2.868 (m^2/(R E*^2 v))^(1/5) (Johnson 1985)."""
    return 2.868 * (mass ** 2 / (r_eq * e_eq ** 2 * speed)) ** 0.2


def hertz_max_overlap(mass, r_eq, e_eq, speed):
    """Elastic maximum overlap (15 m v^2/(16 E* sqrt R))^(2/5) (Johnson 1985)."""
    return (15.0 * mass * speed ** 2 / (16.0 * e_eq * math.sqrt(r_eq))) ** 0.4


def closed_form_damping(e):
    """C = sqrt(5)|ln e| / sqrt(ln^2 e + pi^2) (Tsuji-type dashpot, as in LIGGGHTS' hertz model)."""
    if e >= 1.0:
        return 0.0
    le = math.log(e)
    return math.sqrt(5.0) * abs(le) / math.sqrt(le * le + math.pi ** 2)


def rebound_ratio(damping, clipped):
    """Restitution of one dry normal impact for the dimensionless dashpot constant ``damping``.

    In units delta* = (m v^2/k_n)^(2/5), t* = delta*/v the impact obeys
    s'' = -(s^(3/2) + C s^(1/4) s'), s(0) = 0, s'(0) = 1, whatever m, k_n and v: the ratio depends
    on C alone. Clipped: the contact ends when the force first reaches zero (the particle then
    leaves at constant speed); attractive: when the overlap returns to zero.
    """

    def force(s, ds):
        sp = max(s, 0.0)
        return sp ** 1.5 + damping * sp ** 0.25 * ds

    def rhs(_t, y):
        f = force(y[0], y[1])
        return [y[1], -(max(f, 0.0) if clipped else f)]

    def separated(_t, y):
        return y[0]

    def released(_t, y):
        return force(y[0], y[1]) if y[1] < 0 else 1.0

    separated.terminal = released.terminal = True
    separated.direction = released.direction = -1
    events = [separated, released] if clipped else [separated]
    sol = solve_ivp(rhs, (0.0, 50.0), [0.0, 1.0], method="DOP853", rtol=1e-10, atol=1e-12, events=events)
    hits = [ev[0] for ev in sol.y_events if len(ev)]
    if not hits:
        return 0.0  # the particle never leaves (over-damped): no rebound
    return -hits[0][1]


@lru_cache(maxsize=256)
def damping_from_restitution(e, clipped):
    """Dimensionless dashpot constant C_n of eq. (19) that makes a dry impact rebound with ``e``.

    Attraction kept: the closed form. Force clipped at zero: the closed form over-predicts the
    rebound (e.g. 0.2 -> 0.325), so C is root-found on :func:`rebound_ratio`.
    """
    if e >= 1.0:
        return 0.0
    if not clipped:
        return closed_form_damping(e)
    lo = closed_form_damping(e)  # clipping raises the rebound, so the answer lies above this
    hi = 1.5 * lo
    while rebound_ratio(hi, True) > e:
        hi *= 2.0
        if hi > 1e4:
            raise ValueError(f"restitution {e} cannot be reached with a clipped dashpot")
    return brentq(lambda c: rebound_ratio(c, True) - e, lo, hi, xtol=1e-10, rtol=1e-10)


SLIP_BAND = 0.05


@njit(cache=True)
def contact_force(delta, nx, ny, nz, ux, uy, uz, xx, xy, xz, kn, kt0, cn, ct, mass, mu, clipped):
    """Wall contact force (12)-(14), (17)-(19) and the rate of the tangential displacement.

    delta: overlap (20) > 0; n: unit normal from the particle centre to the axis (16);
    u: particle velocity relative to the wall, (15) with omega_p = 0; x: accumulated tangential
    displacement; kt0 = 8 G_eq sqrt(R_eq) so that k_t = kt0 sqrt(delta) (18).
    The displacement grows with the relative tangential velocity while sticking; while sliding it
    loses its growth along the (tangent-plane) spring, so that the spring holds the Coulomb limit
    (the accumulated-displacement decision of MODEL.md 3, written as an ODE so that the compiled
    core and the SciPy reference integrate the same equations).
    Returns (Fx, Fy, Fz, dxi_x, dxi_y, dxi_z, F_n) with F_n >= 0 when clipped.
    """
    vn = ux * nx + uy * ny + uz * nz
    root2 = math.sqrt(delta)
    root4 = math.sqrt(root2)
    fn = kn * delta * root2 - cn * root4 * math.sqrt(kn * mass) * vn
    if clipped and fn < 0.0:
        fn = 0.0
    kt = kt0 * root2
    nt = ct * root4 * math.sqrt(kt0 * mass)
    # tangential relative velocity and the spring projected into the tangent plane
    tx, ty, tz = ux - vn * nx, uy - vn * ny, uz - vn * nz
    xin = xx * nx + xy * ny + xz * nz
    sx, sy, sz = xx - xin * nx, xy - xin * ny, xz - xin * nz
    fx, fy, fz = -kt * sx - nt * tx, -kt * sy - nt * ty, -kt * sz - nt * tz
    ftmag = math.sqrt(fx * fx + fy * fy + fz * fz)
    limit = mu * abs(fn)
    scale = limit / ftmag if ftmag > limit else 1.0
    # growth along the spring is switched off smoothly over the last SLIP_BAND of the limit
    # (a sharp switch chatters under adaptive steps)
    s2 = sx * sx + sy * sy + sz * sz
    along = sx * tx + sy * ty + sz * tz
    off = 0.0
    if s2 > 0.0 and along > 0.0:
        q = kt * math.sqrt(s2) / limit if limit > 0.0 else 2.0
        w = min(max((q - 1.0 + SLIP_BAND) / SLIP_BAND, 0.0), 1.0)
        off = w * w * (3.0 - 2.0 * w) * along / s2
    return (fn * nx + scale * fx, fn * ny + scale * fy, fn * nz + scale * fz,
            tx - off * sx, ty - off * sy, tz - off * sz, fn)
