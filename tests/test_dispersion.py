"""Turbulent dispersion (docs/model.md §2.3): the walk's exact interval statistics, the
well-mixed criterion for tracers in the pipe's inhomogeneous turbulence, long-time dispersion
in homogeneous turbulence (Taylor 1921; crossing trajectories, Csanady 1963), determinism, and
the paper's model untouched when it is off."""

import math

import numba
import numpy as np
import pytest

from orelift.config import ConfigError, load_case, make_case
from orelift.core.dispersion import N_WALK, W_XI, local_turbulence, next_interval, refresh, walk_start
from orelift.core.params import S_FLUCTUATION, own_params, pack
from orelift.core.random_stream import normal_pair
from orelift.physics.turbulence import ou_interval, pipe_turbulence, seen_time_scales
from orelift.simulate import simulate, simulate_many

PIPE = {"forces": {"turbulent_dispersion": "pipe"}}


def test_interval_mean_and_end_have_the_exact_ornstein_uhlenbeck_statistics():
    """Over dt = 2 T_L (longer than the time scale) the held mean's variance is that of the
    integral of the process, 2 (x - 1 + e^-x) / x^2 for x = dt / T_L, and the end value is
    correlated e^-x with the start: the long-time dispersion is right whatever the interval."""
    n, t_l, dt = 200_000, 0.5, 1.0
    rng = np.random.default_rng(1)
    xi0 = rng.standard_normal(n)
    z = rng.standard_normal((n, 2))
    end, mean = np.array([ou_interval(x, 0.0, t_l, dt, a, b) for x, (a, b) in zip(xi0, z)]).T
    x = dt / t_l
    assert np.var(mean) == pytest.approx(2 * (x - 1 + math.exp(-x)) / x**2, rel=0.01)
    assert np.var(end) == pytest.approx(1.0, rel=0.01)
    assert np.mean(end * xi0) == pytest.approx(math.exp(-x), abs=0.01)


def test_random_stream_is_standard_normal_and_a_pure_function_of_its_counter():
    draws = np.array([normal_pair(7, 3, k) for k in range(50_000)]).ravel()
    assert abs(draws.mean()) < 0.01 and draws.std() == pytest.approx(1.0, abs=0.01)
    assert normal_pair(7, 3, 123) == normal_pair(7, 3, 123)
    assert normal_pair(7, 3, 123) != normal_pair(7, 4, 123) != normal_pair(8, 3, 123)


