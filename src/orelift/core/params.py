"""Packing a ``orelift.config.Case`` into the records the compiled core reads.

The kernel takes a particle record ``p`` (``PARAMS``: fluid, riser, particle and contact
constants) and an options record ``o`` (``OPTIONS``: force switches, laws and the solver's
settings), read by name (``p.dp``, ``o.rtol``); a batch of cases is an array of each, and
nothing in the loop touches Python objects.
"""

import math

import numba
import numpy as np

from orelift._jit import kernel
from orelift.config import MAX_HARMONICS, Case
from orelift.physics import contact as hertz
from orelift.physics.drag import (
    DRAG_CLIFT_GAUVIN,
    DRAG_PAPER,
    DRAG_STOKES,
    haberman_sayre,
    wall_factor_f1,
    wall_factor_f2,
)
from orelift.physics.flow import (
    PROFILE_POISEUILLE,
    PROFILE_POWER_LAW,
    SINUSOID_FIELDS,
    axial_profile,
    axis_series,
)
from orelift.physics.restitution import (
    WET_DRY,
    WET_LEGENDRE,
    WET_LUBRICATION,
    damping_from_restitution,
    lubrication_critical_stokes,
)
from orelift.physics.rotation import SPIN_LIFT_LAWS
from orelift.physics.turbulence import friction_velocity

GRAVITY = 9.81

# The particle's record ``p``: what one particle, its fluid, riser and contact are (a swarm holds
# one per particle, a batch one per case). Every field is float64, so a record is also a flat
# vector in this order (the JAX peer reads it so).
PARAMS = np.dtype(
    [
        (name, np.float64)
        for name in (
            "rho_f",  # fluid density
            "mu_f",  # fluid viscosity
            "radius",  # the riser's inner radius R
            "u",  # the axial velocity U of the profile
            "n",  # the profile's power-law exponent
            "eps",  # the axis smoothing, a fraction of R
            "freq",  # the riser motion's frequency
            "dp",  # particle diameter
            "rho_p",  # particle density
            "kn",  # Hertz normal stiffness (17)
            "kt0",  # Mindlin tangential stiffness per sqrt(overlap) (18)
            "cn",  # normal dashpot coefficient (19); the wet model sets it per impact
            "ct",  # tangential dashpot coefficient
            "m_damp",  # the mass the dashpot is scaled by
            "mu_c",  # Coulomb sliding friction
            "g",  # gravity (0 without it)
            "e_eq",  # equivalent Young's modulus (22)
            "k",  # Haberman-Sayre drag wall factor K (eq. 5)
            "kf1",  # wall factor f1 (eq. 5)
            "kf2",  # wall factor f2 (eq. 5)
            "e_dry",  # dry restitution coefficient
            "t_floor",  # the impulsive slip term's nearest approach to t = 0
            "st_crit",  # the lubrication model's critical Stokes number
            "re_per_slip",  # Re per unit slip, d/nu (Mei-Adrian kernel)
            "ma_unit",  # (nu/d^2)^(3/4), 0 for the Basset kernel
            "mu_r",  # rolling friction
            "voidage",  # the fluid's volume fraction around the particle (1 alone; the swarm sets it)
            "chi",  # the fixed voidage exponent of the Richardson-Zaki drag
            "rho_buoy",  # the density whose hydrostatic gradient buoys the particle
            "ustar",  # the pipe's friction velocity
            "turb_sigma",  # the homogeneous turbulence's r.m.s. velocity
            "turb_t",  # the homogeneous turbulence's Lagrangian time scale T_L
            "disp_step",  # forces.dispersion_step
            "ut_x",  # the fluid velocity fluctuation the particle sees, held over the walk's
            "ut_y",  # interval (``orelift.core.dispersion``)
            "ut_z",
        )
    ]
)
PARAMS_TYPE = numba.from_dtype(PARAMS)
# the axis motion travels beside p as its own array (``motion_array``), of a rank per kind
N_SINUSOIDS = 1 + (2 + MAX_HARMONICS) * SINUSOID_FIELDS

# The options record ``o``: the force switches, laws and the solver's settings, the same for
# every particle of a swarm (held once), one per case in a batch. Lengths the solver scales by
# the particle's diameter (the contact margin, the largest overlap) are stored as fractions of it.
OPTIONS = np.dtype(
    [
        (name, np.int64)
        for name in (
            "drag_law",
            "profile",
            "drag",
            "lift",
            "added_mass",
            "am_path",
            "pressure",
            "gravity",
            "contact",
            "clipped",
            "fixed_contact_step",
            "max_steps",
            "domain",
            "wet",
            "history",
            "ch_law",
            "impulsive",
            "rotation",
            "spin_lift",
            "spin_lift_law",
            "hold_fluid",
            "voidage_law",
            "dispersion",
            "seed",
            "impact_verlet",
        )
    ]
    + [
        (name, np.float64)
        for name in (
            "rtol",
            "atol",
            "h_free",  # the largest step in free flight
            "contact_steps",  # steps per contact duration
            "h_contact_fixed",  # the paper mode's fixed contact step
            "contact_margin",  # the paper mode's margin before the wall, per diameter (0 adaptive)
            "max_overlap",  # the largest overlap, per diameter
        )
    ]
)
OPTIONS_TYPE = numba.from_dtype(OPTIONS)

