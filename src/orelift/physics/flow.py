"""Riser motion and the fluid velocity field (29), with its exact derivatives (MODEL.md section 1).

The fluid translates rigidly with the riser axis P_c(t) and carries an axial profile u_z(r) that is
steady in the riser frame. Everything a force needs follows from u_z(r), u_z'(r)/r and the
Laplacian u_z'' + u_z'/r, which these functions return without division by r.
"""

import numpy as np

from orelift._jit import kernel

MOTION_HARMONIC = 0
MOTION_FIGURE_EIGHT = 1

PROFILE_POWER_LAW = 0
PROFILE_POISEUILLE = 1


@kernel
def riser_state(code, amplitude, frequency, phase, amplitude_y, phase_y, t):
    """Axis position, velocity and acceleration at time t: (x_c, y_c, u_cx, u_cy, a_cx, a_cy).

    Harmonic (eq. 29): x_c = A sin(2 pi f t + phi0), y_c = 0. Figure of eight: the same x_c and the
    in-line y_c = A_y sin(4 pi f t + phi_y) of vortex-induced vibration.
    """
    w = 2.0 * np.pi * frequency
    s = np.sin(w * t + phase)
    c = np.cos(w * t + phase)
    yc, vcy, acy = 0.0 * s, 0.0 * s, 0.0 * s  # zeros of the type of t (float or array)
    if code == MOTION_FIGURE_EIGHT:
        sy = np.sin(2.0 * w * t + phase_y)
        cy = np.cos(2.0 * w * t + phase_y)
        yc, vcy, acy = amplitude_y * sy, 2.0 * w * amplitude_y * cy, -4.0 * w * w * amplitude_y * sy
    return amplitude * s, yc, amplitude * w * c, vcy, -amplitude * w * w * s, acy


@kernel
def _smoothed_radius(r, eps):
    """rho(r): r for r >= eps, else the even C2 polynomial 3eps/8 + 3r^2/(4eps) - r^4/(8eps^3).

    Returns rho, rho'/r and rho''; rho'/r stays finite on the axis (MODEL.md section 1 decision).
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
