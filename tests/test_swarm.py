"""The swarm: one particle is the single-particle run, pair contacts follow Hertz and honour the
restitution with momentum conserved, a dilute swarm gives the single-particle metrics, and a
homogeneous suspension settles as Richardson and Zaki found (docs/model.md §7)."""

import math

import numba
import numpy as np
import pytest

from conftest import VACUUM
from orelift.config import ConfigError, from_toml, load_case, to_toml
from orelift.core.integrator import W_LOAD, W_STATE
from orelift.physics.contact import equivalent_modulus, hertz_contact_time
from orelift.simulate import simulate
from orelift.swarm.checkpoint import run_checkpointed
from orelift.swarm.cluster import PAIR_RECORD_TYPE
from orelift.swarm.driver import keep_state, restore_marked
from orelift.swarm.result import open_swarm
from orelift.swarm.rollback import pair_rows_first, snapshot_width
from orelift.swarm.simulate import SwarmRun, simulate_swarm
from orelift.validation.contact import VERLET

D_P, RHO_P = 0.015, 2000.0
# the impact steps at the single particle's t_c/100 (a swarm's default: the multirate step at t_c/30)
DORMAND_PRINCE = {"solver.impact_step": "dormand_prince", "solver.contact_steps": 100}
MULTIRATE = {**VERLET, "solver.contact_steps": 100}
SWARM_STEPPING = {**VERLET, "solver.contact_steps": 30}
METRICS = ("xr_am_over_D", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U", "collisions_per_period")


@pytest.mark.parametrize(
    "forces",
    [{}, {"forces.history": True}, {"forces.rotation": True}, {"forces.turbulent_dispersion": "pipe"}],
)
def test_one_particle_is_the_single_particle_run(forces):
    """Trajectory and metrics of a swarm of one equal simulate()'s (to 1e-9; in fact bit for bit:
    a lone particle is never interrupted), with the history force, spin or the random walk (the
    swarm's particle 0 draws the single run's stream) too."""
    case = load_case(
        None,
        {
            "riser.motion.frequency": 1.5,
            "run.periods": 10,
            "run.samples_per_period": 40,
            "release.x": 0.01,
            **forces,
        },
    )
    swarm = simulate_swarm(case)
    single = simulate(case)
    assert swarm.ok and single.ok and swarm.dataset.sizes["particle"] == 1
    t = swarm.dataset["time"].to_numpy()
    idx = np.searchsorted(single.dataset["time"].to_numpy(), t)
    ref = single.dataset["particle_position"].to_numpy()[idx]
    got = np.column_stack([swarm.dataset[v].to_numpy()[0] for v in ("x", "y", "z")])
    assert np.abs(got - ref).max() <= 1e-9 * np.abs(ref).max()
    for k in METRICS + ("phase",):
        assert swarm.per_particle[k][0] == pytest.approx(single.metrics[k], rel=1e-9, abs=1e-12)
    assert swarm.metrics["wall_collisions_per_particle_per_period"] == single.metrics["collisions_per_period"]


def test_members_of_a_group_keep_their_own_history_force():
    """Two spheres released side by side 0.5 mm apart, sliding past each other without touching:
    integrated as one group at first, each still follows its own single-particle run with the
    history force (its modes committed on the group's steps), to 5e-7 m over a period."""
    common = {
        "riser.motion.amplitude": 0.0,
        "riser.motion.frequency": 2.0,
        "run.periods": 1,
        "forces.history": True,
        "run.samples_per_period": 200,
    }
    case = load_case(
        None,
        {
            **common,
            "swarm.count": 2,
            "swarm.length": 0.5,
            "swarm.voidage_drag": "none",
            "swarm.buoyancy": "fluid",
            "swarm.samples_per_period": 200,
        },
    )
    x, vz = (-0.00775, 0.00775), (0.15, -0.15)
    res = simulate_swarm(case, [[x[0], 0.0, 0.2], [x[1], 0.0, 0.2]], [[0.0, 0.0, vz[0]], [0.0, 0.0, vz[1]]])
    assert res.ok and res.timing["particle_steps_in_groups"] > 0 and len(res.pair_contacts) == 0
    t = res.dataset["time"].to_numpy()
    for i in range(2):
        single = simulate(
            load_case(None, {**common, "release.x": x[i], "release.z": 0.2, "release.vz": vz[i]})
        )
        ts = single.dataset["time"].to_numpy()
        assert single.ok and np.allclose(ts, t, rtol=0, atol=1e-12)
        ref = single.dataset["particle_position"].to_numpy()
        got = np.column_stack([res.dataset[v].to_numpy()[i] for v in ("x", "y", "z")])
        assert np.abs(got - ref).max() <= 5e-7


@pytest.mark.parametrize("angle", [15.0, 45.0, 75.0])
def test_oblique_pair_impacts_with_spin_keep_momentum_and_angular_momentum(angle):
    """forces.rotation: a frictional oblique impact (no fluid) keeps the momentum and the angular
    momentum sum(m x × v + I ω) to 1e-12, loses energy, spins both spheres alike, and in gross
    slip (75°) gives each the spin of the impulse μ J_n at its radius, J_n = (1 + e) M v_n."""
    case = load_case(
        None,
        {
            **VACUUM,
            "forces.rotation": True,
            "forces.spin_lift": False,
            "fluid.density": 1e-9,
            "swarm.count": 2,
            "riser.motion.amplitude": 0.0,
            "riser.diameter": 0.5,
            "riser.motion.frequency": 40.0,
            "run.periods": 2,
            "swarm.length": 0.5,
            "contact.friction": 0.3,
            "contact.restitution": 0.9,
        },
    )
    a, v = math.radians(angle), 1.0
    res = simulate_swarm(
        case,
        [[0, 0, 0.1], [D_P * math.sin(a), 0, 0.1 + D_P * math.cos(a) + 0.005]],
        [[0, 0, v / 2], [0, 0, -v / 2]],
    )
    assert res.ok and len(res.pair_contacts) == 1
    ds = res.dataset
    m = RHO_P * math.pi / 6 * D_P**3
    inertia = 0.1 * m * D_P**2
    x, u, w = (
        np.stack([ds[c].to_numpy() for c in names], -1)
        for names in (("x", "y", "z"), ("vx", "vy", "vz"), ("wx", "wy", "wz"))
    )
    momentum = (m * u).sum(0)
    angular = (m * np.cross(x, u) + inertia * w).sum(0)
    scale = np.abs(m * np.cross(x, u)).sum(0).max()
    assert np.abs(momentum - momentum[0]).max() <= 1e-12 * m * v
    assert np.abs(angular - angular[0]).max() <= 1e-12 * scale
    energy = 0.5 * m * (u**2).sum(-1).sum(0) + 0.5 * inertia * (w**2).sum(-1).sum(0)
    assert energy[-1] < energy[0]
    spins = np.linalg.norm(w[:, -1], axis=1)
    assert spins[0] > 0 and spins[0] == pytest.approx(spins[1], rel=1e-9)
    if angle == 75.0:
        impulse = 0.3 * (m / 2) * (1 + 0.9) * v * math.cos(a)
        assert spins[0] == pytest.approx(0.5 * D_P * impulse / inertia, rel=0.01)


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="needs two threads")
def test_swarm_does_not_depend_on_the_thread_count():
    """The groups of a macro step are independent: one thread or two give the same swarm, bit for
    bit (a parallel sum of the solid volume once made the mixture density, and so everything,
    depend on the number of threads)."""
    case = load_case(
        None,
        {
            "riser.motion.frequency": 1.5,
            "riser.motion.amplitude": 0.1,
            "swarm.count": 40,
            "swarm.length": 0.3,
            "run.periods": 1,
        },
    )
    runs = []
    threads = numba.get_num_threads()
    try:
        for n in (1, 2):
            numba.set_num_threads(n)
            runs.append(simulate_swarm(case))
    finally:
        numba.set_num_threads(threads)
    one, two = runs
    assert one.ok and len(one.pair_contacts) > 0 and len(one.wall_contacts) > 0
    assert np.array_equal(one.dataset["x"].to_numpy(), two.dataset["x"].to_numpy())
    assert one.timing["particle_steps"] == two.timing["particle_steps"]


