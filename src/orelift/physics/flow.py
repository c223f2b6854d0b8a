"""Riser motion and the fluid velocity field (29), with its exact derivatives (docs/model.md §1).

The fluid translates rigidly with the riser axis P_c(t) and carries an axial profile u_z(r) that is
steady in the riser frame. Everything a force needs follows from u_z(r), u_z'(r)/r and the
Laplacian u_z'' + u_z'/r, which these functions return without division by r.
"""

import numpy as np

from orelift._jit import kernel

# the axis motion as a sum of sinusoids, packed as [count, (x amplitude, y amplitude, frequency,
# phase) per sinusoid]
SINUSOID_FIELDS = 4

PROFILE_POWER_LAW = 0
PROFILE_POISEUILLE = 1


@kernel
def axis_motion(block, start, t):
    """Axis position, velocity and acceleration at time(s) t, (x_c, y_c, u_cx, u_cy, a_cx, a_cy), of
    the motion packed in ``block`` from ``start``: a sum of sinusoids (a_x, a_y) sin(2 pi f t + phi).
    The paper's harmonic motion (eq. 29) is one x sinusoid; the figure of eight adds the in-line
    y sinusoid at 2f; extra sinusoids model the multi-frequency excitation by ship, buffer and
    collector that the paper names as the next step."""
    x, y, vx, vy, ax, ay = 0.0 * t, 0.0 * t, 0.0 * t, 0.0 * t, 0.0 * t, 0.0 * t  # zeros of t's type
    for k in range(int(block[start])):
        i = start + 1 + SINUSOID_FIELDS * k
        w = 2.0 * np.pi * block[i + 2]
        s = np.sin(w * t + block[i + 3])
        c = np.cos(w * t + block[i + 3])
        x = x + block[i] * s
        vx = vx + block[i] * w * c
        ax = ax - block[i] * w * w * s
        y = y + block[i + 1] * s
        vy = vy + block[i + 1] * w * c
        ay = ay - block[i + 1] * w * w * s
    return x, y, vx, vy, ax, ay


@kernel
def _smoothed_radius(r, eps):
    """rho(r): r for r >= eps, else the even C2 polynomial 3eps/8 + 3r^2/(4eps) - r^4/(8eps^3).

    Returns rho, rho'/r and rho''; rho'/r stays finite on the axis (the axis smoothing of docs/model.md §1).
    """
    if r >= eps:
        return r, 1.0 / r, 0.0
    q = r / eps
    rho = eps * (0.375 + 0.75 * q * q - 0.125 * q ** 4)
    d1_over_r = (1.5 - 0.5 * q * q) / eps
    d2 = (1.5 - 1.5 * q * q) / eps
    return rho, d1_over_r, d2


@kernel
def axial_profile(code, U, radius, n, eps_frac, r):
    """Axial velocity u_z(r), g = u_z'(r)/r and Laplacian u_z'' + u_z'/r.

    Power law (29): u_z = U (1 - rho/R)^(1/n) with rho the axis-smoothed radius (cusp removed inside
    eps_frac*R). Poiseuille: u_z = U (1 - r^2/R^2), exact everywhere.
    """
    if code == PROFILE_POISEUILLE:
        uz = U * (1.0 - (r / radius) ** 2)
        g = -2.0 * U / radius ** 2
        return uz, g, 2.0 * g
    rho, d1_over_r, d2 = _smoothed_radius(r, eps_frac * radius)
    s = max(1.0 - rho / radius, 1e-300)
    uz = U * s ** (1.0 / n)
    inv = 1.0 / (n * radius * s)
    du = -uz * inv  # d u_z / d rho
    ddu = du * (n - 1.0) * inv
    # u_z' = du rho',  u_z'' = ddu rho'^2 + du rho''
    g = du * d1_over_r
    rho1 = d1_over_r * r
    lap = ddu * rho1 * rho1 + du * d2 + g
    return uz, g, lap
