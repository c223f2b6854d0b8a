"""The two-way coupled section (docs/model.md §7.4): the pump sets the flux, the swarm the pressure.

With ``flow.control = "flux"`` the mixture's superficial velocity j_m(t) is prescribed and in
every axial slab of the periodic section the fluid's mean interstitial velocity follows from
continuity, u_f = (j_m - q_s)/eps, q_s = (1 - eps) v_s the slab's solids flux (with
``"fluid_flux"`` the fluid's own superficial velocity j_f is prescribed: u_f = j_f/eps). The
radial power-law profile is scaled to that mean. The axial pressure gradient G = -dp/dz of each
slab is what the fluid's momentum needs (the CFD-DEM fluid equation averaged over the slab,
Anderson & Jackson 1967 in the form of Zhu et al. 2007's model B):

    eps G = eps rho_f g + tau_w pi D / A + R/V_slab + rho_f [d(eps u)/dt + d(eps u^2)/dz],

R the reaction of the fluid forces on the slab's particles (drag, lift, added mass, history and
the flow's own pressure terms, every fluid force but the buoyancy V G) and tau_w the fluid's wall
shear stress f_D rho_f u|u|/8, the Darcy friction factor f_D from the ``fluids`` library (Clamond's
solution of Colebrook's equation) at the pipe's roughness. The particles feel G as their buoyancy
(p.rho_buoy = G/g). Each particle's fluid force over the last interval is exact, from its momentum:
m dv = (V G - m g + F_fluid + F_contact) dt, the contact impulses taken from the wall and pair
contact records (the steppers' own quadrature). Slab values are shared and read back by the linear
(cloud-in-cell) weights of ``slab_weights``. The coupling is explicit: G, u_f and the voidage are
updated at every macro step's end and held over the next.
"""

import math
from typing import NamedTuple

import numpy as np

from orelift._jit import kernel
from orelift.core.dispersion import DISPERSION_PIPE

# the smallest voidage the drag correction and the continuity are evaluated at (Di Felice's data
# reach eps ~ 0.4)
MIN_VOIDAGE = 0.3

FLOW_VELOCITY, FLOW_FLUX, FLOW_FLUID_FLUX = 0, 1, 2
FLOW_CONTROLS = {"velocity": FLOW_VELOCITY, "flux": FLOW_FLUX, "fluid_flux": FLOW_FLUID_FLUX}

# constants of the section (``consts``)
K_RHO_F, K_MU_F, K_DIAMETER, K_BULK_RATIO, K_WINDOW_START, K_RHO_SOLID = range(6)
N_CONSTS = 6
# per slab (``slabs``): eps u at the last update, G, u_f, the wall shear stress
SL_EPS_U, SL_G, SL_U, SL_TAU = range(4)
N_SLAB = 4
# per particle (``held``): v_z and the axial contact impulse (wall and pair) so far at the last
# update, the part of it from contact records already closed and the wall's part
H_VZ, H_IMPULSE, H_CLOSED, H_WALL_CLOSED = range(4)
N_HELD = 4
# running values and window integrals (``sums``)
(
    U_T_LAST,  # time of the last update
    U_G,  # the section's mean G, applied since the last update [Pa/m]
    U_FRICTION,  # the fluid's wall friction since then, 4 tau_w / D averaged over the slabs [Pa/m]
    U_FLUID_VELOCITY,  # the fluid's mean interstitial velocity since then [m/s]
    U_FLUX,  # j at the last update [m/s]
    U_MOMENTUM,  # the mixture's axial momentum at the last update [kg m/s]
    U_IMPULSE,  # the wall contacts' axial impulse on the solids, summed over all particles, so far [N s]
    U_WINDOW_T0,  # the first update in the averaging window (NaN before it)
    U_WINDOW_MOMENTUM,  # the mixture's momentum then
    U_WINDOW_IMPULSE,  # the wall contacts' impulse then
    I_G,  # integrals over the window of the applied G, the friction, u_f and j
    I_FRICTION,
    I_FLUID_VELOCITY,
    I_FLUX,
    U_CONTINUITY,  # the largest |eps u_f + q_s - j_m| / max(j_m, 1e-300) of any slab at any update
    U_UPDATES,
    U_ROW,  # the next row of ``series``
    U_Z,  # the solids' volume-weighted mean elevation (unwrapped) at the last update [m]
    U_WINDOW_Z,  # and at the window's first update
) = range(19)
N_SUMS = 19
# a row of ``series`` (at the output times): the values held there, G, its friction part, u_f
SE_G, SE_FRICTION, SE_FLUID_VELOCITY = range(3)
N_SERIES = 3