def head_on(speed, restitution, normal_force, **solver):
    """Two spheres on the axis of a still riser, closing along z at ``speed``, fluid forces off
    (``solver``: extra settings, as ``MULTIRATE``)."""
    case = load_case(
        None,
        {
            **VACUUM,
            **solver,
            "swarm.count": 2,
            "riser.motion.amplitude": 0.0,
            "riser.diameter": 0.5,
            "riser.motion.frequency": 40.0,
            "run.periods": 2,
            "swarm.length": 0.5,
            "contact.restitution": restitution,
            "contact.normal_force": normal_force,
        },
    )
    gap = 0.5 * speed * 0.01  # they meet after 10 ms
    res = simulate_swarm(
        case, [[0, 0, 0.1], [0, 0, 0.1 + D_P + gap]], [[0, 0, speed / 2], [0, 0, -speed / 2]]
    )
    return case, res


@pytest.mark.parametrize("solver", [DORMAND_PRINCE, MULTIRATE], ids=["dormand_prince", "verlet"])
@pytest.mark.parametrize("normal_force", ["clipped", "attractive"])
@pytest.mark.parametrize("speed", [0.1, 0.5, 2.0])
def test_head_on_pair_restitution_and_momentum(speed, normal_force, solver):
    """Rebound/impact = e +- 0.002 and the momentum kept to 1e-12, by either impact step."""
    case, res = head_on(speed, 0.76, normal_force, **solver)
    assert res.ok
    (row,) = res.pair_contacts.itertuples()
    assert row.impact_normal_speed == pytest.approx(speed, rel=1e-6)
    assert row.rebound_normal_speed / row.impact_normal_speed == pytest.approx(0.76, abs=0.002)
    assert row.steps >= 50
    vz = res.dataset["vz"].to_numpy()
    assert abs(vz[:, -1].sum() - vz[:, 0].sum()) <= 1e-12 * np.abs(vz[:, 0]).sum()  # equal masses