DOMAIN_RISER = 0
DOMAIN_PLANE_WALL = 1
DOMAIN_UNBOUNDED = 2
CH_BASSET = 0
CH_MICHAELIDES_ROIG = 1
DISPERSION_OFF = 0
DISPERSION_PIPE = 1
DISPERSION_HOMOGENEOUS = 2
_DISPERSION_CODES = {"off": DISPERSION_OFF, "pipe": DISPERSION_PIPE, "homogeneous": DISPERSION_HOMOGENEOUS}

# force terms reported in the time series
TERMS = (
    "drag",
    "lift",
    "pressure_gradient",
    "added_mass",
    "gravity_buoyancy",
    "contact",
    "history",
    "spin_lift",
)
T_DRAG, T_LIFT, T_PRESSURE, T_ADDED_MASS, T_GRAVITY, T_CONTACT, T_HISTORY, T_SPIN_LIFT = range(8)
N_TERMS = len(TERMS)

# state vector: position (3), velocity (3), accumulated tangential contact displacement (3), and
# with forces.rotation the angular velocity (3)
N_STATE = 9
N_STATE_SPIN = N_STATE + 3
# an output sample: the translational state, the history force at that time (3), the angular
# velocity (3, zero without rotation), the fluid velocity fluctuation seen (3, zero without it)
S_HISTORY = N_STATE
S_SPIN = N_STATE + 3
S_FLUCTUATION = N_STATE + 6
N_SAMPLE = N_STATE + 9

_DRAG_CODES = {"paper": DRAG_PAPER, "clift_gauvin": DRAG_CLIFT_GAUVIN, "stokes": DRAG_STOKES}
_PROFILE_CODES = {"power_law": PROFILE_POWER_LAW, "poiseuille": PROFILE_POISEUILLE}
_WET_CODES = {"dry": WET_DRY, "wet_legendre2005": WET_LEGENDRE, "wet_lubrication": WET_LUBRICATION}


def particle_mass(case: Case) -> float:
    return case.particle.density * math.pi * case.particle.diameter**3 / 6.0


def effective_mass(case: Case) -> float:
    """(rho_p + rho_f/2) V when added mass acts (eq. 2), else m_p."""
    v = math.pi * case.particle.diameter**3 / 6.0
    half = 0.5 * case.fluid.density if case.forces.added_mass else 0.0
    return (case.particle.density + half) * v


def contact_constants(case: Case) -> dict[str, float]:
    """Equivalent properties (22)-(25) and the spring and dashpot constants of (17)-(19)."""
    pt, rs = case.particle, case.riser
    r_eq = pt.diameter / 2.0  # wall of infinite radius (24)
    e_eq = hertz.equivalent_modulus(pt.youngs_modulus, pt.poisson_ratio, rs.youngs_modulus, rs.poisson_ratio)
    g_eq = hertz.equivalent_shear_modulus(
        pt.youngs_modulus, pt.poisson_ratio, rs.youngs_modulus, rs.poisson_ratio
    )
    clipped = case.contact.normal_force == "clipped"
    mass = particle_mass(case) if case.contact.damping_mass == "particle" else effective_mass(case)
    return {
        "r_eq": r_eq,
        "e_eq": e_eq,
        "g_eq": g_eq,
        "kn": hertz.hertz_stiffness(e_eq, r_eq),
        "kt0": 8.0 * g_eq * math.sqrt(r_eq),
        "cn": damping_from_restitution(case.contact.restitution, clipped),
        "ct": damping_from_restitution(case.contact.tangential_restitution, clipped),
        "damping_mass": mass,
    }


def bulk_velocity(case: Case) -> float:
    """The mean axial velocity over the pipe's section, (2/R^2) int_0^R u_z r dr (Gauss-Legendre
    quadrature in r/R with the nodes clustered on the axis, where the smoothed cusp lies)."""
    rs = case.riser
    radius = rs.diameter / 2
    x, w = np.polynomial.legendre.leggauss(64)
    s = 0.5 * (x + 1.0)  # r/R = s^2: dr r = 2 s^3 R^2 ds
    u = [
        axial_profile(
            _PROFILE_CODES[rs.profile],
            rs.axial_velocity,
            radius,
            rs.profile_exponent,
            rs.axis_smoothing,
            radius * si * si,
        )[0]
        for si in s
    ]
    return float(np.sum(0.5 * w * np.asarray(u) * 4.0 * s**3))