@kernel(inline="always")
def slab_weights(z, length, width, n_slabs):
    """(s0, s1, w1): the two slabs whose centres bracket elevation z in the periodic section and
    the weight of the upper one (cloud in cell: linear in z)."""
    s = (z - length * math.floor(z / length)) / width - 0.5
    s0 = int(math.floor(s))
    w1 = s - s0
    return s0 % n_slabs, (s0 + 1) % n_slabs, w1


@kernel
def flux_at(table, t):
    """j(t) of the flux table (row 0 the times, row 1 the fluxes), linear between its rows."""
    return np.interp(t, table[0], table[1])


@kernel
def friction_at(friction, re):
    """The Darcy friction factor at Reynolds number re from the table (row 0 log10 Re, row 1
    log10 f_D), linear in the logarithms (exact in the laminar range)."""
    return 10.0 ** np.interp(math.log10(max(re, 1e-300)), friction[0], friction[1])


@kernel
def contact_impulses(events, st, pair_events, n_pair_events, counted, held, total, wall):
    """Each particle's axial contact impulse so far into ``total`` (wall and pair: the impulse of
    every record it is in, a pair's on its partner with the opposite sign) and the wall's part
    into ``wall``. The records not yet closed are summed afresh; the closed ones once, into
    ``held[:, H_CLOSED]`` and ``held[:, H_WALL_CLOSED]``, ``counted[i]`` (wall, pair) moving past
    them."""
    n = total.shape[0]
    for i in range(n):
        total[i] = held[i, H_CLOSED]
        wall[i] = held[i, H_WALL_CLOSED]
    for i in range(n):
        for r in range(counted[i, 0], st[i].n_ev):
            ev = events[i, r]
            total[i] += ev.impulse[2]
            wall[i] += ev.impulse[2]
            if r == counted[i, 0] and not math.isnan(ev.t_end):
                held[i, H_CLOSED] += ev.impulse[2]
                held[i, H_WALL_CLOSED] += ev.impulse[2]
                counted[i, 0] += 1
        for r in range(counted[i, 1], n_pair_events[i]):
            ev = pair_events[i, r]
            j = int(ev.particle_j)
            total[i] += ev.impulse[2]
            total[j] -= ev.impulse[2]
            if r == counted[i, 1] and not math.isnan(ev.t_end):
                held[i, H_CLOSED] += ev.impulse[2]
                held[j, H_CLOSED] -= ev.impulse[2]
                counted[i, 1] += 1


