"""orelift's right-hand side re-expressed in JAX (float64), for diffrax.

JAX cannot call numba code, so the physics of ``orelift.core.rhs.force_terms`` is written again
here, line for line in the same order of operations, for the paper's model only: the riser
domain, the power-law profile with axis smoothing, drag with wall correction by the ``paper``
law, Saffman-Mei lift, added mass with the material derivative, pressure gradient, buoyancy and
gravity, the clipped Hertz spring-dashpot contact with the Mindlin spring and the Coulomb limit,
and no history force. ``check_options`` refuses any other option set. It reads the same packed
parameter vector ``p`` (``orelift.core.params.pack``); ``tests/test_peer_rhs.py`` checks it
against ``force_terms`` at random states to 1e-12.

Branches of the scalar code become ``jnp.where``; each branch is evaluated on safe arguments so
that no unused branch produces a NaN.
"""

from __future__ import annotations

import math

import jax

jax.config.update("jax_enable_x64", True)

import jax.numpy as jnp  # noqa: E402
import numpy as np  # noqa: E402

from orelift.config import MAX_HARMONICS  # noqa: E402
from orelift.core.params import DOMAIN_RISER, PARAMS  # noqa: E402
from orelift.physics.contact import SLIP_BAND  # noqa: E402
from orelift.physics.drag import DRAG_PAPER  # noqa: E402
from orelift.physics.flow import PROFILE_POWER_LAW, SINUSOID_FIELDS  # noqa: E402

N_WAVES = 2 + MAX_HARMONICS  # sinusoid slots of the packed motion block
# the slots of the JAX parameter vector: the particle record's fields in order (``params``)
SLOT = {name: i for i, name in enumerate(PARAMS.names)}
P_MOTION = len(PARAMS.names)  # the JAX parameter vector is p followed by the motion block

# the option codes this re-expression implements (the paper's model)
PAPER_OPTIONS = {
    "domain": DOMAIN_RISER,
    "profile": PROFILE_POWER_LAW,
    "drag": 1,
    "drag_law": DRAG_PAPER,
    "lift": 1,
    "added_mass": 1,
    "am_path": 0,
    "pressure": 1,
    "gravity": 1,
    "contact": 1,
    "clipped": 1,
    "history": 0,
    "rotation": 0,
}


def check_options(o: np.void) -> None:
    """Raise NotImplementedError unless ``o`` is the option set implemented here."""
    wrong = {k: int(o[k]) for k, v in PAPER_OPTIONS.items() if int(o[k]) != v}
    if wrong:
        raise NotImplementedError(
            f"the JAX right-hand side implements the paper's model only; option codes {wrong}"
        )


def axis(t, p, n_waves=N_WAVES):
    """(x_c, y_c, u_cx, u_cy, a_cx, a_cy): the packed sum of sinusoids (``physics.flow.axis_motion``)
    over the first ``n_waves`` slots (a static count: slots beyond the packed count add zero).

    XLA contracts the phase w t + phi into one fused multiply-add, where the C code rounds the
    product first: at tens of radians the phase, and so sin and cos, differ by up to an ulp of
    the phase (1e-14 at 60 rad). The physics is the same; the last bits are not."""
    x = y = vx = vy = ax = ay = 0.0 * t
    count = p[P_MOTION]
    for k in range(n_waves):
        i = P_MOTION + 1 + SINUSOID_FIELDS * k
        on = k < count
        w = 2.0 * np.pi * p[i + 2]
        s = jnp.sin(w * t + p[i + 3])
        c = jnp.cos(w * t + p[i + 3])
        x = jnp.where(on, x + p[i] * s, x)
        vx = jnp.where(on, vx + p[i] * w * c, vx)
        ax = jnp.where(on, ax - p[i] * w * w * s, ax)
        y = jnp.where(on, y + p[i + 1] * s, y)
        vy = jnp.where(on, vy + p[i + 1] * w * c, vy)
        ay = jnp.where(on, ay - p[i + 1] * w * w * s, ay)
    return x, y, vx, vy, ax, ay


