"""Basset history force: quadratures, exact solutions through simulate, scale invariance."""

import math

import numpy as np
import pytest

from orelift import exact, simulate
from orelift.config import load_case
from orelift.physics import history as H
from orelift.validation import exact as V


def test_exact_module_reproduces_verify_cross_checks():
    b = 1 / 2.7
    assert abs(exact.periodic_response(1, b)) == pytest.approx(0.849368, abs=1e-6)
    assert math.degrees(np.angle(exact.periodic_response(10, b, False))) == pytest.approx(-5.3811, abs=1e-4)
    np.testing.assert_allclose(exact.transient_from_rest([1, 5, 20], 1, b), [-0.66883445, 0.83933823, -0.70256182], atol=1e-8)
    np.testing.assert_allclose(exact.transient_from_rest([1, 5, 20], 10, b), [0.22901526, 0.25863820, 0.57578073], atol=1e-8)
    np.testing.assert_allclose(exact.settling([0.1, 1, 10, 100], b),
                               [0.0642835585, 0.3476686131, 0.7636753055, 0.9269123506], atol=1e-10)
    np.testing.assert_allclose(exact.sine_history_integral([0.5, 3, 10]), [0.45807117, 1.96452987, 0.68381804], atol=1e-8)
    assert exact.relaxation([0.0], b)[0] == pytest.approx(1.0)


def test_exponential_kernel_accuracy():
    table = H.exponential_modes(1e-12, 100.0)
    s = np.logspace(-12, 2, 500)
    err = np.array([H.kernel_sum(table, x) for x in s]) * np.sqrt(s) - 1
    assert np.abs(err).max() < 3e-7
    assert len(table) < 100  # bounded memory: the mode count does not grow with the steps


def test_daitche_weights_exact_for_polynomials():
    n, h = 12, 0.3
    t = np.arange(n + 1) * h
    for order in (1, 2, 3):
        w = t**order  # exact for degree <= order: int_0^T k tau^(k-1)/sqrt(T - tau)
        T = n * h
        expected = math.gamma(order + 1) * math.gamma(0.5) / math.gamma(order + 0.5) * T ** (order - 0.5)
        assert H.daitche_weights(n, order) @ w / math.sqrt(h) == pytest.approx(expected, rel=1e-10)
    with pytest.raises(ValueError):
        H.daitche_weights(5, 4)


def test_production_quadrature_order_and_reference_orders():
    steps = [0.2, 0.1, 0.05]
    prod = [V.production_quadrature(h) for h in steps]
    assert np.polyfit(np.log(steps), np.log(prod), 1)[0] > 2.2
    for order, least in ((1, 1.4), (2, 2.2), (3, 2.8)):
        errs = [V.reference_quadrature(h, order) for h in steps]
        assert np.polyfit(np.log(steps), np.log(errs), 1)[0] > least


def test_michaelides_roig_limits():
    assert H.michaelides_roig(0.0, 0.0, 0.0, 1e-3) == 6.0
    assert H.michaelides_roig(100.0, 1.0, 0.0, 1e-3) == pytest.approx(2.84)
    assert H.michaelides_roig(1e-6, 1.0, 1.0, 1e-3) == pytest.approx(6.0, abs=1e-4)


def test_transient_from_rest_through_simulate():
    r = simulate(V.stokes_case(1.0, 20.0))
    t, v = V._vx(r)
    assert np.abs(v / V.U - exact.transient_from_rest(t, 1.0, V.BETA)).max() < 1e-5
    # without the history force the same run is far off: the test would fail without the feature
    r0 = simulate(V.stokes_case(1.0, 20.0, history=False))
    t0, v0 = V._vx(r0)
    assert np.abs(v0 / V.U - exact.transient_from_rest(t0, 1.0, V.BETA)).max() > 1e-2


def test_settling_and_relaxation_through_simulate():
    (c,) = V.settling(simulate(V.stokes_case(None, 30.0, **{"forces.gravity": True})))
    assert c.passed, c.obtained
    (c,) = V.relaxation(simulate(V.relaxation_case()))
    assert c.passed, c.obtained


def test_dimensional_and_dimensionless_forms_agree_with_history():
    """Two risers with the same beta, lambda, Re_cm = rho U D/mu, Fr = g D/U^2, f D/U, A/D (and
    E/(rho U^2)) give the same normalised trajectory with the history force on: the history
    coefficient scales as (3/2)(1/lambda) C_H/sqrt(pi Re_cm) (MODEL.md 2), not sqrt(pi/Re_cm)."""
    base = {"forces.history": True, "run.periods": 24, "riser.motion.frequency": 1.5}
    k = 2.0  # length scale; velocity scales with sqrt(k) to keep Fr, viscosity with k^1.5 for Re
    scaled = {**base, "riser.diameter": 0.1 * k, "particle.diameter": 0.015 * k,
              "riser.axial_velocity": math.sqrt(k), "fluid.viscosity": 1e-3 * k**1.5,
              "riser.motion.frequency": 1.5 * math.sqrt(k) / k, "riser.motion.amplitude": 0.1 * k,
              "particle.youngs_modulus": 60e9 * k, "riser.youngs_modulus": 200e9 * k}
    a, b = simulate(load_case(None, base)), simulate(load_case(None, scaled))
    assert a.status == b.status == "ok"
    for key in ("xr_am_over_D", "phase", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U"):
        assert a.metrics[key] == pytest.approx(b.metrics[key], rel=1e-5), key
    xa = a.dataset["relative_displacement"].to_numpy()[:2000] / 0.1
    xb = b.dataset["relative_displacement"].to_numpy()[:2000] / (0.1 * k)
    np.testing.assert_allclose(xa, xb, atol=1e-5)  # solver.atol is absolute (m, m/s), so not scale-free
    assert np.abs(a.dataset["force"].sel(term="history").to_numpy()).max() > 0
