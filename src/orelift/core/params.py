"""Packing a ``orelift.config.Case`` into the flat arrays the compiled core reads.

The kernel takes one float64 vector ``p`` (indices ``P_*``) and one int64 vector ``o`` of option
codes (indices ``O_*``), so that a batch of cases is a 2-D array and nothing in the loop touches
Python objects.
"""

import math

import numpy as np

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

# float parameters
(
    P_RHO_F,
    P_MU_F,
    P_RADIUS,
    P_U,
    P_N,
    P_EPS,
    P_FREQ,
    P_DP,
    P_RHO_P,
    P_KN,
    P_KT0,
    P_CN,
    P_CT,
    P_M_DAMP,
    P_MU_C,
    P_G,
    P_E_EQ,
    P_RTOL,
    P_ATOL,
    P_H_FREE,
    P_CONTACT_STEPS,
    P_H_CONTACT_FIXED,
    P_CONTACT_MARGIN,
    P_MAX_OVERLAP,
    P_K,
    P_KF1,
    P_KF2,
    P_E_DRY,
    P_T_FLOOR,
    P_ST_CRIT,
    P_RE_PER_SLIP,
    P_MA_UNIT,
    P_MU_R,
    P_VOIDAGE,
    P_CHI,
    P_RHO_BUOY,
    P_USTAR,
    P_TURB_SIGMA,
    P_TURB_T,
    P_DISP_STEP,
    P_UT_X,
    P_UT_Y,
    P_UT_Z,
) = range(43)
N_PARAMS = 43
# P_VOIDAGE: the fluid's volume fraction around the particle (1 alone; the swarm sets it);
# P_CHI: the fixed voidage exponent of the Richardson-Zaki drag; P_RHO_BUOY: the density whose
# hydrostatic gradient buoys the particle (rho_f, or the mixture's in a swarm); P_USTAR: the
# pipe's friction velocity; P_TURB_SIGMA, P_TURB_T: the homogeneous turbulence's r.m.s. and T_L;
# P_DISP_STEP: forces.dispersion_step; P_UT_*: the fluid velocity fluctuation the particle sees,
# held over the walk's interval (``orelift.core.dispersion``)
# the axis motion travels beside p as its own array (``motion_array``), of a rank per kind
N_SINUSOIDS = 1 + (2 + MAX_HARMONICS) * SINUSOID_FIELDS

# integer options
(
    O_DRAG_LAW,
    O_PROFILE,
    O_DRAG,
    O_LIFT,
    O_ADDED_MASS,
    O_AM_PATH,
    O_PRESSURE,
    O_GRAVITY,
    O_CONTACT,
    O_CLIPPED,
    O_FIXED_CONTACT_STEP,
    O_MAX_STEPS,
    O_DOMAIN,
    O_WET,
    O_HISTORY,
    O_CH_LAW,
    O_IMPULSIVE,
    O_ROTATION,
    O_SPIN_LIFT,
    O_SPIN_LIFT_LAW,
    O_HOLD_FLUID,
    O_VOIDAGE,
    O_DISPERSION,
    O_SEED,
) = range(24)
N_OPTIONS = 24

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


