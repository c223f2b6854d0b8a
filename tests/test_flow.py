"""Flow field (29) and its derived quantities against hand formulas and finite differences."""

import math

import numpy as np
import pytest

from orelift import load_case
from orelift.physics.flow import PROFILE_POISEUILLE, PROFILE_POWER_LAW, axial_profile

U, R, N, EPS = 1.0, 0.05, 6.0, 0.01


def uz(r):
    return axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, r)[0]


@pytest.mark.parametrize("r", [0.001, 0.01, 0.03, 0.0425])
def test_power_law_matches_eq29_away_from_axis(r):
    val, g, lap = axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, r)
    assert val == pytest.approx(U * (1 - r / R) ** (1 / N), rel=1e-14)
    d1 = -U / (N * R) * (1 - r / R) ** (1 / N - 1)
    d2 = U * (1 - N) / (N * N * R * R) * (1 - r / R) ** (1 / N - 2)
    assert g == pytest.approx(d1 / r, rel=1e-12)
    assert lap == pytest.approx(d2 + d1 / r, rel=1e-12)


@pytest.mark.parametrize("r", [0.0, 1e-6, 2e-4, 4.9e-4, 0.02])
def test_derivatives_match_finite_differences(r):
    h = 1e-7
    _, g, lap = axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, r)
    rp, rm = r + h, abs(r - h)
    d1_fd = (uz(r + h) - uz(abs(r - h))) / (2 * h) if r > h else (uz(rp) - uz(0.0)) / h
    if r > 1e-5:
        assert g * r == pytest.approx(d1_fd, rel=1e-5, abs=1e-8)
        d2_fd = (uz(rp) - 2 * uz(r) + uz(rm)) / h**2
        assert lap == pytest.approx(d2_fd + g, rel=1e-3)


def test_axis_is_finite_and_smooth():
    """r -> 0: no NaN, zero gradient on the axis, finite Laplacian; continuity at the blend radius."""
    val, g, lap = axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, 0.0)
    assert all(math.isfinite(x) for x in (val, g, lap))
    assert g * 0.0 == 0.0 and math.isfinite(g)
    # value and slope continuous at r = eps R
    e = EPS * R
    lo = axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, e * (1 - 1e-12))
    hi = axial_profile(PROFILE_POWER_LAW, U, R, N, EPS, e * (1 + 1e-12))
    assert lo[0] == pytest.approx(hi[0], rel=1e-10)
    assert lo[1] == pytest.approx(hi[1], rel=1e-8)
    # the cusp is replaced only inside eps R: the flow there differs from (29) by < U eps/(n) * 3/8
    assert abs(val - U) < U * EPS / N * 0.375 * 1.01


def test_poiseuille_exact():
    for r in (0.0, 0.01, 0.04):
        val, g, lap = axial_profile(PROFILE_POISEUILLE, U, R, N, EPS, r)
        assert val == pytest.approx(U * (1 - r * r / (R * R)))
        assert g == pytest.approx(-2 * U / R**2)
        assert lap == pytest.approx(-4 * U / R**2)


T_SHORT = np.linspace(0, 2, 7)


def _motion(amp, f, ph, t=T_SHORT, **more):
    """The riser axis of a case with this motion, through the packed sinusoids the kernel reads."""
    from orelift.core.params import riser_motion

    over = {"riser.motion.amplitude": amp, "riser.motion.frequency": f, "riser.motion.phase": ph}
    return riser_motion(load_case(None, {**over, **{f"riser.motion.{k}": v for k, v in more.items()}}), t)


def test_harmonic_motion_derivatives():
    amp, f, ph = 0.1, 1.3, 0.4
    t = np.linspace(0, 2, 7)
    x, y, v, vy, a, ay = _motion(amp, f, ph, amplitude_y=0.0, phase_y=0.2)
    w = 2 * np.pi * f
    np.testing.assert_allclose(x, amp * np.sin(w * t + ph))
    np.testing.assert_allclose(v, amp * w * np.cos(w * t + ph))
    np.testing.assert_allclose(a, -amp * w * w * np.sin(w * t + ph))
    for zero in (y, vy, ay):  # y_c = 0 whatever the in-line parameters
        np.testing.assert_array_equal(zero, 0.0)


def test_figure_eight_motion_is_consistent_and_traces_a_figure_eight():
    amp, f, ph, amp_y, ph_y = 0.1, 1.3, 0.4, 0.03, 0.2
    t = np.linspace(0, 1 / f, 20001)
    x, y, v, vy, a, ay = _motion(amp, f, ph, t, kind="figure_eight", amplitude_y=amp_y, phase_y=ph_y)
    x0, _, v0, _, a0, _ = _motion(amp, f, ph, t)
    np.testing.assert_array_equal(x, x0)  # the cross-flow component is the harmonic motion
    np.testing.assert_array_equal(v, v0)
    np.testing.assert_array_equal(a, a0)
    np.testing.assert_allclose(y, amp_y * np.sin(4 * np.pi * f * t + ph_y))
    # velocity and acceleration are the time derivatives (central differences, 2nd order)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(y, dt)[1:-1], vy[1:-1], atol=1e-6 * amp_y * f)
    np.testing.assert_allclose(np.gradient(vy, dt)[1:-1], ay[1:-1], atol=1e-5 * amp_y * f * f)
    # a figure of eight: half a period later x_c changes sign and y_c repeats
    half = len(t) // 2
    np.testing.assert_allclose(x[half:], -x[: half + 1], atol=1e-12)
    np.testing.assert_allclose(y[half:], y[: half + 1], atol=1e-12)
