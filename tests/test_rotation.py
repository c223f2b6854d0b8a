"""Particle spin (docs/model.md §3.1): conservation through a frictional impact, rolling without
slip, the oblique impact against rigid-body theory, and the paper's model unchanged without it."""

import math

import numpy as np
import pytest
from typer.testing import CliRunner

from orelift import load_case, simulate
from orelift.cli import app
from orelift.core.params import particle_mass
from orelift.physics.rotation import SPHERE_INERTIA
from orelift.validation import oblique
from orelift.validation.contact import ALUMINA, VACUUM, impact_case

runner = CliRunner()


def test_rotation_off_is_the_paper_model_bit_for_bit():
    """Without forces.rotation the collision case gives exactly the numbers it gave before spin
    existed (recorded from the release before it; the metrics re-recorded when the samples'
    interpolation changed in round-off, the steps taken the same)."""
    r = simulate(load_case(None, {"riser.motion.frequency": 1.5}))
    assert r.timing["steps"] == 13546
    assert r.metrics["vpz_ave_over_U"] == 0.2375574488411961
    assert r.metrics["vpxre_am_over_U"] == 0.7650476133742067
    assert r.metrics["vpz_am_over_U"] == 0.18342805125749023
    assert r.metrics["phase"] == -0.027120749552050107
    assert float(np.abs(r.dataset["particle_position"].to_numpy()).sum()) == 67207.02617513709
    assert "particle_angular_velocity" not in r.dataset
    assert r.events["rebound_spin"].isna().all()


def test_angular_momentum_about_the_contact_point_is_conserved():
    """A frictional oblique impact (mu = 0.3, 45 degrees, e_n = 0.8) with the fluid off: the wall
    force acts at the contact point, so I omega_y + m R v_x is conserved (1e-10 relative) while
    the spin goes from 0 to hundreds of rad/s."""
    case = impact_case(
        ALUMINA,
        3.9,
        45.0,
        **{
            "forces.rotation": True,
            "forces.spin_lift": False,
            "contact.friction": 0.3,
            "contact.restitution": 0.8,
        },
    )
    r = simulate(case)
    ds = r.dataset
    m, d = particle_mass(case), case.particle.diameter
    vx = ds["particle_velocity"].sel(component="x").to_numpy()
    wy = ds["particle_angular_velocity"].sel(component="y").to_numpy()
    L = SPHERE_INERTIA * m * d * d * wy + m * 0.5 * d * vx
    assert len(r.events) == 1 and abs(wy[-1]) > 300.0 and vx[-1] < 0.8 * vx[0]
    np.testing.assert_allclose(L, L[0], rtol=1e-10, atol=0)


def test_rolling_without_slip_keeps_v_equal_omega_r():
    """A sphere set rolling on the plane wall (v_x = omega_y R) under gravity, fluid off: the
    contact point does not slide, no friction acts, and v = omega R holds; with the rolling
    resistance on, both decay together at the rate mu_r g' / (1 + 2/5), g' the buoyancy-reduced
    gravity, and still v = omega R."""
    d, v = 0.01, 0.2
    over = {
        **VACUUM,
        "forces.gravity": True,
        "riser.youngs_modulus": 200e9,
        "riser.poisson_ratio": 0.3,
        "particle.diameter": d,
        "contact.friction": 0.5,
        "forces.rotation": True,
        "forces.spin_lift": False,
        "release.z": d / 2,
        "release.vx": v,
        "release.omega_y": v / (d / 2),
        "run.duration": 0.2,
        "run.output_step": 1e-3,
    }
    r = simulate(load_case(None, over))
    ds = r.dataset
    vx = ds["particle_velocity"].sel(component="x").to_numpy()
    wy = ds["particle_angular_velocity"].sel(component="y").to_numpy()
    np.testing.assert_allclose(vx, v, rtol=1e-9)
    np.testing.assert_allclose(wy * d / 2, vx, rtol=1e-9)
    mu_r = 0.05
    r = simulate(load_case(None, {**over, "contact.rolling_friction": mu_r}))
    ds = r.dataset
    t = ds["time"].to_numpy()
    vx = ds["particle_velocity"].sel(component="x").to_numpy()
    wy = ds["particle_angular_velocity"].sel(component="y").to_numpy()
    late = t > 0.02  # after the normal contact has settled
    g_buoyant = 9.81 * (1 - 1000.0 / 2000.0)
    decel = mu_r * g_buoyant / 1.4  # torque mu_r R F_n, F_n = m g', on I + m R^2 = (7/5) m R^2
    assert np.polyfit(t[late], vx[late], 1)[0] == pytest.approx(-decel, rel=1e-3)
    np.testing.assert_allclose(wy[late] * d / 2, vx[late], rtol=1e-4)


