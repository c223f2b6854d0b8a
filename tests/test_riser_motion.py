"""Riser motions beyond the paper's harmonic one (MODEL.md 1: the motion is pluggable): the
figure of eight of vortex-induced vibration, x_c at f and the in-line y_c at 2f."""

import numpy as np
import pytest

from orelift import ConfigError, load_case, simulate

EIGHT = {"riser.motion.kind": "figure_eight", "riser.motion.amplitude_y": 0.03, "riser.motion.phase_y": 0.3}


def test_neutrally_buoyant_tracer_rides_with_the_translating_fluid():
    """rho_p = rho_f released with the local fluid velocity, no axial flow (whose pressure gradient
    would make the sphere slip axially): drag and lift vanish and the pressure-gradient and
    added-mass forces give exactly the axis acceleration in x and y, so the particle keeps its
    offset from the moving axis (the y_c coupling of every fluid term)."""
    r = simulate(load_case(None, {**EIGHT, "particle.density": 1000.0, "fluid.density": 1000.0,
                                  "riser.axial_velocity": 1e-9, "release.x": 0.01, "release.y": 0.005,
                                  "run.periods": 3,
                                  "run.averaging_periods": 1}))
    ds = r.dataset
    pos = ds["particle_position"].to_numpy()
    assert np.ptp(ds["riser_position_y"].to_numpy()) == pytest.approx(0.06, rel=1e-3)  # the axis moves in y
    np.testing.assert_allclose(pos[:, 0] - ds["riser_position"].to_numpy(), 0.01, atol=1e-8)
    np.testing.assert_allclose(pos[:, 1] - ds["riser_position_y"].to_numpy(), 0.005, atol=1e-8)
    np.testing.assert_allclose(ds["axis_distance"], np.hypot(0.01, 0.005), atol=1e-8)
    assert len(r.events) == 0


def test_figure_eight_without_in_line_motion_is_the_harmonic_case():
    base = {"riser.motion.frequency": 1.5, "run.periods": 10, "run.averaging_periods": 4}
    harmonic = simulate(load_case(None, base))
    eight = simulate(load_case(None, {**base, "riser.motion.kind": "figure_eight"}))
    assert eight.metrics == harmonic.metrics
    np.testing.assert_array_equal(eight.dataset["particle_position"], harmonic.dataset["particle_position"])


def test_figure_eight_compiled_core_matches_the_scipy_path():
    over = {**EIGHT, "riser.motion.frequency": 1.5, "run.periods": 6, "run.averaging_periods": 2}
    fast = simulate(load_case(None, over))
    ref = simulate(load_case(None, over), backend="scipy")
    assert len(fast.events) == len(ref.events) > 0  # it collides, now off the x axis too
    for key in ("xr_am_over_D", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U"):
        assert fast.metrics[key] == pytest.approx(ref.metrics[key], rel=1e-4)
    y_fast = fast.dataset["particle_position"].sel(component="y").to_numpy()
    y_ref = ref.dataset["particle_position"].sel(component="y").to_numpy()
    assert np.abs(y_fast).max() > 1e-3  # the in-line motion drives the particle in y
    np.testing.assert_allclose(y_fast, y_ref, atol=1e-6)


def test_in_line_amplitude_needs_the_figure_eight():
    with pytest.raises(ConfigError, match="riser.motion.amplitude_y"):
        load_case(None, {"riser.motion.amplitude_y": 0.01})
