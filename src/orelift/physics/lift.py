"""Saffman-Mei shear lift coefficient, paper eqs (7) and (10) (Saffman 1965, Mei 1992)."""

import math

from orelift._jit import kernel


@kernel
def saffman_mei_coefficient(re_p, re_s):
    """C_LS = 4.1126/sqrt(Re_s) f(Re_p, Re_s), eqs (7), (10).

    C_LS diverges as Re_p -> 0 or Re_s -> 0, but the lift (pi d^3/8) rho C_LS (w x curl u) vanishes
    there (like sqrt|w| and sqrt|curl u|); both limits return 0 so no NaN or infinity appears.
    """
    if re_s <= 0.0 or re_p <= 0.0:
        return 0.0
    if re_p > 40.0:  # f = 0.0524 sqrt(Re_s/2): C_LS = 4.1126 * 0.0524 / sqrt(2), independent of Re_s
        return 4.1126 * 0.0524 * math.sqrt(0.5)
    root = math.sqrt(0.5 * re_s / re_p)
    f = (1.0 - 0.3314 * root) * math.exp(-0.1 * re_p) + 0.3314 * root
    return 4.1126 / math.sqrt(re_s) * f
