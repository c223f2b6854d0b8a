"""Where the wall and the fluid are: the riser (docs/model.md §1), a plane wall under the
particle in quiescent fluid (the impact benchmarks and the Gondret experiment, docs/verification.md §2-3), or
unbounded uniform flow (the exact solutions, docs/verification.md §1)."""

import math

from orelift._jit import kernel
from orelift.core.params import (
    DOMAIN_PLANE_WALL,
    DOMAIN_UNBOUNDED,
)
from orelift.physics.flow import axial_profile, axis_motion


@kernel(inline="always")
def axis(t, z, motion):
    """Riser axis position, velocity and acceleration at time t and elevation z:
    (x_c, y_c, u_cx, u_cy, a_cx, a_cy) of the packed motion (``orelift.physics.flow.axis_motion``)."""
    return axis_motion(motion, t, z)


@kernel(inline="always")
def wall(t, y, p, o, motion):
    """``wall_at`` with the riser axis at time t."""
    xc, yc, vcx, vcy, _, _ = axis(t, y[2], motion)
    return wall_at(y, xc, yc, vcx, vcy, p, o)


@kernel
def wall_at(y, xc, yc, vcx, vcy, p, o):
    """Overlap delta (20) (> 0 in contact), unit normal n pointing from the wall into the fluid
    (from the particle centre towards the riser axis, (16)), and the wall velocity, for the riser
    axis at (xc, yc) moving at (vcx, vcy).

    Returns (delta, nx, ny, nz, wall_vx, wall_vy, wall_vz)."""
    if o.domain == DOMAIN_PLANE_WALL:  # wall z = 0, particle above it
        return 0.5 * p.dp - y[2], 0.0, 0.0, 1.0, 0.0, 0.0, 0.0
    if o.domain == DOMAIN_UNBOUNDED:
        return -math.inf, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0
    dx = y[0] - xc
    dy = y[1] - yc
    r = math.hypot(dx, dy)
    delta = r - (p.radius - 0.5 * p.dp)
    if r == 0.0:
        return delta, 1.0, 0.0, 0.0, vcx, vcy, 0.0
    inv_r = 1.0 / r
    return delta, -dx * inv_r, -dy * inv_r, 0.0, vcx, vcy, 0.0


@kernel
def fluid(t, y, p, o, motion):
    """``fluid_at`` with the riser axis at time t."""
    xc, yc, vcx, vcy, acx, acy = axis(t, y[2], motion)
    return fluid_at(y, xc, yc, vcx, vcy, acx, acy, p, o)


@kernel
def fluid_at(y, xc, yc, vcx, vcy, acx, acy, p, o):
    """Undisturbed fluid at the particle centre: velocity (ux, uy, uz), the offset (dx, dy) from
    the axis, g = u_z'(r)/r (so grad u_z = g (dx, dy, 0)), the Laplacian of u_z, and the fluid
    acceleration Du/Dt = (ax, ay, 0) (docs/model.md §1). Quiescent in the plane-wall domain."""
    if o.domain == DOMAIN_PLANE_WALL:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    if o.domain == DOMAIN_UNBOUNDED:
        return vcx, vcy, p.u, 0.0, 0.0, 0.0, 0.0, acx, acy
    dx = y[0] - xc
    dy = y[1] - yc
    uz, g, lap = axial_profile(o.profile, p.u, p.radius, p.n, p.eps, math.hypot(dx, dy))
    return vcx, vcy, uz, dx, dy, g, lap, acx, acy
