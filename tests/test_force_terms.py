"""Each force term of eq. (1) at one state, against the formula evaluated by hand."""

import math

import numpy as np
import pytest

from orelift.core.params import (
    N_STATE,
    N_TERMS,
    T_ADDED_MASS,
    T_CONTACT,
    T_DRAG,
    T_GRAVITY,
    T_LIFT,
    T_PRESSURE,
    pack,
)
from orelift.core.rhs import force_terms
from orelift.physics.drag import drag_coefficient
from orelift.physics.flow import axial_profile
from orelift.physics.history import N_HS
from orelift.physics.lift import saffman_mei_coefficient

T = 0.3


def evaluate(case, y, in_contact=False):
    p, o, motion = pack(case)
    terms = np.zeros((N_TERMS, 3))
    dydt = np.zeros(N_STATE)
    force_terms(T, y, p, o, motion, in_contact, terms, dydt, np.zeros((0, 5)), np.zeros(N_HS))
    return terms, dydt


def state(x=0.012, y=0.004, v=(0.1, -0.02, 0.6)):
    """Offset (x, y) from the default riser axis at time T."""
    s = np.zeros(N_STATE)
    s[:3] = 0.1 * math.sin(2 * math.pi * T) + x, y, 1.0
    s[3:6] = v
    return s


def fluid_at(case, s):
    mot, rs = case.riser.motion, case.riser
    w = 2 * math.pi * mot.frequency
    xc = mot.amplitude * math.sin(w * T + mot.phase)
    vc = mot.amplitude * w * math.cos(w * T + mot.phase)
    ac = -mot.amplitude * w * w * math.sin(w * T + mot.phase)
    dx, dy = s[0] - xc, s[1]
    r = math.hypot(dx, dy)
    R, n, U = rs.diameter / 2, rs.profile_exponent, rs.axial_velocity
    uz = U * (1 - r / R) ** (1 / n)
    duz = -U / (n * R) * (1 - r / R) ** (1 / n - 1)
    d2uz = U * (1 - n) / (n * n * R * R) * (1 - r / R) ** (1 / n - 2)
    return dict(xc=xc, vc=vc, ac=ac, dx=dx, dy=dy, r=r, uz=uz, duz=duz, lap=d2uz + duz / r)


def test_every_term_by_hand(case):
    c = case()
    s = state()
    terms, dydt = evaluate(c, s)
    f = fluid_at(c, s)
    rho, mu, d = c.fluid.density, c.fluid.viscosity, c.particle.diameter
    vol = math.pi * d**3 / 6
    w = np.array([f["vc"] - s[3], -s[4], f["uz"] - s[5]])
    slip = np.linalg.norm(w)
    re_p = rho * d * slip / mu
    cd = drag_coefficient(0, re_p, c.lam)
    np.testing.assert_allclose(terms[T_DRAG], math.pi * d**2 / 8 * rho * cd * slip * w, rtol=1e-12)

    curl = np.array([f["duz"] * f["dy"] / f["r"], -f["duz"] * f["dx"] / f["r"], 0.0])
    re_s = rho * d * d * np.linalg.norm(curl) / mu
    cls = saffman_mei_coefficient(re_p, re_s)
    np.testing.assert_allclose(terms[T_LIFT], math.pi * d**3 / 8 * rho * cls * np.cross(w, curl), rtol=1e-10)

    np.testing.assert_allclose(
        terms[T_PRESSURE], rho * vol * np.array([f["ac"], 0, -mu / rho * f["lap"]]), rtol=1e-10
    )
    np.testing.assert_allclose(terms[T_GRAVITY], [0, 0, -(c.particle.density - rho) * vol * 9.81], rtol=1e-14)
    assert not terms[T_CONTACT].any()

    # effective mass (2): (rho_p + rho_f/2) V dv/dt = sum of the other terms + (rho_f V/2) Du/Dt
    m_p = c.particle.density * vol
    others = terms[[T_DRAG, T_LIFT, T_PRESSURE, T_GRAVITY]].sum(axis=0)
    du = np.array([f["ac"], 0, 0])
    acc = (others + 0.5 * rho * vol * du) / (m_p + 0.5 * rho * vol)
    np.testing.assert_allclose(dydt[3:6], acc, rtol=1e-12)
    np.testing.assert_allclose(terms[T_ADDED_MASS], -0.5 * rho * vol * (acc - du), rtol=1e-12)
    # Newton: m_p a = sum of all terms
    np.testing.assert_allclose(m_p * dydt[3:6], terms.sum(axis=0), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(dydt[:3], s[3:6])


def test_path_derivative_option(case):
    c = case(**{"forces.added_mass_derivative": "path"})
    s = state()
    _, dydt_path = evaluate(c, s)
    _, dydt_mat = evaluate(case(), s)
    f = fluid_at(c, s)
    rho, vol = c.fluid.density, math.pi * c.particle.diameter**3 / 6
    m_eff = (c.particle.density + rho / 2) * vol
    extra = 0.5 * rho * vol * f["duz"] / f["r"] * ((s[3] - f["vc"]) * f["dx"] + s[4] * f["dy"])
    assert dydt_path[5] - dydt_mat[5] == pytest.approx(extra / m_eff, rel=1e-9)
    np.testing.assert_array_equal(dydt_path[3:5], dydt_mat[3:5])


@pytest.mark.parametrize(
    "switch, term",
    [
        ("forces.drag", T_DRAG),
        ("forces.lift", T_LIFT),
        ("forces.pressure_gradient", T_PRESSURE),
        ("forces.gravity", T_GRAVITY),
        ("forces.added_mass", T_ADDED_MASS),
    ],
)
def test_each_term_switches_off(case, switch, term):
    terms, _ = evaluate(case(**{switch: False}), state())
    assert not terms[term].any()
    on, _ = evaluate(case(), state())
    assert np.abs(on[term]).max() > 0


def test_on_axis_no_nan(case):
    """Particle exactly on the axis with zero slip: every term finite (Re_p = Re_s = 0 limits)."""
    c = case(**{"riser.motion.amplitude": 0.0})
    s = np.zeros(N_STATE)
    s[5] = axial_profile(0, c.riser.axial_velocity, c.riser.diameter / 2, 6.0, 0.01, 0.0)[0]
    terms, dydt = evaluate(c, s)
    assert np.isfinite(terms).all() and np.isfinite(dydt).all()
    assert not terms[T_DRAG].any() and not terms[T_LIFT].any()


def test_contact_force_normal_only(case):
    """Frictionless normal contact against a still wall: F = k_n delta^1.5 - damping, towards the axis."""
    c = case(
        **{
            "riser.motion.amplitude": 0.0,
            "contact.friction": 0.0,
            **{
                k: False
                for k in (
                    "forces.drag",
                    "forces.lift",
                    "forces.pressure_gradient",
                    "forces.gravity",
                    "forces.added_mass",
                )
            },
        }
    )
    p, o, motion = pack(c)

    delta = 2e-6
    s = np.zeros(N_STATE)
    s[0] = c.riser.diameter / 2 - c.particle.diameter / 2 + delta
    s[3] = 0.1  # moving into the wall
    terms, _ = evaluate(c, s, in_contact=True)
    fn = p["kn"] * delta**1.5 + p["cn"] * delta**0.25 * math.sqrt(p["kn"] * p["m_damp"]) * 0.1
    np.testing.assert_allclose(terms[T_CONTACT], [-fn, 0, 0], rtol=1e-11)
    terms_free, _ = evaluate(c, s, in_contact=False)
    assert not terms_free[T_CONTACT].any()