@numba.njit(parallel=True)
def _tracers(y0, t_sample, p, o, motion, radius, drift_on):
    """Fluid tracers moved by the walk alone (velocity = the fluctuation held over each interval;
    the riser at rest, so the mean flow is axial and leaves r alone), reflected perfectly at the
    pipe's wall (position and lateral velocity, Wilson & Flesch 1993). ``drift_on`` False omits
    the well-mixed drift (the walk the criterion rejects). Radii at the sample times. ``p`` and
    ``o`` are one-row record arrays (a record itself cannot enter a parallel loop)."""
    n = y0.shape[0]
    out = np.empty((n, t_sample.shape[0]))
    for i in numba.prange(n):
        y = y0[i].copy()
        mine = own_params(p[0])  # the tracer's own particle record, mine[0]
        walk = np.zeros(N_WALK)
        walk_start(walk, i, o[0])
        t = 0.0
        for j in range(t_sample.shape[0]):
            while t < t_sample[j]:
                dt = min(next_interval(t, y, mine[0], o[0], motion, walk), t_sample[j] - t)
                if drift_on:
                    refresh(t, dt, y, mine[0], o[0], motion, walk)
                    ux, uy = mine[0].ut_x, mine[0].ut_y
                else:  # the same walk without d sigma / dr
                    dx, dy, r, s_lat, s_ax, _, t_l, wx, wy, wz = local_turbulence(t, y, mine[0], o[0], motion)
                    tx, ty, _ = seen_time_scales(t_l, s_lat, walk[5], walk[6], walk[7])
                    walk[8] = dt
                    a, b = normal_pair(o[0].seed, i, 3 * int(walk[3]))
                    c, d = normal_pair(o[0].seed, i, 3 * int(walk[3]) + 1)
                    walk[3] += 1
                    walk[W_XI], mx = ou_interval(walk[W_XI], 0.0, tx, dt, a, b)
                    walk[W_XI + 1], my = ou_interval(walk[W_XI + 1], 0.0, ty, dt, c, d)
                    ux, uy = s_lat * mx, s_lat * my
                    mine[0].ut_x, mine[0].ut_y = ux, uy
                y[0] += ux * dt
                y[1] += uy * dt
                r = math.hypot(y[0], y[1])
                if r > radius:  # the image inside, and the radial velocity and xi turned inward
                    ex, ey = y[0] / r, y[1] / r
                    y[0] *= (2.0 * radius - r) / r
                    y[1] *= (2.0 * radius - r) / r
                    xn = walk[W_XI] * ex + walk[W_XI + 1] * ey
                    if xn > 0.0:
                        walk[W_XI] -= 2.0 * xn * ex
                        walk[W_XI + 1] -= 2.0 * xn * ey
                    un = ux * ex + uy * ey
                    mine[0].ut_x -= 2.0 * un * ex
                    mine[0].ut_y -= 2.0 * un * ey
                t += dt
                wx, wy, wz = local_turbulence(t, y, mine[0], o[0], motion)[7:]
                y[3] += wx  # a tracer moves with the fluid it sees
                y[4] += wy
                y[5] += wz
            out[i, j] = math.hypot(y[0], y[1])
    return out


def _radial_profile(drift_on: bool, n: int, last: float) -> np.ndarray:
    """Concentration of n tracers in 10 annuli of equal area, relative to uniform, time-averaged
    from 20 to ``last`` axis time scales after their release uniformly over the section."""
    case = make_case(
        {**PIPE, "particle": {"diameter": 1e-4, "density": 1000.0}, "riser": {"motion": {"amplitude": 0.0}}}
    )
    p, o, motion = pack(case)
    radius = case.riser.diameter / 2 - case.particle.diameter / 2
    rng = np.random.default_rng(5)
    r = radius * np.sqrt(rng.random(n))
    phi = 2 * math.pi * rng.random(n)
    y0 = np.zeros((n, 9))
    y0[:, 0], y0[:, 1] = r * np.cos(phi), r * np.sin(phi)
    t_axis = pipe_turbulence(0.0, case.riser.diameter / 2, p["ustar"], 1e-6)[3]
    t_sample = np.linspace(20, last, 21) * t_axis
    radii = _tracers(y0, t_sample, np.array([p]), np.array([o]), motion, radius, drift_on)
    counts, _ = np.histogram((radii / radius) ** 2, bins=10, range=(0, 1))
    return counts / counts.mean()


def test_tracers_stay_well_mixed_across_the_pipe():
    """Thomson's criterion: uniformly released tracers stay uniform over many time scales in the
    pipe's inhomogeneous turbulence (flat within 5 %), and without the drift d sigma / dr the
    same walk gathers them where sigma is small (on the axis): the test tells the two apart."""
    assert np.abs(_radial_profile(True, 4000, 30) - 1).max() < 0.05
    assert np.abs(_radial_profile(False, 1000, 20) - 1).max() > 0.15


def _unbounded(**forces):
    """Still, unbounded fluid with homogeneous turbulence of 0.05 m/s and T_L = 0.1 s."""
    return {
        "domain": "unbounded",
        "riser": {"axial_velocity": 0.0, "motion": {"amplitude": 0.0}},
        "forces": {
            "turbulent_dispersion": "homogeneous",
            "turbulence_intensity": 0.05,
            "turbulence_time_scale": 0.1,
            **forces,
        },
        "run": {"duration": 20.0, "output_step": 0.05, "periods": 20.0},
    }