@pytest.mark.parametrize("normal_force", ["clipped", "attractive"])
@pytest.mark.parametrize("restitution", [0.2, 0.76])
def test_head_on_pair_restitution_by_the_multirate_step_at_t_c_over_30(restitution, normal_force):
    """At a third of the default contact steps the multirate pair impact still keeps e +- 0.002
    and the momentum to 1e-12 (its onset and close by Dormand-Prince, ``in_verlet_phase``)."""
    for speed in (0.1, 2.0):
        _, res = head_on(speed, restitution, normal_force, **SWARM_STEPPING)
        (row,) = res.pair_contacts.itertuples()
        assert row.rebound_normal_speed / row.impact_normal_speed == pytest.approx(restitution, abs=0.002)
        assert row.steps < 80
        assert res.timing["contact_steps"] == 2 * row.steps  # both partners' steps in the contact
        vz = res.dataset["vz"].to_numpy()
        assert abs(vz[:, -1].sum() - vz[:, 0].sum()) <= 1e-12 * np.abs(vz[:, 0]).sum()


def stepping(case):
    """How ``case`` steps its impacts: the step and the steps per Hertz time."""
    return case.impact_step, case.contact_steps


def test_a_swarm_steps_its_impacts_by_the_multirate_step_at_t_c_over_30_unless_told():
    """One particle keeps Dormand-Prince at t_c/100 (the path checked against the exact
    solutions); a swarm defaults to the multirate step at t_c/30, as a DEM code steps its contacts
    (the run bit for bit the one that names them, which the check above holds to e +- 0.002), and
    to Dormand-Prince where spin needs the fluid at every stage; a named setting wins, also
    through the case's TOML."""
    assert stepping(load_case(None, {})) == ("dormand_prince", 100)
    assert stepping(load_case(None, {"swarm.count": 2})) == ("verlet", 30)
    assert stepping(load_case(None, {"swarm.concentration": 0.05})) == ("verlet", 30)
    assert stepping(load_case(None, {"swarm.count": 2, "forces.rotation": True})) == ("dormand_prince", 30)
    named = load_case(None, {"swarm.count": 2, **DORMAND_PRINCE})
    assert stepping(named) == ("dormand_prince", 100)
    assert stepping(from_toml(to_toml(named))) == ("dormand_prince", 100)
    text = to_toml(load_case(None, {}))  # a single particle's whole file names no stepping
    assert "contact_steps" not in text and "impact_step" not in text
    _, default = head_on(0.5, 0.76, "clipped")
    _, multirate = head_on(0.5, 0.76, "clipped", **SWARM_STEPPING)
    _, full = head_on(0.5, 0.76, "clipped", **DORMAND_PRINCE)
    assert default.pair_contacts.equals(multirate.pair_contacts)
    assert default.timing["rhs_evaluations"] == multirate.timing["rhs_evaluations"]
    assert default.timing["rhs_evaluations"] < 0.7 * full.timing["rhs_evaluations"]


@pytest.mark.parametrize("solver", [DORMAND_PRINCE, MULTIRATE], ids=["dormand_prince", "verlet"])
def test_a_member_that_cannot_reach_an_impact_waits_it_out_alone(solver):
    """A third sphere 0.1 mm beside one of a head-on pair, moving off sideways at 0.5 m/s, is in
    the pair's group for the macro step (it may reach them within it) but not within the impact:
    it waits the impact out on its own stepper and rejoins the group after it (docs/model.md
    §7.1). So it takes a handful of steps where the pair takes t_c/N ones; its motion is free
    flight, the pair's impact keeps e and the momentum."""
    speed, gap = 0.5, 2e-4  # the pair meets at 0.4 ms
    case = load_case(
        None,
        {
            **VACUUM,
            **solver,
            "swarm.count": 3,
            "riser.motion.amplitude": 0.0,
            "riser.diameter": 0.5,
            "riser.motion.frequency": 1 / 1.5e-3,
            "run.periods": 1,
            "swarm.macro_step": 1.5e-3,  # one macro step: the pair and the third part within it
            "swarm.length": 0.5,
        },
    )
    res = simulate_swarm(
        case,
        [[0, 0, 0.1], [0, 0, 0.1 + D_P + gap], [D_P + 1e-4, 0, 0.1]],
        [[0, 0, speed / 2], [0, 0, -speed / 2], [0.5, 0, speed / 2]],
    )
    assert res.ok and res.timing["macro_steps"] == 1 and res.timing["largest_group"] == 3
    (row,) = res.pair_contacts.itertuples()
    assert row.rebound_normal_speed / row.impact_normal_speed == pytest.approx(0.76, abs=0.002)
    steps = res.dataset["steps"].to_numpy()
    assert steps[0] > case.contact_steps and steps[1] > case.contact_steps
    assert steps[2] < 20
    v = np.stack([res.dataset[c].to_numpy() for c in ("vx", "vy", "vz")])  # (component, particle, sample)
    np.testing.assert_array_equal(v[:, 2, -1], v[:, 2, 0])  # no force ever reached it
    assert abs(v[2, :2, -1].sum() - v[2, :2, 0].sum()) <= 1e-12 * speed