def axial_profile(U, radius, n, eps_frac, r):
    """u_z, g = u_z'/r and the Laplacian of the axis-smoothed power law (``physics.flow``)."""
    eps = eps_frac * radius
    inner = r < eps
    q = r / eps
    rho = jnp.where(inner, eps * (0.375 + 0.75 * q * q - 0.125 * q**4), r)
    d1_over_r = jnp.where(inner, (1.5 - 0.5 * q * q) / eps, 1.0 / jnp.where(inner, 1.0, r))
    d2 = jnp.where(inner, (1.5 - 1.5 * q * q) / eps, 0.0)
    s = jnp.maximum(1.0 - rho / radius, 1e-300)
    uz = U * s ** (1.0 / n)
    inv = 1.0 / (n * radius * s)
    du = -uz * inv
    ddu = du * (n - 1.0) * inv
    g = du * d1_over_r
    rho1 = d1_over_r * r
    lap = ddu * rho1 * rho1 + du * d2 + g
    return uz, g, lap


def drag_factor(re, k, kf1, kf2):
    """f = C_D Re/24 of the ``paper`` law with wall factors (``physics.drag.drag_factor_walls``)."""
    safe = jnp.where(re > 0.0, re, 1.0)
    return jnp.where(
        re <= 1.0,
        k,
        jnp.where(
            re < 100.0,
            safe ** (2.0 / 3.0) / 6.0 + k,
            jnp.where(re <= 1e5, 0.0175 * kf1 * re, 0.0175 * kf2 * re),
        ),
    )


def saffman_mei(re_p, re_s):
    """C_LS (``physics.lift.saffman_mei_coefficient``)."""
    ok = (re_s > 0.0) & (re_p > 0.0)
    rp = jnp.where(ok, re_p, 1.0)
    rs = jnp.where(ok, re_s, 1.0)
    root = jnp.sqrt(0.5 * rs / rp)
    f = (1.0 - 0.3314 * root) * jnp.exp(-0.1 * rp) + 0.3314 * root
    low = 4.1126 / jnp.sqrt(rs) * f
    return jnp.where(ok, jnp.where(re_p > 40.0, 4.1126 * 0.0524 * math.sqrt(0.5), low), 0.0)


def contact_force(delta, nx, ny, nz, ux, uy, uz, xx, xy, xz, kn, kt0, cn, ct, mass, mu):
    """Clipped Hertz-Mindlin force and the rate of the tangential spring (``physics.contact``);
    ``delta`` > 0."""
    vn = ux * nx + uy * ny + uz * nz
    root2 = jnp.sqrt(delta)
    root4 = jnp.sqrt(root2)
    fn = kn * delta * root2 - cn * root4 * jnp.sqrt(kn * mass) * vn
    fn = jnp.maximum(fn, 0.0)  # clipped
    kt = kt0 * root2
    nt = ct * root4 * jnp.sqrt(kt0 * mass)
    tx, ty, tz = ux - vn * nx, uy - vn * ny, uz - vn * nz
    xin = xx * nx + xy * ny + xz * nz
    sx, sy, sz = xx - xin * nx, xy - xin * ny, xz - xin * nz
    fx, fy, fz = -kt * sx - nt * tx, -kt * sy - nt * ty, -kt * sz - nt * tz
    ftmag = jnp.sqrt(fx * fx + fy * fy + fz * fz)
    limit = mu * jnp.abs(fn)
    scale = jnp.where(ftmag > limit, limit / jnp.where(ftmag > limit, ftmag, 1.0), 1.0)
    s2 = sx * sx + sy * sy + sz * sz
    along = sx * tx + sy * ty + sz * tz
    q = jnp.where(limit > 0.0, kt * jnp.sqrt(s2) / jnp.where(limit > 0.0, limit, 1.0), 2.0)
    w = jnp.minimum(jnp.maximum((q - 1.0 + SLIP_BAND) / SLIP_BAND, 0.0), 1.0)
    sliding = (s2 > 0.0) & (along > 0.0)
    off = jnp.where(sliding, w * w * (3.0 - 2.0 * w) * along / jnp.where(sliding, s2, 1.0), 0.0)
    return (
        fn * nx + scale * fx,
        fn * ny + scale * fy,
        fn * nz + scale * fz,
        tx - off * sx,
        ty - off * sy,
        tz - off * sz,
    )


def overlap(t, y, p, n_waves=N_WAVES):
    """Overlap with the wall (> 0 in contact), ``core.geometry.wall_at``."""
    xc, yc, _, _, _, _ = axis(t, p, n_waves)
    return jnp.hypot(y[0] - xc, y[1] - yc) - (p[SLOT["radius"]] - 0.5 * p[SLOT["dp"]])