def history_table(case: Case) -> np.ndarray:
    """Exponential-mode table of the history kernel (empty when the history force is off),
    accurate over [1e-11, 10] times the run length, so every case of a batch has the same size."""
    from orelift.physics.history import exponential_modes

    if not case.forces.history:
        return np.zeros((0, 5))
    return exponential_modes(1e-11 * case.duration, 10.0 * case.duration)


def pack(case: Case) -> tuple[np.void, np.void, np.ndarray]:
    """(p, o, motion) for the compiled kernel: the ``PARAMS`` and ``OPTIONS`` records and the
    axis motion's array."""
    c = contact_constants(case)
    fl, rs, pt, sv = case.fluid, case.riser, case.particle, case.solver
    paper = sv.mode == "paper"
    p = np.zeros(1, dtype=PARAMS)[0]
    p["rho_f"] = fl.density
    p["mu_f"] = fl.viscosity
    p["radius"] = rs.diameter / 2.0
    p["u"] = rs.axial_velocity
    p["n"] = rs.profile_exponent
    p["eps"] = rs.axis_smoothing
    p["freq"] = case.frequency
    p["dp"] = pt.diameter
    p["rho_p"] = pt.density
    p["kn"] = c["kn"]
    p["kt0"] = c["kt0"]
    p["cn"] = c["cn"]
    p["ct"] = c["ct"]
    p["m_damp"] = c["damping_mass"]
    p["mu_c"] = case.contact.friction
    p["mu_r"] = case.contact.rolling_friction
    p["g"] = GRAVITY if case.forces.gravity else 0.0
    p["e_eq"] = c["e_eq"]
    lam = case.lam if case.domain == "riser" else 0.0  # no drag wall factor outside the riser
    p["k"], p["kf1"], p["kf2"] = haberman_sayre(lam), wall_factor_f1(lam), wall_factor_f2(lam)
    p["e_dry"] = case.contact.restitution
    p["st_crit"] = lubrication_critical_stokes(
        case.contact.restitution,
        case.contact.roughness,
        pt.diameter,
        pt.density,
        fl.density if case.forces.added_mass else 0.0,
    )
    # Mei-Adrian kernel: Re per unit slip d/nu, and (nu/d^2)^(3/4), which is 0 for the Basset kernel
    nu = fl.viscosity / fl.density
    p["re_per_slip"] = pt.diameter / nu
    p["ma_unit"] = (nu / pt.diameter**2) ** 0.75 if case.forces.history_kernel == "mei_adrian" else 0.0
    # the impulsive initial-slip term w(0)/sqrt(t) is evaluated no closer to t = 0 than 1e-12 t_p,
    # which changes the velocity by about (c/sqrt(pi)) 1e-6 of the initial slip
    p["t_floor"] = 1e-12 * pt.density * pt.diameter**2 / (18.0 * fl.viscosity)
    p["voidage"] = 1.0
    p["rho_buoy"] = fl.density
    fc = case.forces
    if fc.turbulent_dispersion == "pipe":
        p["ustar"] = friction_velocity(bulk_velocity(case), rs.diameter, nu, rs.roughness)
    p["turb_sigma"] = fc.turbulence_intensity
    p["turb_t"] = fc.turbulence_time_scale
    p["disp_step"] = fc.dispersion_step

    o = np.zeros(1, dtype=OPTIONS)[0]
    o["drag_law"] = _DRAG_CODES[case.forces.drag_law]
    o["profile"] = _PROFILE_CODES[rs.profile]
    o["drag"] = case.forces.drag
    o["lift"] = case.forces.lift
    o["added_mass"] = case.forces.added_mass
    o["am_path"] = case.forces.added_mass_derivative == "path"
    o["pressure"] = case.forces.pressure_gradient
    o["gravity"] = case.forces.gravity
    o["contact"] = case.contact.enabled
    o["clipped"] = case.contact.normal_force == "clipped"
    o["fixed_contact_step"] = paper
    o["max_steps"] = sv.max_steps
    o["domain"] = {"riser": DOMAIN_RISER, "plane_wall": DOMAIN_PLANE_WALL, "unbounded": DOMAIN_UNBOUNDED}[
        case.domain
    ]
    o["wet"] = _WET_CODES[case.contact.restitution_model]
    o["history"] = case.forces.history
    o["impulsive"] = case.release.slip_history == "impulsive"
    o["ch_law"] = CH_MICHAELIDES_ROIG if case.forces.history_coefficient == "michaelides_roig" else CH_BASSET
    o["rotation"] = case.forces.rotation
    o["spin_lift"] = case.forces.rotation and case.forces.spin_lift
    o["spin_lift_law"] = SPIN_LIFT_LAWS[case.forces.spin_lift_law]
    o["hold_fluid"] = sv.contact_fluid_forces == "held"
    o["dispersion"] = _DISPERSION_CODES[fc.turbulent_dispersion]
    o["seed"] = fc.dispersion_seed
    o["impact_verlet"] = case.impact_step == "verlet"
    o["rtol"] = sv.rtol
    o["atol"] = sv.atol
    o["h_free"] = sv.paper_max_step if paper else sv.max_step
    o["contact_steps"] = case.contact_steps
    o["h_contact_fixed"] = sv.paper_contact_step
    o["contact_margin"] = sv.paper_contact_margin if paper else 0.0
    o["max_overlap"] = sv.max_overlap
    return p, o, motion_array(case.riser.motion)


