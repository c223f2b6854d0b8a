"""Drag in a suspension (a building block of the swarm, docs/model.md §7): the voidage correction
of Di Felice (1994), and the hindered settling of a homogeneous suspension it implies, against
the Richardson & Zaki (1954) exponent.

Di Felice (1994, Int. J. Multiphase Flow 20: 153): a particle in fluid of local voidage eps feels
the drag of an isolated particle at the superficial slip eps w, times eps^-chi, with
chi = 3.7 - 0.65 exp(-(1.5 - log10 Re)^2 / 2), Re = rho_f d eps |w| / mu_f.
"""

import math

from scipy.optimize import brentq

from orelift._jit import kernel
from orelift.physics.drag import DRAG_PAPER, drag_factor

# the drag's voidage correction in the kernel (option o.voidage_law): none (the isolated particle),
# Di Felice's exponent at the local Reynolds number, or the fixed exponent that reproduces
# Richardson & Zaki's settling law (``richardson_zaki_chi``)
VOIDAGE_NONE, VOIDAGE_DI_FELICE, VOIDAGE_RICHARDSON_ZAKI = 0, 1, 2
VOIDAGE_LAWS = {"di_felice1994": VOIDAGE_DI_FELICE, "richardson_zaki1954": VOIDAGE_RICHARDSON_ZAKI}


@kernel
def di_felice_exponent(re):
    """chi(Re) of Di Felice (1994), Re the superficial-slip Reynolds number."""
    x = 1.5 - math.log10(max(re, 1e-300))
    return 3.7 - 0.65 * math.exp(-0.5 * x * x)


def suspension_drag(eps, slip, d, rho_f, mu_f, drag_law=DRAG_PAPER):
    """Drag [N] on a sphere at interstitial slip ``slip`` [m/s] in fluid of voidage ``eps``:
    3 pi mu d f(Re) (eps slip) eps^-chi(Re), Re = rho_f d eps slip / mu_f (Di Felice 1994); the
    isolated drag law ``drag_law`` (``orelift.physics.drag``: the paper's by default, C_D = 0.42 at
    100 <= Re <= 1e5) without wall factors."""
    re = rho_f * d * eps * slip / mu_f
    return (
        3.0
        * math.pi
        * mu_f
        * d
        * drag_factor(drag_law, re, 0.0)
        * eps
        * slip
        * eps ** -di_felice_exponent(re)
    )


def richardson_zaki_exponent(re_t):
    """n of v_s = v_t eps^n at the terminal Reynolds number Re_t, the smooth fit of Rowe (1987,
    Chem. Eng. Sci. 42: 2795) to Richardson & Zaki's values: 4.65 at Re_t -> 0, 2.35 at high Re_t."""
    q = 0.175 * re_t**0.75
    return (4.7 + 0.41 / 0.175 * q) / (1.0 + q)


def hindered_settling_velocity(
    eps, d, rho_p, rho_f, mu_f, g=9.81, mixture_buoyancy=True, drag_law=DRAG_PAPER
):
    """Mean settling velocity [m/s] of a homogeneous suspension of voidage ``eps`` in still fluid
    (no net volume flux: the fluid rises at (1 - eps)/eps of the particles' fall), from the
    balance of drag (``suspension_drag``) with the particle's weight less its buoyancy: in the
    mixture's hydrostatic pressure gradient, (rho_p - rho_mix) V g = eps (rho_p - rho_f) V g (what
    a CFD-DEM fluid momentum balance gives), or with ``mixture_buoyancy`` False in the pure
    fluid's, (rho_p - rho_f) V g. With eps = 1 both are the terminal velocity. In the Newton
    regime (C_D constant) the first gives v_s ~ eps^((1 + chi)/2), the second eps^(chi/2)."""
    vol = math.pi / 6.0 * d**3
    weight = (eps if mixture_buoyancy else 1.0) * (rho_p - rho_f) * vol * g
    slip = brentq(
        lambda w: suspension_drag(eps, w, d, rho_f, mu_f, drag_law) - weight,
        1e-12,
        1e3,
        xtol=1e-15,
        rtol=1e-14,
    )
    return eps * slip  # particle velocity: slip w = v_f - v_p with eps v_f + (1 - eps) v_p = 0


def terminal_velocity(d, rho_p, rho_f, mu_f, g=9.81, drag_law=DRAG_PAPER):
    """Terminal settling velocity [m/s] of an isolated sphere (no wall factor)."""
    return hindered_settling_velocity(1.0, d, rho_p, rho_f, mu_f, g, True, drag_law)


def richardson_zaki_chi(d, rho_p, rho_f, mu_f, g=9.81, drag_law=DRAG_PAPER):
    """The exponent chi of the drag eps^-chi F(eps w) for which a homogeneous suspension with the
    mixture's buoyancy settles as v_t eps^n, n = ``richardson_zaki_exponent``(Re_t): where the
    isolated drag grows as w^k (k = 1 + dln f/dln Re: 1 for Stokes, 2 for a constant C_D) the
    force balance eps^(k - chi) w^k = eps v_t^k gives n = (1 + chi)/k, so chi = k n - 1."""
    v_t = terminal_velocity(d, rho_p, rho_f, mu_f, g, drag_law)
    re_t = rho_f * d * v_t / mu_f
    k = 1.0 + (
        math.log(drag_factor(drag_law, 1.01 * re_t, 0.0)) - math.log(drag_factor(drag_law, re_t / 1.01, 0.0))
    ) / (2.0 * math.log(1.01))
    return k * richardson_zaki_exponent(re_t) - 1.0