def test_pair_impacts_by_the_multirate_step_take_one_evaluation_a_step():
    """With ``solver.impact_step = "verlet"`` a group in an impact takes one right-hand side a
    step instead of six: the head-on impact's run takes under 0.7 of the evaluations (0.59
    measured, its free flight and the impact's first steps unchanged), its rebound within 1e-3 of
    the Dormand-Prince one."""
    _, full = head_on(0.5, 0.76, "clipped", **DORMAND_PRINCE)
    _, multi = head_on(0.5, 0.76, "clipped", **MULTIRATE)
    assert multi.timing["rhs_evaluations"] < 0.7 * full.timing["rhs_evaluations"]
    (a,), (b,) = full.pair_contacts.itertuples(), multi.pair_contacts.itertuples()
    assert b.rebound_normal_speed == pytest.approx(a.rebound_normal_speed, rel=1e-3)
    assert b.rebound_normal_speed != a.rebound_normal_speed


@pytest.mark.parametrize(
    "solver", [DORMAND_PRINCE, MULTIRATE, {}], ids=["dormand_prince", "verlet", "swarm_default"]
)
@pytest.mark.parametrize("speed", [0.1, 2.0])
def test_elastic_pair_contact_time_and_overlap_are_hertz(speed, solver):
    """e = 1: contact time 2.868 (M^2/(R E^2 v))^(1/5) and peak overlap (15 M v^2/(16 E sqrt R))^(2/5)
    of two spheres (R = d/4, M = m/2, E_eq of two particles) within 1 %."""
    _, res = head_on(speed, 1.0, "clipped", **solver)
    (row,) = res.pair_contacts.itertuples()
    m = RHO_P * math.pi / 6 * D_P**3
    e_eq = equivalent_modulus(60e9, 0.26, 60e9, 0.26)
    assert row.duration == pytest.approx(hertz_contact_time(m / 2, D_P / 4, e_eq, speed), rel=0.01)
    peak = (15 * (m / 2) * speed**2 / (16 * e_eq * math.sqrt(D_P / 4))) ** 0.4
    assert row.max_overlap == pytest.approx(peak, rel=0.01)


@pytest.mark.parametrize(
    "solver", [DORMAND_PRINCE, MULTIRATE, {}], ids=["dormand_prince", "verlet", "swarm_default"]
)
@pytest.mark.parametrize("angle", [15.0, 45.0, 75.0])
def test_oblique_pair_impacts_never_gain_energy(angle, solver):
    """Frictional oblique impacts (impact angle to the line of centres) lose kinetic energy and
    keep the momentum, by either impact step."""
    case = load_case(
        None,
        {
            **VACUUM,
            **solver,
            "swarm.count": 2,
            "riser.motion.amplitude": 0.0,
            "riser.diameter": 0.5,
            "riser.motion.frequency": 40.0,
            "run.periods": 2,
            "swarm.length": 0.5,
            "contact.friction": 0.3,
            "contact.restitution": 0.9,
        },
    )
    a = math.radians(angle)
    v = 1.0
    offset = D_P * math.sin(a)  # lateral offset of the centres at contact: impact angle a
    res = simulate_swarm(
        case, [[0, 0, 0.1], [offset, 0, 0.1 + D_P * math.cos(a) + 0.005]], [[0, 0, v / 2], [0, 0, -v / 2]]
    )
    assert res.ok and len(res.pair_contacts) == 1
    ds = res.dataset
    vel = np.stack([ds[c].to_numpy() for c in ("vx", "vy", "vz")], axis=-1)  # (particle, time, 3)
    rel0, rel1 = vel[0, 0] - vel[1, 0], vel[0, -1] - vel[1, -1]
    assert rel1 @ rel1 < rel0 @ rel0  # relative kinetic energy (equal masses) only falls
    assert np.abs(vel[:, -1].sum(axis=0) - vel[:, 0].sum(axis=0)).max() < 1e-12


