"""Contact mechanics on the plane wall (docs/verification.md §2), the wet restitution model and the
contact-step guard."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from orelift.cli import app
from orelift.config import load_case
from orelift.simulate import simulate
from orelift.validation import contact


@pytest.mark.parametrize(
    "name, material, speed, dmax, fmax, tc",
    [
        ("aluminium", contact.ALUMINIUM, 0.2, 49.7e-6, 11.37e3, 732e-6),
        ("alumina", contact.ALUMINA, 3.9, 8.09e-6, 615.0, 6.11e-6),
    ],
)
def test_elastic_hertz_impacts(name, material, speed, dmax, fmax, tc):
    checks = {c.quantity: c for c in contact.elastic(name, material, speed)}
    assert all(c.passed for c in checks.values())
    # and the published table values themselves, within their printed precision
    assert checks["max overlap"].obtained == pytest.approx(dmax, rel=3e-3)
    assert checks["max normal force"].obtained == pytest.approx(fmax, rel=3e-3)
    assert checks["contact time"].obtained == pytest.approx(tc, rel=3e-3)


def test_restitution_both_modes_speed_independent():
    checks = contact.restitution()
    assert len(checks) == 5 * 2 * 3
    failed = [(c.case, c.obtained) for c in checks if not c.passed]
    assert not failed


def test_oblique_impacts_never_gain_energy():
    checks = contact.energy(angles=(0, 45, 85))
    assert all(c.passed for c in checks)
    assert all(c.obtained < 1.0 for c in checks)


def test_riser_contact_converges_with_contact_step():
    checks = contact.riser_step_convergence()
    assert all(c.passed for c in checks), [(c.quantity, c.error) for c in checks]


WET_CASE = {
    "domain": "plane_wall",
    "particle.diameter": 0.003,
    "particle.density": 7800.0,
    "fluid.density": 935.0,
    "fluid.viscosity": 0.01,
    "forces.drag_law": "clift_gauvin",
    "release.z": 0.01,
    "contact.restitution": 0.97,
    "run.duration": 0.15,
    "run.output_step": 1e-4,
}


@pytest.mark.parametrize("model", ["wet_legendre2005", "wet_lubrication"])
def test_wet_restitution_per_impact(model):
    """e_wet = e_dry exp(-35/St) or e_dry (1 - St_c/St), St = rho_p d v/(9 mu), at each impact
    (steel in oil); St_c = (1 + 1/e_dry) ln(a/h_r) rho_p/(rho_p + rho_f/2) = 19.75 for h_r = 50 nm."""
    c = load_case(None, {**WET_CASE, "contact.restitution_model": model, "contact.roughness": 5e-8})
    st_c = (1 + 1 / 0.97) * math.log(0.0015 / 5e-8) * 7800 / (7800 + 935 / 2)
    assert st_c == pytest.approx(19.75, abs=0.01)
    ev = simulate(c).events
    assert len(ev) >= 3
    for _, row in ev.head(3).iterrows():
        st = 7800.0 * 0.003 * row["impact_normal_speed"] / (9 * 0.01)
        law = math.exp(-35 / st) if model == "wet_legendre2005" else 1 - st_c / st
        assert row["restitution"] == pytest.approx(0.97 * law, rel=1e-12)
        assert row["rebound_normal_speed"] / row["impact_normal_speed"] == pytest.approx(
            row["restitution"], abs=0.01
        )
    assert ev["restitution"].is_monotonic_decreasing  # slower impacts, lower St, more film loss
    dry = simulate(
        c.model_copy(update={"contact": c.contact.model_copy(update={"restitution_model": "dry"})})
    )
    assert (dry.events["restitution"] == 0.97).all()


@pytest.mark.parametrize("force", ["clipped", "attractive"])
def test_wet_impact_below_the_critical_stokes_number(force):
    """St < St_c: the film law gives e = 0; the attractive dashpot takes its e -> 0 limit, the
    clipped one its table's floor (2 %), and the run stays finite (no gravity: the contact ends)."""
    c = load_case(
        None,
        {
            **WET_CASE,
            "contact.restitution_model": "wet_lubrication",
            "contact.roughness": 5e-8,
            "contact.normal_force": force,
            "release.z": 0.0016,
            "release.vz": -0.05,
            "forces.gravity": False,
            "run.duration": 0.005,
        },
    )
    r = simulate(c)
    assert r.status == "ok"
    ev = r.events.iloc[0]
    assert ev["restitution"] == 0.0  # St = 13 < St_c = 19.75
    assert ev["rebound_normal_speed"] <= 0.025 * ev["impact_normal_speed"]