@kernel
def flow_update(first, t, states, swarm, pipe_radius, slab, flow):
    """The section's flow at time t from the particles' states (rows of ``states``): each slab's
    voidage, solids flux, fluid velocity (continuity), wall shear and pressure gradient (the
    fluid's momentum over the interval since the last update; with ``first``, at t = 0, the
    suspended mixture's weight and the wall friction), read back into every particle's p.u,
    p.rho_buoy (and p.ustar); the window integrals and the output rows up to t. ``flow``:
    ``SectionFlow``; ``swarm`` the particles' (``orelift.swarm.state.Swarm``)."""
    control, table, friction, consts, slabs, held, counted, sums, series = flow
    p_all, length, t_out = swarm.p_all, swarm.length, swarm.t_out
    n = states.shape[0]
    n_s = max(1, int(length / slab))
    width = length / n_s
    area = math.pi * pipe_radius * pipe_radius
    cell = area * width
    rho_f, mu_f, diameter = consts[K_RHO_F], consts[K_MU_F], consts[K_DIAMETER]
    g = p_all[0].g
    j = flux_at(table, t)
    dt = t - sums[U_T_LAST]
    total = np.empty(n)
    wall = np.empty(n)
    contact_impulses(
        swarm.events, swarm.st, swarm.pair_events, swarm.n_pair_events, counted, held, total, wall
    )
    solids = np.zeros(n_s)
    flux_s = np.zeros(n_s)
    reaction = np.zeros(n_s)
    momentum = 0.0
    impulse = 0.0
    z_volume = 0.0
    volume = 0.0
    for i in range(n):
        y = states[i]
        vol = math.pi / 6.0 * p_all[i].dp ** 3
        m = p_all[i].rho_p * vol
        s0, s1, w1 = slab_weights(y[2], length, width, n_s)
        f = 0.0
        if not first:  # the fluid force over the interval, from the particle's momentum
            f = (m * (y[5] - held[i, H_VZ]) - (total[i] - held[i, H_IMPULSE])) / dt + (
                m - vol * p_all[i].rho_buoy
            ) * g
        held[i, H_VZ] = y[5]
        held[i, H_IMPULSE] = total[i]
        solids[s0] += (1.0 - w1) * vol
        solids[s1] += w1 * vol
        flux_s[s0] += (1.0 - w1) * vol * y[5]
        flux_s[s1] += w1 * vol * y[5]
        reaction[s0] += (1.0 - w1) * f
        reaction[s1] += w1 * f
        momentum += m * y[5]
        z_volume += vol * y[2]
        volume += vol
        impulse += wall[i]
    eps_u = np.empty(n_s)
    conv = np.empty(n_s)
    eps = np.empty(n_s)
    worst = 0.0
    fluid_volume = 0.0
    u_mean = 0.0
    friction_mean = 0.0
    for s in range(n_s):
        eps[s] = max(MIN_VOIDAGE, 1.0 - solids[s] / cell)
        q = flux_s[s] / cell
        u = (j - q) / eps[s] if control[0] == FLOW_FLUX else j / eps[s]
        re = rho_f * abs(u) * diameter / mu_f
        slabs[s, SL_U] = u
        slabs[s, SL_TAU] = friction_at(friction, re) / 8.0 * rho_f * u * abs(u) if u != 0.0 else 0.0
        eps_u[s] = eps[s] * u
        conv[s] = eps[s] * u * u
        if control[0] == FLOW_FLUX:
            worst = max(worst, abs(eps[s] * u + q - j) / max(j, 1e-300))
        fluid_volume += eps[s]
        u_mean += eps[s] * u
        friction_mean += 4.0 * slabs[s, SL_TAU] / diameter / n_s
    u_mean /= fluid_volume
    g_mean = 0.0
    for s in range(n_s):
        wall_shear = slabs[s, SL_TAU] * math.pi * diameter * width
        if first:  # the suspended mixture's weight and the wall friction
            rho_m = eps[s] * rho_f + (1.0 - eps[s]) * consts[K_RHO_SOLID]
            slabs[s, SL_G] = rho_m * g + wall_shear / cell
        else:
            inertia = (eps_u[s] - slabs[s, SL_EPS_U]) / dt
            if n_s > 2:
                inertia += (conv[(s + 1) % n_s] - conv[s - 1]) / (2.0 * width)
            slabs[s, SL_G] = (
                rho_f * g + (wall_shear + reaction[s]) / (eps[s] * cell) + rho_f * inertia / eps[s]
            )
        slabs[s, SL_EPS_U] = eps_u[s]
        g_mean += slabs[s, SL_G] / n_s
    momentum += rho_f * u_mean * fluid_volume * cell
    pipe = swarm.o[0].dispersion == DISPERSION_PIPE
    for i in range(n):
        s0, s1, w1 = slab_weights(states[i, 2], length, width, n_s)
        u = (1.0 - w1) * slabs[s0, SL_U] + w1 * slabs[s1, SL_U]
        p_all[i].u = u / consts[K_BULK_RATIO]
        p_all[i].rho_buoy = ((1.0 - w1) * slabs[s0, SL_G] + w1 * slabs[s1, SL_G]) / g
        if pipe:  # the friction velocity of the slabs' mean flow
            tau = (1.0 - w1) * abs(slabs[s0, SL_TAU]) + w1 * abs(slabs[s1, SL_TAU])
            p_all[i].ustar = max(math.sqrt(tau / rho_f), 1e-12)
    _account(
        first,
        t,
        dt,
        j,
        momentum,
        impulse,
        z_volume / volume,
        g_mean,
        friction_mean,
        u_mean,
        worst,
        t_out,
        consts,
        sums,
        series,
    )