def _dispersion(particle: dict, n: int = 400, first: int = 0, **forces) -> tuple[np.ndarray, float]:
    """Long-time dispersion coefficients (x, y, z) [m^2/s] of n particles (seeds first, first + 1,
    ...) from the growth of the variance of their displacements between lags of 1 and 3 s (10 and
    30 T_L), where it is linear, over every time origin; and the mean settling slip [m/s]."""
    cases = [
        make_case({**_unbounded(dispersion_seed=s), "particle": particle}) for s in range(first, first + n)
    ]
    results = simulate_many(cases, keep="series")
    assert all(r.status == "ok" for r in results)
    pos = np.stack([r.samples.states[:, :3] for r in results])  # (n, time, 3)
    t = results[0].samples.t
    step = t[1] - t[0]
    lag1, lag2 = round(1.0 / step), round(3.0 / step)
    msd = [np.var(pos[:, lag:] - pos[:, :-lag], axis=(0, 1)) for lag in (lag1, lag2)]
    slip = -np.mean(pos[:, -1, 2] - pos[:, 0, 2]) / (t[-1] - t[0])
    return (msd[1] - msd[0]) / (2 * (lag2 - lag1) * step), slip


def test_tracers_disperse_at_the_taylor_rate_in_homogeneous_turbulence():
    """Taylor (1921): the long-time dispersion coefficient of a tracer is u'^2 T_L (= 2.5e-4 m^2/s),
    within 5 % over the three directions (the walk redrawn every T_L / 20: homogeneous turbulence has
    no drift to resolve, and the held means are exact integrals at any interval)."""
    d, _ = _dispersion({"diameter": 2e-4, "density": 1000.0}, dispersion_step=1.0)
    assert d.mean() == pytest.approx(0.05**2 * 0.1, rel=0.05)  # isotropic: the three pooled
    assert d == pytest.approx(np.full(3, 0.05**2 * 0.1), rel=0.08)  # each, within its sampling error


def test_settling_particles_disperse_less_by_the_crossing_trajectories_effect():
    """Csanady (1963): a particle settling through the eddies at v_r disperses at
    u'^2 T_L / sqrt(1 + beta^2 v_r^2/u'^2) along its fall and u'^2 T_L / sqrt(1 + 4 beta^2 v_r^2/u'^2)
    across it (beta = 1), within 10 %; the settling sand grain slips at about 1.4 u'."""
    d, slip = _dispersion({"diameter": 5e-4, "density": 2650.0})
    q = (slip / 0.05) ** 2
    assert slip / 0.05 > 1.0
    across, along = 2.5e-4 / math.sqrt(1 + 4 * q), 2.5e-4 / math.sqrt(1 + q)
    assert d == pytest.approx([across, across, along], rel=0.10)


def test_off_leaves_the_fluid_seen_at_zero_and_on_moves_the_particle_off_the_axis():
    """Off (the default), the samples' fluctuation columns stay zero; on, a particle released on
    the axis of the unvibrated riser leaves it, where the time-mean flow alone keeps it exactly
    (the paper's 15 mm particle, heavy and slipping fast through the eddies, by about a millimetre
    in 10 s: the shear lift holds it near the axis)."""
    still = {"riser": {"motion": {"amplitude": 0.0}}, "run": {"periods": 10}}
    off = simulate(make_case(still))
    on = simulate(make_case({**still, **PIPE}))
    assert off.ok and on.ok
    assert off.samples.states.shape[1] == S_FLUCTUATION + 3
    assert not off.samples.states[:, S_FLUCTUATION:].any() and on.samples.states[:, S_FLUCTUATION:].any()
    r_off = np.hypot(off.samples.states[:, 0], off.samples.states[:, 1])
    r_on = np.hypot(on.samples.states[:, 0], on.samples.states[:, 1])
    assert r_off.max() == 0.0 and r_on.max() > 1e-4