def test_dilute_swarm_gives_the_single_particle_metrics():
    """At 0.1 % solids the particles settle to the single particle's periodic motion: the swarm's
    mean of each metric (30)-(34) within 1 % (the collision phase within 0.01 of a period). The
    suspension's drag and buoyancy at this fraction raise v_pz,ave by 0.3-1 % (each particle
    feels the local fraction, its own volume included); without them every particle's metrics
    are the single particle's to 1e-5, and the wall's wear at the swarm's own solids flow is the
    single particle's dilute-flow wear at that flow (to 1e-3: that one spreads the impacts over
    the riser by v_pz,ave, a trapezoidal mean of 40 samples a period, the swarm's flow is its
    particles' exact mean rise)."""
    base = {"riser.motion.frequency": 1.5, "run.samples_per_period": 40}
    single = simulate(load_case(None, {**base, **SWARM_STEPPING}))  # impacts stepped as the swarm's
    for extra, tol in (({}, 0.01), ({"swarm.voidage_drag": "none", "swarm.buoyancy": "fluid"}, 1e-5)):
        res = simulate_swarm(
            load_case(None, {**base, "swarm.concentration": 0.001, "swarm.length": 2.0, **extra})
        )
        assert res.ok and res.metrics["particles"] == 9
        for k in METRICS:
            values = res.per_particle[k] if tol < 1e-3 else res.metrics["per_particle"][k]["mean"]
            assert np.allclose(values, single.metrics[k], rtol=tol), k
        assert np.allclose(res.per_particle["phase"], single.metrics["phase"], atol=0.01)
    flow = (
        res.wear["solids_flow_t_per_h"] / single.case.wear.solids_flow
    )  # the swarm's flow in the single's units
    assert res.wear["mean_impact_speed"] == pytest.approx(single.wear["mean_impact_speed"], rel=1e-5)
    for k in ("impacts_per_metre_per_second", "mean_thinning_mm_per_year"):
        assert res.wear[k] > 0 and res.wear[k] == pytest.approx(flow * single.wear[k], rel=1e-3), k


def settling(concentration, buoyancy="mixture", drag="di_felice1994"):
    """Settling velocity of a homogeneous periodic suspension in still fluid, d/D = 0.04, in the
    frame of zero net volume flux."""
    case = load_case(
        None,
        {
            "riser.diameter": 0.375,
            "riser.axial_velocity": 0.0,
            "riser.motion.amplitude": 0.0,
            "riser.motion.frequency": 2.0,
            "run.periods": 2,
            "run.averaging_periods": 1,
            "swarm.concentration": concentration,
            "swarm.buoyancy": buoyancy,
            "swarm.voidage_drag": drag,
            "swarm.length": 0.05 if concentration > 0.01 else 1.0,
        },
    )
    res = simulate_swarm(case)
    assert res.ok
    return res.metrics["settling_velocity_zero_flux_frame"], res.metrics["solids_fraction"]


def terminal_velocity_in_the_pipe():
    """The isolated particle's terminal velocity with the drag's wall factor of d/D = 0.04."""
    from scipy.optimize import brentq

    from orelift.core.params import pack
    from orelift.physics.drag import DRAG_PAPER, drag_factor_walls

    p, _, _ = pack(load_case(None, {"riser.diameter": 0.375}))
    vol = math.pi / 6 * D_P**3
    drag = lambda w: (
        3
        * math.pi
        * 1e-3
        * D_P
        * drag_factor_walls(DRAG_PAPER, 1e3 * D_P * w / 1e-3, p["k"], p["kf1"], p["kf2"])
        * w
    )
    return brentq(lambda w: drag(w) - (RHO_P - 1000.0) * vol * 9.81, 1e-6, 10.0, xtol=1e-14)


def test_hindered_settling_follows_richardson_zaki():
    """5-30 % solids: with the mixture's buoyancy the fitted exponent is Richardson-Zaki's 2.39 +- 0.15;
    with the pure fluid's about chi/2 = 1.8 (too little hindrance); a dilute swarm (0.1 %) settles
    at the single particle's terminal velocity within 2 %."""
    v_t = terminal_velocity_in_the_pipe()
    dilute, _ = settling(0.001)
    assert dilute == pytest.approx(v_t, rel=0.02)
    for buoyancy, low, high in (("mixture", 2.24, 2.54), ("fluid", 1.6, 2.0)):
        eps, v = [], []
        for phi in (0.05, 0.1, 0.2, 0.3):
            vs, fraction = settling(phi, buoyancy)
            eps.append(1 - fraction)
            v.append(vs)
        n = np.polyfit(np.log(eps), np.log(np.array(v) / v_t), 1)[0]
        assert low <= n <= high, (buoyancy, n)