def test_lubrication_law_is_the_film_momentum_balance():
    """The closed form e_dry (1 - St_c/St) against the integrated film: (m_p + m_f/2) dv/dt =
    -6 pi mu a^2 v/h from h = a to h_r, a dry rebound e_dry v, and the film again on the way out."""
    from scipy.integrate import solve_ivp

    from orelift.physics.restitution import lubrication_critical_stokes

    a, h_r, mu, rho_p, rho_f, e_dry = 0.0015, 5e-8, 0.01, 7800.0, 935.0, 0.97
    m = (rho_p + rho_f / 2) * 4 / 3 * math.pi * a**3

    def through_film(v, outward):  # state (h, dh/dt); the film force opposes dh/dt both ways
        start, stop, u0 = (h_r, a, v) if outward else (a, h_r, -v)

        def rhs(_t, y):
            return [y[1], -6 * math.pi * mu * a**2 * y[1] / (y[0] * m)]

        def done(_t, y):
            return y[0] - stop

        done.terminal = True
        sol = solve_ivp(rhs, (0, 1.0), [start, u0], events=done, rtol=1e-11, atol=1e-14, method="LSODA")
        return abs(sol.y_events[0][0][1])

    st_c = lubrication_critical_stokes(e_dry, h_r, 2 * a, rho_p, rho_f)
    for v in (0.15, 0.3, 0.6):
        out = through_film(e_dry * through_film(v, False), True)
        st = rho_p * 2 * a * v / (9 * mu)
        assert out / v == pytest.approx(e_dry * (1 - st_c / st), rel=1e-6)


def test_wet_model_is_the_same_on_both_backends_and_in_the_reported_force():
    """The per-impact dashpot of the wet model is set by the contact record both backends share,
    and the force time series recomputes the contact force with each contact's own dashpot."""
    c = load_case(
        None,
        {
            "domain": "plane_wall",
            "particle.diameter": 0.003,
            "particle.density": 7800.0,
            "fluid.density": 935.0,
            "fluid.viscosity": 0.01,
            "forces.drag_law": "clift_gauvin",
            "release.z": 0.005,
            "release.vz": -0.5,
            "contact.restitution": 0.97,
            "contact.restitution_model": "wet_legendre2005",
            "run.duration": 0.02,
            "run.output_step": 1e-7,
        },
    )
    fast, ref = simulate(c), simulate(c, backend="scipy")
    e_fast, e_ref = fast.events.iloc[0], ref.events.iloc[0]
    assert e_ref["restitution"] == pytest.approx(e_fast["restitution"], rel=1e-6)
    assert e_ref["rebound_normal_speed"] == pytest.approx(e_fast["rebound_normal_speed"], rel=1e-3)
    # the reported contact force's impulse is the momentum change over the contact (the fluid
    # forces act for ~1e-5 s only); with the dry dashpot it is 1.7 % smaller
    ds = fast.dataset
    t = ds["time"].to_numpy()
    fz = ds["force"].sel(term="contact", component="z").to_numpy()
    inside = (t > e_fast["t_start"]) & (t < e_fast["t_end"])
    impulse = np.trapezoid(fz[inside], t[inside])
    m_eff = (7800.0 + 935.0 / 2) * math.pi * 0.003**3 / 6  # added mass moves with the sphere (eq. 2)
    assert impulse == pytest.approx(
        m_eff * (e_fast["impact_normal_speed"] + e_fast["rebound_normal_speed"]), rel=0.005
    )


def test_coarse_contact_step_is_reported():
    r = simulate(
        load_case(
            None,
            {
                "riser.motion.frequency": 1.5,
                "solver.mode": "paper",
                "solver.paper_contact_step": 5e-6,
                "run.periods": 21,
                "run.averaging_periods": 20,
            },
        )
    )
    assert not r.events["step_ok"].any()
    assert r.warnings and "t_c/30" in r.warnings[0]
    for steps in (100, 30):  # t_c/30: every contact check passes there (tests/test_impact_step.py)
        fine = simulate(
            load_case(
                None,
                {
                    "riser.motion.frequency": 1.5,
                    "run.periods": 21,
                    "run.averaging_periods": 20,
                    "solver.contact_steps": steps,
                },
            )
        )
        assert fine.events["step_ok"].all() and not fine.warnings