def test_a_seed_gives_the_same_run_bit_for_bit_on_one_thread_or_two():
    cases = [
        make_case({**PIPE, "run": {"periods": 4}, "forces": {**PIPE["forces"], "dispersion_seed": s}})
        for s in (0, 1, 0)
    ]
    threads = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = simulate_many(cases, keep="series")
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = simulate_many(cases, keep="series")
    finally:
        numba.set_num_threads(threads)
    alone = simulate(cases[0])
    for a, b in zip(one, two):
        assert np.array_equal(a.samples.states, b.samples.states)
    assert np.array_equal(one[0].samples.states, one[2].samples.states)
    assert np.array_equal(one[0].samples.states, alone.samples.states)
    assert not np.array_equal(one[0].samples.states, one[1].samples.states)


@pytest.mark.parametrize(
    ("overrides", "key"),
    [
        ({"forces.turbulent_dispersion": "pipe", "forces.history": True}, "forces.history"),
        ({"forces.turbulent_dispersion": "pipe", "riser.profile": "poiseuille"}, "riser.profile"),
        ({"forces.turbulent_dispersion": "pipe", "riser.axial_velocity": 0.0}, "riser.axial_velocity"),
        ({"forces.turbulent_dispersion": "pipe", "domain": "unbounded"}, "domain"),
        ({"forces.dispersion_step": 0.0}, "forces.dispersion_step"),
        ({"forces.turbulent_dispersion": "eddy"}, "forces.turbulent_dispersion"),
    ],
)
def test_bad_dispersion_settings_name_the_key(overrides, key):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_case(None, overrides)


def test_the_scipy_path_refuses_the_random_walk():
    with pytest.raises(NotImplementedError, match="turbulent_dispersion"):
        simulate(make_case(PIPE), backend="scipy")


def test_a_swarm_draws_a_stream_per_particle_the_same_on_one_thread_or_two():
    from orelift.swarm.simulate import simulate_swarm

    case = load_case(
        None,
        {"forces.turbulent_dispersion": "pipe", "swarm.count": 12, "swarm.length": 0.3, "run.periods": 1},
    )
    threads = numba.get_num_threads()
    try:
        runs = []
        for n in (1, min(2, numba.config.NUMBA_NUM_THREADS)):
            numba.set_num_threads(n)
            runs.append(simulate_swarm(case))
    finally:
        numba.set_num_threads(threads)
    a, b = (np.column_stack([r.dataset[v].to_numpy() for v in ("x", "y", "z")]) for r in runs)
    assert runs[0].ok and np.array_equal(a, b)


def test_run_realisations_reports_the_ensemble(tmp_path):
    """`orelift run --realisations N`: one row per seed in ensemble.csv, the spread in
    summary.json; without the walk (one deterministic run) exit 2 and nothing written."""
    import json

    from typer.testing import CliRunner

    from orelift.cli import app

    runner = CliRunner()
    sets = [
        "--set",
        "forces.turbulent_dispersion=pipe",
        "--set",
        "run.periods=4",
        "--set",
        "forces.dispersion_seed=5",
    ]
    res = runner.invoke(app, ["run", *sets, "--realisations", "3", "--out", str(tmp_path / "e"), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.stdout)
    table = np.loadtxt(tmp_path / "e" / "ensemble.csv", delimiter=",", skiprows=1, usecols=0)
    assert list(table) == [5, 6, 7] and summary["statuses"] == {"ok": 3}
    assert summary["statistics"]["vpz_ave_over_U"]["std"] > 0
    res = runner.invoke(app, ["run", "--realisations", "3", "--out", str(tmp_path / "off")])
    assert res.exit_code == 2 and "turbulent_dispersion" in res.output and not (tmp_path / "off").exists()