def force_terms(t, y, p, in_contact, n_waves=N_WAVES):
    """(terms (7, 3) in the order of ``orelift.core.params.TERMS``, dy/dt (9,)), as
    ``orelift.core.rhs.force_terms`` computes them for the paper's option set; ``n_waves`` (static)
    sinusoids of the axis motion are evaluated (``motion_waves``)."""
    rho, mu, dp = p[SLOT["rho_f"]], p[SLOT["mu_f"]], p[SLOT["dp"]]
    vol = math.pi / 6.0 * dp * dp * dp
    m_p = p[SLOT["rho_p"]] * vol
    zero = 0.0 * t

    xc, yc, vcx, vcy, acx, acy = axis(t, p, n_waves)
    dx = y[0] - xc
    dy = y[1] - yc
    r = jnp.hypot(dx, dy)
    uz, g, lap = axial_profile(p[SLOT["u"]], p[SLOT["radius"]], p[SLOT["n"]], p[SLOT["eps"]], r)
    ux, uy = vcx, vcy

    wx = ux - y[3]
    wy = uy - y[4]
    wz = uz - y[5]
    slip = jnp.sqrt(wx * wx + wy * wy + wz * wz)
    curlx = g * dy
    curly = -g * dx
    re_p = slip * (rho * dp / mu)
    re_s = jnp.abs(g) * r * (rho * dp * dp / mu)

    c = 3.0 * math.pi * mu * dp * drag_factor(re_p, p[SLOT["k"]], p[SLOT["kf1"]], p[SLOT["kf2"]])
    drag = (c * wx, c * wy, c * wz)
    c = 0.75 * vol * rho * saffman_mei(re_p, re_s)
    lift = (-c * wz * curly, c * wz * curlx, c * (wx * curly - wy * curlx))
    pressure = (rho * vol * acx, rho * vol * acy, -rho * vol * (mu / rho) * lap)
    gravity = (zero, zero, -(p[SLOT["rho_p"]] - rho) * vol * p[SLOT["g"]] + zero)

    # wall contact: the normal points from the particle centre to the axis, the wall moves with it
    delta = r - (p[SLOT["radius"]] - 0.5 * dp)
    on_axis = r == 0.0
    inv_r = 1.0 / jnp.where(on_axis, 1.0, r)
    nx = jnp.where(on_axis, 1.0, -dx * inv_r)
    ny = jnp.where(on_axis, 0.0, -dy * inv_r)
    active = in_contact & (delta > 0.0)
    fc = contact_force(
        jnp.where(active, delta, 1.0),
        nx,
        ny,
        0.0,
        y[3] - vcx,
        y[4] - vcy,
        y[5],
        y[6],
        y[7],
        y[8],
        p[SLOT["kn"]],
        p[SLOT["kt0"]],
        p[SLOT["cn"]],
        p[SLOT["ct"]],
        p[SLOT["m_damp"]],
        p[SLOT["mu_c"]],
    )
    fc = tuple(jnp.where(active, v, 0.0) for v in fc)

    m_eff = m_p + 0.5 * rho * vol
    am = 0.5 * rho * vol
    inv_m = 1.0 / m_eff
    a_fluid = (acx, acy, zero)
    acc, added = [], []
    for i in range(3):
        total = 0.0 + drag[i] + lift[i] + pressure[i] + 0.0 + gravity[i] + fc[i] + 0.0
        a = (total + am * a_fluid[i]) * inv_m
        acc.append(a)
        added.append(-am * (a - a_fluid[i]))
    dydt = jnp.stack([y[3], y[4], y[5], acc[0], acc[1], acc[2], fc[3], fc[4], fc[5]])
    zeros = (zero, zero, zero)
    terms = jnp.array(
        [drag, lift, pressure, tuple(added), gravity, fc[:3], zeros, zeros]
    )  # no history, no spin
    return terms, dydt


def vector(p: np.void, motion: np.ndarray) -> np.ndarray:
    """The parameter vector read here: the particle record's fields in order, then the motion."""
    return np.concatenate([np.array([p]).view(np.float64), motion])


def params(prep) -> np.ndarray:
    """The parameter vector of a prepared case (``vector``)."""
    return vector(prep.p, prep.motion)


def motion_waves(p: np.ndarray) -> int:
    """The number of sinusoids packed in the motion block of ``p``."""
    return int(p[P_MOTION])


def make_vector_field(n_waves: int):
    """diffrax vector field f(t, y, args), args = (p, in_contact), for ``n_waves`` sinusoids."""

    def vector_field(t, y, args):
        p, in_contact = args
        return force_terms(t, y, p, in_contact, n_waves)[1]

    return vector_field