@pytest.mark.parametrize(
    "angle, e_t, omega, rebound", [(30, 0.6813, 621.5, 21.47), (60, 0.8938, 358.8, 57.14)]
)
def test_kharaz_gross_sliding_against_rigid_body_theory(angle, e_t, omega, rebound):
    """The alumina sphere of Kharaz et al. (3.9 m/s, mu = 0.092, e_n = 1): tangential
    restitution, rebound spin and rebound angle of the centre of mass within 1 % of rigid-body
    theory in gross sliding."""
    row = oblique.simulated([angle], e_n=1.0)[0]
    assert row["e_t"] == pytest.approx(e_t, rel=1e-2)
    assert row["omega"] == pytest.approx(omega, rel=1e-2)
    assert row["rebound_angle"] == pytest.approx(rebound, rel=1e-2)
    assert row["rebound_normal_speed"] == pytest.approx(3.9 * math.cos(math.radians(angle)), rel=2e-3)


def test_validate_oblique_group_runs_and_prints_its_tables(tmp_path):
    res = runner.invoke(app, ["validate", "--only", "oblique", "--out", str(tmp_path / "v")])
    assert res.exit_code == 0, res.output
    assert "oblique_kharaz" in res.output and "oblique_rigid_body" in res.output
    assert (tmp_path / "v" / "figures" / "oblique_kharaz.png").exists()
    assert (tmp_path / "v" / "oblique_model.csv").exists()


def test_spin_in_the_riser_after_wall_impacts():
    """In the collision case with rotation the wall friction spins the particle about y (the axis
    across the vibration), with the sign that the upward sliding on either wall gives, and the
    spin lift then pushes it off the wall towards the faster core."""
    r = simulate(load_case(None, {"riser.motion.frequency": 1.5, "forces.rotation": True}))
    ev = r.events
    assert r.ok and (ev["rebound_spin"] > 10).all()
    w = r.dataset["particle_angular_velocity"]
    assert float(np.abs(w.sel(component="y")).max()) > 10 * float(np.abs(w.sel(component=["x", "z"])).max())
    assert r.metrics["vpz_ave_over_U"] > 0.2375574488411961  # faster than without spin


def test_rotation_is_the_same_on_both_backends():
    """The SciPy reference path integrates the same spinning equations on the collision case:
    metrics within 1e-6, but v_pz,Am, a peak at an impact, and the spin after each impact
    within 5e-5 (both set by where each path locates the contact: 7.4e-6 and 2.6e-5 measured
    on an AVX-512 box, 1e-6 and 1.8e-5 on an earlier one)."""
    over = {
        "riser.motion.frequency": 1.5,
        "forces.rotation": True,
        "run.periods": 8,
        "run.averaging_periods": 4,
    }
    fast = simulate(load_case(None, over))
    ref = simulate(load_case(None, over), backend="scipy")
    assert len(fast.events) == len(ref.events) > 10
    for key in ("xr_am_over_D", "vpxre_am_over_U", "vpz_ave_over_U"):
        assert fast.metrics[key] == pytest.approx(ref.metrics[key], rel=1e-6)
    assert fast.metrics["vpz_am_over_U"] == pytest.approx(ref.metrics["vpz_am_over_U"], rel=5e-5)
    np.testing.assert_allclose(fast.events["rebound_spin"], ref.events["rebound_spin"], rtol=5e-5)


def test_run_prints_the_spin_after_wall_contacts(tmp_path):
    res = runner.invoke(
        app,
        [
            "run",
            "--set",
            "riser.motion.frequency=1.5",
            "--set",
            "forces.rotation=true",
            "--set",
            "run.periods=6",
            "--out",
            str(tmp_path / "o"),
        ],
    )
    assert res.exit_code == 0, res.output
    assert "spin after the wall contacts" in res.output
