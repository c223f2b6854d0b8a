"""The pipe's turbulence as a particle sees it (docs/model.md §2.3): r.m.s. velocity profiles,
the Lagrangian integral time scale, the crossing-trajectories reduction, and the exact step of
the Ornstein-Uhlenbeck process of the continuous random walk.

- r.m.s. fluctuations: the outer-layer universal functions of Nezu & Nakagawa (1993),
  sigma_i / u_* = D_i exp(-y/R) with D = 2.30 (axial), 1.27 (wall-normal), 1.63 (spanwise), the
  pipe radius as the outer length; the two lateral components share their mean square. They hold
  above y+ of about 50; nearer the wall they are held at their value there.
- Lagrangian time scale T_L = nu_t / sigma_lat^2: the eddy diffusivity sigma^2 T_L of the fluid
  equal to Reichardt's (1951) eddy viscosity of pipe flow,
  nu_t = (kappa u_* R / 6)(1 - (r/R)^2)(1 + 2 (r/R)^2) (turbulent Schmidt number 1; Hinze 1975).
- Crossing trajectories (Csanady 1963): a particle slipping through the eddies at |w| sees them
  decorrelate after T_L / sqrt(1 + beta^2 |w|^2/sigma^2) along its slip and
  T_L / sqrt(1 + 4 beta^2 |w|^2/sigma^2) across it, beta = 1; a component at angle to the slip
  takes the factor 1 + (4 - 3 cos^2) beta^2 |w|^2/sigma^2 between the two.
"""

import math

from orelift._jit import kernel

NEZU_AXIAL = 2.30
NEZU_LATERAL = math.sqrt(0.5 * (1.27**2 + 1.63**2))  # the r.m.s. of the radial and azimuthal
KARMAN = 0.41
Y_PLUS_MIN = 50.0  # below this wall distance (in nu/u_*) the outer-layer profiles are held
CSANADY_BETA = 1.0


def friction_velocity(bulk_velocity: float, diameter: float, nu: float, roughness: float) -> float:
    """u_* = U_b sqrt(f_D / 8), the Darcy friction factor f_D from the ``fluids`` library
    (Clamond's solution of Colebrook's equation) at Re = U_b D / nu and relative roughness e/D."""
    from fluids.friction import friction_factor

    re = bulk_velocity * diameter / nu
    return bulk_velocity * math.sqrt(friction_factor(Re=re, eD=roughness / diameter) / 8.0)


@kernel
def pipe_turbulence(r, radius, ustar, nu):
    """(sigma_lat, sigma_axial, d sigma_lat / dr, T_L) at distance r from the pipe's axis."""
    y_min = min(Y_PLUS_MIN * nu / ustar, radius)
    y = max(radius - r, y_min)
    e = math.exp(-y / radius)
    s_lat = NEZU_LATERAL * ustar * e
    ds_dr = s_lat / radius if radius - r > y_min else 0.0
    q = 1.0 - y / radius  # r/R, held where the profiles are
    nu_t = KARMAN * ustar * radius / 6.0 * (1.0 - q * q) * (1.0 + 2.0 * q * q)
    return s_lat, NEZU_AXIAL * ustar * e, ds_dr, nu_t / (s_lat * s_lat)


@kernel
def seen_time_scales(t_l, sigma, wx, wy, wz):
    """The Lagrangian time scale of each component of the fluid velocity seen by a particle of
    slip (wx, wy, wz) in turbulence of r.m.s. sigma (Csanady 1963, the module's docstring)."""
    w2 = wx * wx + wy * wy + wz * wz
    if w2 == 0.0 or sigma == 0.0:
        return t_l, t_l, t_l
    q = CSANADY_BETA * CSANADY_BETA * w2 / (sigma * sigma)
    return (
        t_l / math.sqrt(1.0 + q * (4.0 - 3.0 * wx * wx / w2)),
        t_l / math.sqrt(1.0 + q * (4.0 - 3.0 * wy * wy / w2)),
        t_l / math.sqrt(1.0 + q * (4.0 - 3.0 * wz * wz / w2)),
    )


@kernel
def ou_interval(xi, drift, t_l, dt, z1, z2):
    """The end value and the mean over an interval dt of the process
    d xi = (drift - xi / T_L) dt + sqrt(2 / T_L) dW (unit stationary variance about drift T_L),
    from xi at its start, drawn jointly and exactly from two standard normals z1, z2: both are
    Gaussian with the means, variances and covariance of Gillespie (1996), so that the integral of
    the held mean is the integral of the process, whatever dt / T_L."""
    x = dt / t_l
    rho = math.exp(-x)
    one_m = -math.expm1(-x)  # 1 - rho
    a = xi - drift * t_l  # departure from the forced equilibrium
    var_end = one_m * (1.0 + rho)
    var_int = 2.0 * (x - 2.0 * one_m + 0.5 * var_end)  # of the integral, in units of T_L^2
    cov = one_m * one_m  # of the end value and the integral, in units of T_L
    s1 = math.sqrt(var_end)
    c = cov / s1
    s2 = math.sqrt(max(var_int - c * c, 0.0))
    end = drift * t_l + a * rho + s1 * z1
    integral = drift * t_l * dt + a * t_l * one_m + t_l * (c * z1 + s2 * z2)
    return end, integral / dt