@kernel
def _account(
    first,
    t,
    dt,
    j,
    momentum,
    impulse,
    z_mean,
    g_mean,
    friction_mean,
    u_mean,
    worst,
    t_out,
    consts,
    sums,
    series,
):
    """The window integrals of the interval that ended at t (its applied values), the output rows
    it covers, and the new values to apply from t."""
    if not first:
        if not math.isnan(sums[U_WINDOW_T0]):
            sums[I_G] += sums[U_G] * dt
            sums[I_FRICTION] += sums[U_FRICTION] * dt
            sums[I_FLUID_VELOCITY] += sums[U_FLUID_VELOCITY] * dt
            sums[I_FLUX] += 0.5 * (sums[U_FLUX] + j) * dt
        row = int(sums[U_ROW])
        while row < t_out.shape[0] and t_out[row] < t * (1.0 - 1e-12):
            series[row, SE_G] = sums[U_G]
            series[row, SE_FRICTION] = sums[U_FRICTION]
            series[row, SE_FLUID_VELOCITY] = sums[U_FLUID_VELOCITY]
            row += 1
        sums[U_ROW] = row
    if math.isnan(sums[U_WINDOW_T0]) and t >= consts[K_WINDOW_START]:
        sums[U_WINDOW_T0] = t
        sums[U_WINDOW_MOMENTUM] = momentum
        sums[U_WINDOW_IMPULSE] = impulse
        sums[U_WINDOW_Z] = z_mean
    sums[U_T_LAST] = t
    sums[U_G] = g_mean
    sums[U_FRICTION] = friction_mean
    sums[U_FLUID_VELOCITY] = u_mean
    sums[U_FLUX] = j
    sums[U_MOMENTUM] = momentum
    sums[U_IMPULSE] = impulse
    sums[U_Z] = z_mean
    sums[U_CONTINUITY] = max(sums[U_CONTINUITY], worst)
    sums[U_UPDATES] += 1.0
    row = int(sums[U_ROW])
    if row < t_out.shape[0] and abs(t_out[row] - t) <= 1e-12 * max(t, 1.0):
        series[row, SE_G] = g_mean
        series[row, SE_FRICTION] = friction_mean
        series[row, SE_FLUID_VELOCITY] = u_mean


def friction_table(roughness: float, diameter: float) -> np.ndarray:
    """(2, 361): log10 Re over [0, 9] and log10 of the Darcy friction factor there, from the
    ``fluids`` library (64/Re below its laminar transition, Clamond's Colebrook above) at the
    relative roughness e/D."""
    from fluids.friction import friction_factor

    log_re = np.linspace(0.0, 9.0, 361)
    f = [friction_factor(Re=10.0**x, eD=roughness / diameter) for x in log_re]
    return np.array([log_re, np.log10(f)])


def bulk_ratio(case) -> float:
    """The power-law profile's section mean over its axis velocity (``bulk_velocity`` at U = 1)."""
    from orelift.core.params import bulk_velocity

    unit = case.model_copy(deep=True)
    unit.riser.__dict__["axial_velocity"] = 1.0
    return bulk_velocity(unit)


def flux_case(case, solids_fraction: float):
    """The case whose axis velocity gives the prescribed flux at t = 0 (particles released at rest
    relative to that flow): j_m, or j_f / eps with a prescribed fluid flux."""
    j0 = float(case.flow.table()[1, 0])
    if case.flow.control == "fluid_flux":
        j0 /= 1.0 - solids_fraction
    c = case.model_copy(deep=True)
    c.riser.__dict__["axial_velocity"] = j0 / bulk_ratio(case)
    return c


class SectionFlow(NamedTuple):
    """The coupled section's flow that ``flow_update`` carries from one macro step to the next:
    the control (``FLOW_*``, one entry), the prescribed flux's table (t, j) and the friction
    factor's (Re, f_D), the constants (``K_*``), each slab's values (``SL_*``), each particle's
    held velocity and impulse (``H_*``) and its wall and pair records counted so far, the window
    integrals (``U_*``, ``I_*``) and the series at the output times (``S_*``)."""

    control: np.ndarray
    table: np.ndarray
    friction: np.ndarray
    consts: np.ndarray
    slabs: np.ndarray
    held: np.ndarray
    counted: np.ndarray
    sums: np.ndarray
    series: np.ndarray


def flow_arrays(case, n: int, n_out: int, rho_solid: float, slab: float) -> SectionFlow:
    """The section's flow (``SectionFlow``) for ``case`` at t = 0 (empty arrays of the same types
    with flow.control = "velocity")."""
    control = np.array([FLOW_CONTROLS[case.flow.control]], dtype=np.int64)
    sums = np.zeros(N_SUMS)
    sums[U_WINDOW_T0] = np.nan
    if control[0] == FLOW_VELOCITY:
        return SectionFlow(
            control,
            np.zeros((2, 2)),
            np.zeros((2, 2)),
            np.zeros(N_CONSTS),
            np.zeros((1, N_SLAB)),
            np.zeros((n, N_HELD)),
            np.zeros((n, 2), dtype=np.int64),
            sums,
            np.zeros((1, N_SERIES)),
        )
    consts = np.zeros(N_CONSTS)
    consts[K_RHO_F], consts[K_MU_F] = case.fluid.density, case.fluid.viscosity
    consts[K_DIAMETER] = case.riser.diameter
    consts[K_BULK_RATIO] = bulk_ratio(case)
    consts[K_WINDOW_START] = case.window_start
    consts[K_RHO_SOLID] = rho_solid
    n_slabs = max(1, int(case.swarm.length / slab))
    return SectionFlow(
        control,
        np.array(case.flow.table(), dtype=float),
        friction_table(case.riser.roughness, case.riser.diameter),
        consts,
        np.zeros((n_slabs, N_SLAB)),
        np.zeros((n, N_HELD)),
        np.zeros((n, 2), dtype=np.int64),
        sums,
        np.full((n_out, N_SERIES), np.nan),
    )