def test_validate_command_contact_group(tmp_path):
    res = CliRunner().invoke(app, ["validate", "--only", "contact", "--out", str(tmp_path), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert {"name", "expected", "obtained", "error", "tolerance", "passed"} <= set(doc[0])
    assert all(c["passed"] for c in doc)
    assert json.loads((tmp_path / "validation.json").read_text())[0]["name"] == doc[0]["name"]
    assert (tmp_path / "figures" / "contact_force_overlap.png").exists()
    assert CliRunner().invoke(app, ["validate", "--only", "nope"]).exit_code == 2


def test_gondret_first_bounces():
    """St = 152: the first three rebound velocities within 5 % of the data-derived values (the
    simulation read and differenced like the data) and the first apex within 10 %."""
    from orelift.validation import gondret

    checks, data = gondret.run()
    assert [c.case for c in checks] == ["bounce 1", "bounce 2", "bounce 3", "bounce 1"]
    assert all(c.passed for c in checks), [(c.case, c.quantity, c.error) for c in checks]
    assert len(data["table"]) == 3
    # the wet model lowers e with every slower impact, with the same settings for every bounce
    e = [row["restitution_used"] for row in data["table"]]
    assert e[0] > e[1] > e[2]
    # the like-with-like reading matters: the exact rebound at contact end is 14-44 % faster
    for row in data["table"]:
        assert row["rebound_v_sim_exact"] > 1.12 * row["rebound_v_sim"]


def test_gondret_derived_rebound_lags_the_exact_one():
    """On a parabola g = v0 t - a t^2/2 sampled every 2 ms from the impact, the derived rebound
    is the mean velocity over the first 4 ms: v0 - a (2 ms) (the data's sampling bias)."""
    from orelift.validation import gondret

    t = np.arange(-0.004, 0.03, 0.002) + 1e-9
    gap = np.where(t < 0, -0.5 * t, 0.4 * t - 0.5 * 10.0 * t**2)
    ((lo, t_impact),) = gondret.impacts(t, gap, 1)
    assert t_impact == pytest.approx(0.0, abs=1e-8)
    assert gondret.derived_rebound(t, gap, lo) == pytest.approx(0.4 - 10.0 * 0.002 - 10 * 1e-9, rel=1e-6)


def test_gondret_reading_recovers_the_sampling_phase():
    """A 'simulation' that is the sampled curve itself, 3.3 ms later: read like the data, it gives
    back the data's samples (and so the same derived rebound), although the line estimate of an
    accelerating approach misses the true impact."""
    from orelift.validation import gondret

    def curve(t):  # falling with g = 8 m/s^2, impact at t = 0, rebound at 0.2 m/s
        return np.where(t < 0, 0.3 * -t + 4.0 * t**2, 0.2 * t - 6.0 * t**2)

    t_d = np.arange(-0.0101, 0.02, 0.002)
    ((lo, t_impact),) = gondret.impacts(t_d, curve(t_d), 1)
    assert abs(t_impact) > 1e-5  # the estimate is biased
    t_s = np.linspace(-0.02, 0.04, 600001)
    t_read, gap_read = gondret.read_like_the_data(t_d, t_impact, lo, t_s, curve(t_s - 0.0033), 0.0033)
    np.testing.assert_allclose(t_read - t_d, 0.0033, atol=1e-9)
    np.testing.assert_allclose(gap_read, curve(t_d), atol=1e-9)


def test_resting_contact_settles_at_the_static_hertz_overlap():
    """A steel sphere settling on the wall in oil ends at rest with the overlap where the Hertz
    force carries its buoyant weight, delta = ((rho_p - rho_f) V g/k_n)^(2/3); once the impact is
    over (4 t_c) the sustained contact is stepped by the error control, not at t_c/N (it took
    ~200 000 steps over 0.15 s of rest)."""
    from orelift.core.params import contact_constants

    c = load_case(
        None,
        {
            **WET_CASE,
            "contact.restitution_model": "wet_lubrication",
            "contact.roughness": 5e-8,
            "run.duration": 0.2,
        },
    )
    r = simulate(c)
    assert r.status == "ok"
    weight = (7800.0 - 935.0) * math.pi / 6 * 0.003**3 * 9.81
    static = (weight / contact_constants(c)["kn"]) ** (2 / 3)
    z = r.dataset["particle_position"].sel(component="z").to_numpy()
    assert 0.0015 - z[-1] == pytest.approx(static, rel=1e-5)
    assert np.isnan(r.events["t_end"].iloc[-1])  # the last contact never ends: the sphere rests
    assert r.timing["steps"] < 20_000
    assert r.events["step_ok"].all()  # the impacts themselves stay resolved at t_c/N


def test_drop_command_any_sphere_and_liquid():
    """orelift drop: the Gondret sphere gives St = 152, the film law's e = 0.97 (1 - 19.75/St)
    honoured by the rebound, and a first apex of millimetres some 40 ms after the impact; a sphere
    below the film law's critical Stokes number does not bounce; bad input exits 2."""
    import json

    from typer.testing import CliRunner

    from orelift.cli import app

    args = [
        "drop",
        "--diameter",
        "0.003",
        "--density",
        "7800",
        "--fluid-density",
        "935",
        "--viscosity",
        "0.01",
    ]
    res = CliRunner().invoke(app, [*args, "--impact-speed", "0.585", "--json"])
    assert res.exit_code == 0, res.output
    out = json.loads(res.output)
    assert out["stokes_number"] == pytest.approx(152.1)
    e = 0.97 * (1 - 19.75 / (7800 * 0.003 * out["impact_speed"] / (9 * 0.01)))
    assert out["restitution_used"] == pytest.approx(e, rel=2e-3)
    assert out["rebound_speed"] / out["impact_speed"] == pytest.approx(out["restitution_used"], abs=2e-3)
    assert 5e-3 < out["apex_height"] < 1e-2 and 0.03 < out["apex_time"] < 0.05
    slow = json.loads(
        CliRunner()
        .invoke(
            app,
            [
                "drop",
                "--diameter",
                "0.003",
                "--density",
                "7800",
                "--fluid-density",
                "935",
                "--viscosity",
                "0.1",
                "--impact-speed",
                "0.3",
                "--json",
            ],
        )
        .output
    )
    assert slow["restitution_used"] == 0.0 and slow["apex_height"] is None
    table = CliRunner().invoke(app, [*args, "--impact-speed", "0.585"])
    assert "first apex height (mm)" in table.output
    bad = CliRunner().invoke(app, [*args, "--impact-speed", "-1"])
    assert bad.exit_code == 2 and "--impact-speed -1: must be > 0" in bad.output


def test_gondret_with_the_predictive_wet_law_is_reported_not_tuned():
    """The record run with Legendre et al.'s master curve (nothing chosen on the record), under
    both history kernels: the restitution used at each impact is that curve at the impact's St, the
    rebounds fall short of the 5 % target (reported, with the miss), and the finite-Re kernel
    removes more of the slow rebounds; the record's own bounces, as master-curve points, follow
    the curve at the first two impacts."""
    from orelift.validation import gondret

    rows = gondret.predictive()
    assert {r["history kernel"] for r in rows} == set(gondret.HISTORY_KERNELS) and len(rows) == 6
    for r in rows:
        assert r["restitution_used"] == pytest.approx(0.97 * math.exp(-35 / r["St_impact"]), rel=1e-9)
        assert r["miss_percent"] == pytest.approx(100 * (r["rebound_v_sim"] / r["rebound_v_exp"] - 1))
    basset = [r for r in rows if r["history kernel"].startswith("Basset")]
    mei = [r for r in rows if r["history kernel"] == "Mei-Adrian"]
    assert all(r["miss_percent"] < -5 for r in basset)  # the predictive law misses the target
    assert all(m["rebound_v_sim"] < b["rebound_v_sim"] for m, b in zip(mei, basset))
    points = gondret.measured_restitution()
    assert [p["St"] for p in points] == sorted((p["St"] for p in points), reverse=True)
    for p in points[:2]:
        assert p["e_over_e_dry"] == pytest.approx(math.exp(-35 / p["St"]), rel=0.03)
    curve = gondret.master_curve([35.0, 10.0])
    assert curve[0]["legendre2005"] == pytest.approx(math.exp(-1)) and curve[1]["film_50nm"] == 0.0