def motion_array(motion) -> np.ndarray:
    """``riser.motion`` packed for ``orelift.physics.flow.axis_motion``: the sinusoids (the base
    x motion of eq. 29, the figure of eight's in-line y motion at 2f, then the extra harmonics)
    or the spline record of a tabulated or modal motion (``orelift.motion_table``)."""
    if motion.kind in ("tabulated", "modal"):
        return motion.record().array
    waves = [(motion.amplitude, 0.0, motion.frequency, motion.phase)]
    if motion.kind == "figure_eight":
        waves.append((0.0, motion.amplitude_y, 2.0 * motion.frequency, motion.phase_y))
    for h in motion.harmonics:
        waves.append(
            (h.amplitude, 0.0, h.frequency, h.phase)
            if h.direction == "x"
            else (0.0, h.amplitude, h.frequency, h.phase)
        )
    block = np.zeros(N_SINUSOIDS)
    block[0] = len(waves)
    block[1 : 1 + SINUSOID_FIELDS * len(waves)] = np.ravel(waves)
    return block


def riser_motion(case: Case, t, z=0.0):
    """(x_c, y_c, u_cx, u_cy, a_cx, a_cy) of the case's riser axis at time(s) t and elevation(s) z
    (arrays for array t)."""
    tt = np.atleast_1d(np.asarray(t, dtype=float))
    zz = np.broadcast_to(np.asarray(z, dtype=float), tt.shape).copy()
    out = axis_series(motion_array(case.riser.motion), tt, zz)
    return tuple(out[:, i] for i in range(6)) if np.ndim(t) else tuple(float(v) for v in out[0])


def initial_state(case: Case) -> np.ndarray:
    """Release at the configured offset from the axis and velocity relative to the local fluid;
    with forces.rotation the state goes on with the release's angular velocity."""
    y0 = np.zeros(N_STATE_SPIN if case.forces.rotation else N_STATE)
    if case.forces.rotation:
        y0[N_STATE:] = case.release.omega_x, case.release.omega_y, case.release.omega_z
    xc, yc, vcx, vcy, _, _ = riser_motion(case, 0.0, case.release.z)
    if case.domain == "unbounded":  # uniform flow u(t) = (u_cx(t), u_cy(t), U)
        y0[:3] = case.release.x, case.release.y, case.release.z
        y0[3:6] = vcx + case.release.vx, vcy + case.release.vy, case.riser.axial_velocity + case.release.vz
        return y0
    if case.domain == "plane_wall":  # quiescent fluid: the release velocity is the velocity
        y0[:3] = case.release.x, case.release.y, case.release.z
        y0[3:6] = case.release.vx, case.release.vy, case.release.vz
        return y0
    rs = case.riser
    r = math.hypot(case.release.x, case.release.y)
    uz, _, _ = axial_profile(
        _PROFILE_CODES[rs.profile],
        rs.axial_velocity,
        rs.diameter / 2,
        rs.profile_exponent,
        rs.axis_smoothing,
        r,
    )
    y0[0] = xc + case.release.x
    y0[1] = yc + case.release.y
    y0[2] = case.release.z
    y0[3] = vcx + case.release.vx
    y0[4] = vcy + case.release.vy
    y0[5] = uz + case.release.vz
    return y0


@kernel
def own_params(p):
    """A one-row array holding a copy of the particle record ``p``: the caller keeps the array
    (the record ``own[0]`` is a view into it) and may change the copy's fields."""
    own = np.empty(1, dtype=PARAMS_TYPE)
    own[0] = p
    return own


@kernel
def own_options(o):
    """A one-row array holding a copy of the options record ``o`` (as ``own_params``)."""
    own = np.empty(1, dtype=OPTIONS_TYPE)
    own[0] = o
    return own