def test_richardson_zaki_drag_reproduces_its_exponent():
    """The 'richardson_zaki1954' drag, eps^-chi F(eps w) with chi = k n - 1 (k = 2 for the paper's
    constant C_D at Re_t ~ 1e4), settles a homogeneous suspension with Rowe's n(Re_t)."""
    from orelift.physics.voidage import richardson_zaki_chi, richardson_zaki_exponent

    v_t = terminal_velocity_in_the_pipe()
    re_t = 1e3 * D_P * v_t / 1e-3
    assert richardson_zaki_chi(D_P, RHO_P, 1000.0, 1e-3) == pytest.approx(
        2 * richardson_zaki_exponent(re_t) - 1, rel=0.01
    )
    eps, v = [], []
    for phi in (0.1, 0.3):
        vs, fraction = settling(phi, drag="richardson_zaki1954")
        eps.append(1 - fraction)
        v.append(vs)
    n = np.polyfit(np.log(eps), np.log(np.array(v) / v_t), 1)[0]
    assert n == pytest.approx(richardson_zaki_exponent(re_t), abs=0.05)


def test_zarr_store_round_trip(tmp_path):
    case = load_case(None, {"swarm.count": 3, "run.periods": 2, "riser.motion.frequency": 1.5})
    res = simulate_swarm(case)
    path = tmp_path / "swarm.zarr"
    res.save(path)
    ds, summary = open_swarm(path)
    assert ds.sizes["particle"] == 3 and ds.attrs["featureType"] == "trajectory"
    np.testing.assert_array_equal(ds["z"].to_numpy(), res.dataset["z"].to_numpy())
    assert summary["status"] == "ok" and summary["particles"] == 3
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # nothing half-written


@pytest.mark.parametrize(
    "overrides, words",
    [
        ({"swarm.count": 3, "swarm.concentration": 0.1}, "give one of them"),
        ({"swarm.count": 3, "solver.mode": "paper"}, "solver.mode"),
        ({"swarm.count": 3, "swarm.length": 0.03}, "3 d_max"),
        (
            {
                "swarm.count": 3,
                "swarm.size.distribution": "uniform",
                "swarm.size.low": 0.01,
                "swarm.size.high": 0.2,
            },
            "does not fit the pipe",
        ),
        ({"swarm.concentration": 0.5}, "swarm.concentration"),
        ({"swarm.count": 3, "swarm.size.distribution": "normal"}, "std is required"),
    ],
)
def test_bad_swarm_configurations_are_refused(overrides, words):
    with pytest.raises(ConfigError, match=words):
        load_case(None, overrides)


def test_distribution_far_outside_the_pipe_is_refused():
    case = load_case(None, {"swarm.count": 3, "swarm.size.distribution": "normal", "swarm.size.std": 0.2})
    with pytest.raises(ConfigError, match="keeps only"):
        simulate_swarm(case)


def test_too_dense_for_random_placement_is_refused():
    case = load_case(None, {"swarm.concentration": 0.35, "swarm.length": 0.1, "riser.diameter": 0.04})
    with pytest.raises(ConfigError, match="too dense"):
        simulate_swarm(case)


def test_size_distributions_are_reproducible_and_truncated():
    from orelift.swarm.population import population

    case = load_case(
        None,
        {
            "swarm.count": 400,
            "swarm.size.distribution": "lognormal",
            "swarm.size.sigma": 0.3,
            "swarm.seed": 7,
        },
    )
    d1, _ = population(case)
    d2, _ = population(case)
    np.testing.assert_array_equal(d1, d2)
    assert d1.max() < case.riser.diameter and np.median(d1) == pytest.approx(0.015, rel=0.05)


def test_a_group_falls_into_the_parts_that_cannot_reach_each_other():
    """A group splits into the parts that no partner of another part can reach before the
    horizon (the macro step's bound): a member out of reach of a pair in contact is a part of its
    own for 0.1 ms, not for 10 ms; and two contacts apart are two parts, each stepped on its own
    (so that neither pair is stepped at t_c/N for the other's impact)."""
    from orelift.core.params import N_STATE
    from orelift.swarm.cluster import group_parts
    from orelift.swarm.simulate import prepare_particles

    case = load_case(None, {"swarm.count": 4, "riser.motion.amplitude": 0.0, "swarm.length": 0.3})
    _, p_all, o, motion, _ = prepare_particles(case, None, None)

    def parts(states, pairs, pair_rec, wall_in, horizon):
        n = len(states)
        yy = np.zeros(n * N_STATE + 3 * len(pairs))
        for m, (x, z, vz) in enumerate(states):
            yy[m * N_STATE], yy[m * N_STATE + 2], yy[m * N_STATE + 5] = x, z, vz
        label = np.full(n, -1)
        args = (
            np.zeros_like(yy),
            np.arange(n),
            np.array(pairs),
            np.array(pair_rec),
            np.zeros(n, dtype=np.int64),
        )
        count = group_parts(
            0.0, horizon, yy, *args, np.array(wall_in), np.full(n, D_P / 2), p_all, o, motion, 0.3, label
        )
        return count, label.tolist()

    # the first two in contact; the third's gap 15 mm, its partners rebound at up to 2 x 0.5 m/s
    three = [(0.0, 0.1, 0.25), (0.0, 0.1 + D_P - 1e-5, -0.25), (0.03, 0.1, 0.0)]
    walls = [-0.0425, -0.0425, -0.0125]
    assert parts(three, [[0, 1], [0, 2], [1, 2]], [0, -1, -1], walls, 1e-4) == (2, [0, 0, 1])
    assert parts(three, [[0, 1], [0, 2], [1, 2]], [0, -1, -1], walls, 1e-2) == (1, [0, 0, 0])
    # two pairs in contact 0.1 m apart along the riser, a candidate pair between them
    four = three[:2] + [(0.0, 0.2, 0.25), (0.0, 0.2 + D_P - 1e-5, -0.25)]
    pairs = [[0, 1], [1, 2], [2, 3]]
    assert parts(four, pairs, [0, -1, 0], [-0.0425] * 4, 1e-4) == (2, [0, 0, 1, 1])
    assert parts(four, pairs, [0, -1, 0], [-0.0425] * 4, 0.1) == (1, [0, 0, 0, 0])