def pack(case: Case) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(p, o, motion) for the compiled kernel."""
    c = contact_constants(case)
    fl, rs, pt, sv = case.fluid, case.riser, case.particle, case.solver
    paper = sv.mode == "paper"
    p = np.zeros(N_PARAMS)
    p[P_RHO_F] = fl.density
    p[P_MU_F] = fl.viscosity
    p[P_RADIUS] = rs.diameter / 2.0
    p[P_U] = rs.axial_velocity
    p[P_N] = rs.profile_exponent
    p[P_EPS] = rs.axis_smoothing
    p[P_FREQ] = case.frequency
    p[P_DP] = pt.diameter
    p[P_RHO_P] = pt.density
    p[P_KN] = c["kn"]
    p[P_KT0] = c["kt0"]
    p[P_CN] = c["cn"]
    p[P_CT] = c["ct"]
    p[P_M_DAMP] = c["damping_mass"]
    p[P_MU_C] = case.contact.friction
    p[P_MU_R] = case.contact.rolling_friction
    p[P_G] = GRAVITY if case.forces.gravity else 0.0
    p[P_E_EQ] = c["e_eq"]
    p[P_RTOL] = sv.rtol
    p[P_ATOL] = sv.atol
    p[P_H_FREE] = sv.paper_max_step if paper else sv.max_step
    p[P_CONTACT_STEPS] = sv.contact_steps
    p[P_H_CONTACT_FIXED] = sv.paper_contact_step
    p[P_CONTACT_MARGIN] = sv.paper_contact_margin * pt.diameter if paper else 0.0
    p[P_MAX_OVERLAP] = sv.max_overlap * pt.diameter
    lam = case.lam if case.domain == "riser" else 0.0  # no drag wall factor outside the riser
    p[P_K], p[P_KF1], p[P_KF2] = haberman_sayre(lam), wall_factor_f1(lam), wall_factor_f2(lam)
    p[P_E_DRY] = case.contact.restitution
    p[P_ST_CRIT] = lubrication_critical_stokes(
        case.contact.restitution,
        case.contact.roughness,
        pt.diameter,
        pt.density,
        fl.density if case.forces.added_mass else 0.0,
    )
    # Mei-Adrian kernel: Re per unit slip d/nu, and (nu/d^2)^(3/4), which is 0 for the Basset kernel
    nu = fl.viscosity / fl.density
    p[P_RE_PER_SLIP] = pt.diameter / nu
    p[P_MA_UNIT] = (nu / pt.diameter**2) ** 0.75 if case.forces.history_kernel == "mei_adrian" else 0.0
    # the impulsive initial-slip term w(0)/sqrt(t) is evaluated no closer to t = 0 than 1e-12 t_p,
    # which changes the velocity by about (c/sqrt(pi)) 1e-6 of the initial slip
    p[P_T_FLOOR] = 1e-12 * pt.density * pt.diameter**2 / (18.0 * fl.viscosity)
    p[P_VOIDAGE] = 1.0
    p[P_RHO_BUOY] = fl.density
    fc = case.forces
    if fc.turbulent_dispersion == "pipe":
        p[P_USTAR] = friction_velocity(bulk_velocity(case), rs.diameter, nu, rs.roughness)
    p[P_TURB_SIGMA] = fc.turbulence_intensity
    p[P_TURB_T] = fc.turbulence_time_scale
    p[P_DISP_STEP] = fc.dispersion_step

    o = np.zeros(N_OPTIONS, dtype=np.int64)
    o[O_DRAG_LAW] = _DRAG_CODES[case.forces.drag_law]
    o[O_PROFILE] = _PROFILE_CODES[rs.profile]
    o[O_DRAG] = case.forces.drag
    o[O_LIFT] = case.forces.lift
    o[O_ADDED_MASS] = case.forces.added_mass
    o[O_AM_PATH] = case.forces.added_mass_derivative == "path"
    o[O_PRESSURE] = case.forces.pressure_gradient
    o[O_GRAVITY] = case.forces.gravity
    o[O_CONTACT] = case.contact.enabled
    o[O_CLIPPED] = case.contact.normal_force == "clipped"
    o[O_FIXED_CONTACT_STEP] = paper
    o[O_MAX_STEPS] = sv.max_steps
    o[O_DOMAIN] = {"riser": DOMAIN_RISER, "plane_wall": DOMAIN_PLANE_WALL, "unbounded": DOMAIN_UNBOUNDED}[
        case.domain
    ]
    o[O_WET] = _WET_CODES[case.contact.restitution_model]
    o[O_HISTORY] = case.forces.history
    o[O_IMPULSIVE] = case.release.slip_history == "impulsive"
    o[O_CH_LAW] = CH_MICHAELIDES_ROIG if case.forces.history_coefficient == "michaelides_roig" else CH_BASSET
    o[O_ROTATION] = case.forces.rotation
    o[O_SPIN_LIFT] = case.forces.rotation and case.forces.spin_lift
    o[O_SPIN_LIFT_LAW] = SPIN_LIFT_LAWS[case.forces.spin_lift_law]
    o[O_HOLD_FLUID] = sv.contact_fluid_forces == "held"
    o[O_DISPERSION] = _DISPERSION_CODES[fc.turbulent_dispersion]
    o[O_SEED] = fc.dispersion_seed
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