def distribution_parameter(case, profile) -> float:
    """Zuber & Findlay's (1965) C0 = <c u>/(<c><u>) over the pipe's section, from the swarm's
    time-averaged radial solids fraction (``profile``, annuli) and the fluid's axial profile
    (averaged over each annulus' area): above 1 where the solids gather in the faster core."""
    from orelift.core.params import _PROFILE_CODES
    from orelift.physics.flow import axial_profile

    rs = case.riser
    code, radius = _PROFILE_CODES[rs.profile], rs.diameter / 2
    held = flow = 0.0
    for r0, r1, c in profile[["r_inner", "r_outer", "solids_fraction"]].itertuples(index=False):
        r = np.sqrt(np.linspace(r0**2, r1**2, 9)[:-1] + (r1**2 - r0**2) / 16)  # equal-area midpoints
        u = np.mean(
            [axial_profile(code, 1.0, radius, rs.profile_exponent, rs.axis_smoothing, ri)[0] for ri in r]
        )
        area = r1**2 - r0**2
        held += c * area
        flow += c * u * area
    return flow / held / bulk_ratio(case)


def section_report(case, flow: SectionFlow, solids_fraction: float, rho_solid: float, profile) -> dict:
    """Over the averaging window (from the first update in it): -dp/dz and its parts in the
    mixture's momentum balance, the flows, slip and delivered concentration, and the pump head,
    hydraulic power and specific energy of a riser of riser.length (the pressure rise above the
    sea's water column, which the sea supplies at the intake)."""
    sums = flow.sums
    t0, t1 = sums[U_WINDOW_T0], sums[U_T_LAST]
    span = t1 - t0
    rho_f, g = case.fluid.density, 9.81 if case.forces.gravity else 0.0
    area = math.pi * case.riser.diameter**2 / 4
    volume = area * case.swarm.length
    gradient = sums[I_G] / span
    parts = {
        "fluid_weight": rho_f * g * (1.0 - solids_fraction),
        "solids_weight": rho_solid * g * solids_fraction,
        "fluid_wall_friction": sums[I_FRICTION] / span,
        "solids_wall_contacts": -(sums[U_IMPULSE] - sums[U_WINDOW_IMPULSE]) / (volume * span),
        "inertia": (sums[U_MOMENTUM] - sums[U_WINDOW_MOMENTUM]) / (volume * span),
    }
    v_s = (sums[U_Z] - sums[U_WINDOW_Z]) / span
    u_f = sums[I_FLUID_VELOCITY] / span
    j = sums[I_FLUX] / span
    j_m = j if case.flow.control == "flux" else j + solids_fraction * v_s
    excess = gradient - rho_f * g
    rise = excess * case.riser.length
    power = rise * j_m * area
    solids_flow = rho_solid * solids_fraction * v_s * area  # kg/s
    return {
        "control": case.flow.control,
        "window": [float(t0), float(t1)],
        "mixture_flux": j_m,
        "fluid_flux": j_m - solids_fraction * v_s,
        "in_situ_concentration": solids_fraction,
        "delivered_concentration": solids_fraction * v_s / j_m if j_m > 0 else math.nan,
        "solids_velocity": v_s,
        "fluid_velocity": u_f,
        "slip_velocity": u_f - v_s,
        "slip_ratio": u_f / v_s if v_s != 0 else math.nan,
        "distribution_parameter": distribution_parameter(case, profile),
        "pressure_gradient": gradient,
        "pressure_gradient_parts": parts,
        "balance_residual": (gradient - sum(parts.values())) / gradient,
        "riser_length": case.riser.length,
        "pressure_rise_above_water": rise,
        "pump_head_m_water": rise / (rho_f * g) if g > 0 else math.nan,
        "hydraulic_power_W": power,
        "solids_flow_t_per_h": solids_flow * 3.6,
        "specific_energy_kWh_per_t": power / solids_flow / 3600.0 if solids_flow > 0 else math.nan,
        "continuity_error": float(sums[U_CONTINUITY]),
        "updates": int(sums[U_UPDATES]),
    }
