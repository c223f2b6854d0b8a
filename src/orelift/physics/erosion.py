"""Erosion of a steel wall by particle impacts: DNV-RP-O501 (2015), Managing sand production and
erosion, section 3: the erosion ratio E = K U^n F(alpha), the mass of wall removed per mass of
particles impacting at speed U and angle alpha to the surface (K = 2.0e-9 (m/s)^-n, n = 2.6 for
carbon, duplex and 316 steels, its Table 3-1). Fitted to quartz sand of 0.02-5 mm; the ore
particles of a riser lie outside that range (docs/model.md §6.2)."""

import numpy as np

DNV_K = 2.0e-9  # (m/s)^-n, steels (DNV-RP-O501 2015, Table 3-1)
DNV_N = 2.6  # velocity exponent, steels


def dnv_angle_function(alpha):
    """F(alpha) of ductile materials, DNV-RP-O501 (2015) eq. (3.3), alpha in radians from the
    surface: 0.6 [sin a + 7.2 (sin a - sin^2 a)]^0.6 [1 - exp(-20 a)]; F(90 deg) = 0.6, largest
    (about 1) near 35 deg. (The 2007 edition's eight-term polynomial is not used.)"""
    s = np.sin(alpha)
    return 0.6 * (s + 7.2 * (s - s * s)) ** 0.6 * (1.0 - np.exp(-20.0 * alpha))


def dnv_erosion_ratio(speed, alpha, k=DNV_K, n=DNV_N):
    """E = K U^n F(alpha) [kg of wall per kg of particles], DNV-RP-O501 (2015) eq. (3.1)."""
    return k * np.asarray(speed, dtype=float) ** n * dnv_angle_function(np.asarray(alpha, dtype=float))