def test_full_contact_records_are_given_room(monkeypatch, tmp_path):
    """A macro step that fills a particle's contact records is put back and redone with twice the
    room: starting from one record per particle gives the run that had room from the start, bit
    for bit (the saved and restored stepper state is the whole state), and so does a streamed run
    (``orelift.swarm.stream``) that also moves its records to its store as they close."""
    case = load_case(
        None,
        {
            "riser.motion.frequency": 1.5,
            "riser.motion.amplitude": 0.1,
            "swarm.count": 40,
            "swarm.length": 0.3,
            "run.periods": 1,
        },
    )
    roomy = simulate_swarm(case)
    monkeypatch.setattr("orelift.swarm.simulate.swarm_event_capacity", lambda c, share=1.0: 1)
    tight = simulate_swarm(case)
    streamed = SwarmRun.start(case, window=16)
    run_checkpointed(tmp_path, streamed, case, None)
    for other in (tight, streamed.finish()):
        assert roomy.ok and other.ok and len(roomy.pair_contacts) > 40 and len(roomy.wall_contacts) > 40
        assert np.array_equal(roomy.dataset["x"].to_numpy(), other.dataset["x"].to_numpy())
        assert roomy.pair_contacts.equals(other.pair_contacts) and roomy.wall_contacts.equals(
            other.wall_contacts
        )
        assert roomy.timing["particle_steps"] == other.timing["particle_steps"]
        assert roomy.timing["macro_steps"] == other.timing["macro_steps"]


def test_a_contact_between_groups_is_redone_from_its_onset():
    """At 11 % solids the macro step's bound now and then fails to foresee a contact between two
    groups; found overlapping at the step's end, the two groups are put back and redone as one,
    so no contact's onset goes unresolved."""
    case = load_case(
        None,
        {
            "riser.motion.frequency": 1.5,
            "riser.motion.amplitude": 0.1,
            "swarm.count": 200,
            "swarm.length": 0.4,
            "run.periods": 1,
        },
    )
    res = simulate_swarm(case)
    assert res.ok and res.metrics["solids_fraction"] == pytest.approx(0.1125)
    assert res.timing["redone_contacts"] > 0
    assert res.timing["missed_contacts"] == 0


def test_a_macro_step_put_back_is_the_state_it_began_with():
    """The states kept at a macro step's start (``orelift.swarm.rollback``) put back: each
    stepper's state, first stage, load, terms, history, record, counters, dashpot constant and
    open wall contact record as they were, the pair records from the first open one, and the
    samples written since cleared (inlined into a parallel loop, the clearing was lost)."""
    run = SwarmRun.start(load_case(None, {"swarm.count": 6, "run.periods": 1}), None, None)
    s = run.swarm(run.t_out)
    n, rng = 6, np.random.default_rng(7)
    for arr in (s.work, s.k, s.terms, s.hs, s.samples):
        arr[...] = rng.normal(size=arr.shape)
    s.st["touching"][::2], s.st["n_ev"][:], s.st["i_out"][:] = 1, 3, 5
    s.events["t_start"][...] = rng.normal(size=s.events.shape)
    s.p_all["cn"][:] = rng.normal(size=n)
    s.counters[:] = rng.integers(0, 100, size=s.counters.shape)
    s.n_pair_events[:] = 2
    s.pair_events["t_start"][:, :2] = rng.normal(size=(n, 2))
    before = {name: getattr(s, name).copy() for name in ("terms", "hs", "st", "counters", "p_all", "events")}
    kept = s.work[:, [W_STATE, W_LOAD]].copy(), s.k[:, 0].copy(), s.pair_events[:, :2].copy()
    samples = s.samples.copy()
    saved = np.empty((n, snapshot_width(s)))
    pair_first = pair_rows_first(s.open_from, s.n_pair_events)
    pair_saved = np.empty(pair_first[n], dtype=PAIR_RECORD_TYPE)
    steps_before, alone = np.empty(n, dtype=np.int64), np.ones(n, dtype=np.int64)
    rows = (saved, pair_saved, pair_first, steps_before)
    for i in range(n):
        keep_state(i, rows, s, alone)
    for arr in (s.work, s.k, s.terms, s.hs):  # the macro step
        arr[...] = rng.normal(size=arr.shape)
    s.st["i_out"][:], s.counters[:], s.p_all["cn"][:] = 20, 0, 0.0
    s.events["t_start"][::2, 2] = 7.0
    s.pair_events["t_start"][:, :2] = 7.0
    restore_marked(np.ones(n, dtype=np.bool_), rows, s, alone)
    for name, value in before.items():
        assert getattr(s, name).tobytes() == value.tobytes(), name
    assert np.array_equal(s.work[:, [W_STATE, W_LOAD]], kept[0]) and np.array_equal(s.k[:, 0], kept[1])
    assert s.pair_events[:, :2].tobytes() == kept[2].tobytes()
    assert np.isnan(s.samples[:, 5:20]).all() and not np.isnan(s.samples[:, :5]).any()
    assert np.array_equal(s.samples[:, 20:], samples[:, 20:]) and not alone.any()


def test_a_chain_of_contacts_across_groups_is_redone_until_none_is_left():
    """A sphere hits the first of three at rest in a row, 0.1 mm apart, fluid forces off: inside
    one macro step the impact runs down the row, each sphere out of reach of the next when the
    step began (and when its group would let the next go on alone). Every contact found without
    a record at the step's end is redone with its groups as one, held together, until none is
    left: each impact is resolved from its onset, at the speed the restitution gives the one
    before it, momentum conserved (the previous code let the third sphere pass through the
    fourth, their contact never opened)."""
    e, speed, gap = 0.76, 1.0, 1e-4
    case = load_case(
        None,
        {
            **VACUUM,
            "swarm.count": 4,
            "riser.motion.amplitude": 0.0,
            "riser.diameter": 0.5,
            "riser.motion.frequency": 40.0,
            "run.periods": 1,
            "swarm.length": 0.5,
            "swarm.macro_step": 0.01,
            "contact.restitution": e,
        },
    )
    z = [0.1 + m * (D_P + gap) for m in range(4)]
    res = simulate_swarm(case, [[0, 0, zm] for zm in z], [[0, 0, speed], [0, 0, 0], [0, 0, 0], [0, 0, 0]])
    assert res.ok and res.timing["missed_contacts"] == 0 and res.timing["redone_contacts"] >= 2
    first = res.pair_contacts.groupby(["particle_i", "particle_j"]).first()  # the table runs in time
    assert {(0, 1), (1, 2), (2, 3)} <= set(first.index)
    chain = [first.loc[(m, m + 1), "impact_normal_speed"] for m in range(3)]
    assert chain == pytest.approx([speed * ((1 + e) / 2) ** m for m in range(3)], rel=5e-3)
    vz = res.dataset["vz"].to_numpy()
    assert abs(vz[:, -1].sum() - vz[:, 0].sum()) <= 1e-12 * vz[:, 0].sum()  # equal masses
    assert np.all(np.diff(res.dataset["z"].to_numpy()[:, -1]) > D_P)  # still in their order, none overlapping


def test_two_spheres_mirrored_about_the_plane_of_motion_stay_mirror_images():
    """Released at (0.02, +-0.009, 0.1) m at rest in the collision case, the two spheres touch each
    other and the wall (at the same instants) and stay exact mirror images in y (this case once
    ended non_finite, with one sphere's wall contact inside the pair's group)."""
    case = load_case(
        None,
        {
            "swarm.count": 2,
            "riser.motion.frequency": 1.5,
            "run.periods": 1,
            "swarm.length": 0.5,
            "swarm.voidage_drag": "none",
            "swarm.buoyancy": "fluid",
        },
    )
    res = simulate_swarm(case, positions=[[0.02, 0.009, 0.1], [0.02, -0.009, 0.1]])
    assert res.ok and len(res.pair_contacts) >= 3 and len(res.wall_contacts) >= 4
    ds = res.dataset
    assert np.array_equal(ds["x"][0], ds["x"][1]) and np.array_equal(ds["z"][0], ds["z"][1])
    assert np.array_equal(ds["y"][0], -ds["y"][1])
    walls = res.wall_contacts
    assert np.array_equal(
        walls[walls["particle"] == 0]["t_start"].to_numpy(),
        walls[walls["particle"] == 1]["t_start"].to_numpy(),
    )
