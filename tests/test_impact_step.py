"""The multirate impact step (``solver.impact_step = "verlet"``, docs/model.md §4): its dense
output, the contact benchmarks it must keep, its convergence, and what it saves on the riser's
collision case."""

import numpy as np
import pytest

from orelift import ConfigError, load_case, simulate
from orelift.core.dopri import dense, hermite_stages
from orelift.simulate import simulate_many
from orelift.validation import contact

COLLISION = {"riser.motion.frequency": 1.5}


def test_hermite_stages_make_the_dense_output_the_cubic_hermite_interpolant():
    """With stages 0 and 6 the end derivatives, ``hermite_stages`` makes the quartic dense output
    the cubic Hermite interpolant: the end values and derivatives, and the cubic in between."""
    rng = np.random.default_rng(7)
    h = 2.5e-3
    y0, y1 = rng.normal(size=(2, 9))
    k = np.zeros((7, 9))
    k[0], k[6] = rng.normal(size=(2, 9))
    hermite_stages(y0, y1, k, h)
    d = (y1 - y0) / h
    out = np.empty(9)
    for theta in (0.0, 0.2, 0.5, 0.9, 1.0):
        dense(y0, k, h, theta, out)
        cubic = y0 + h * (
            theta * k[0] + theta**2 * (3 * d - 2 * k[0] - k[6]) + theta**3 * (k[0] + k[6] - 2 * d)
        )
        np.testing.assert_allclose(out, cubic, rtol=0, atol=1e-13)
    np.testing.assert_allclose(out, y1, rtol=0, atol=1e-13)


@pytest.mark.parametrize("contact_steps", [100, 30])
def test_multirate_impacts_pass_the_contact_benchmarks(contact_steps):
    """Hertz overlap, force and contact time within 1 %, rebound/impact = e +- 0.002 for every e
    in both dashpot modes at every speed, and no oblique frictional impact gaining energy: at the
    default t_c/100 and at t_c/30 (worst rebound error 1.2e-4 and 8.1e-4 measured)."""
    checks = contact.multirate(contact_steps)
    assert len(checks) == 4 + 30 + 18
    assert not [(c.name, c.case, c.obtained) for c in checks if not c.passed]


@pytest.mark.parametrize("mode", ["clipped", "attractive"])
@pytest.mark.parametrize("e", [0.2, 0.8])
def test_multirate_restitution_converges_with_the_contact_step(mode, e):
    """The restitution's error against Dormand-Prince at t_c/400 shrinks from t_c/50 to t_c/200
    and is below 3e-4 at the default t_c/100 (measured 1.3e-5 to 1.2e-4)."""
    settings = {"contact.restitution": e, "contact.normal_force": mode}
    ref = simulate(contact.impact_case(contact.ALUMINA, 3.9, **settings, **{"solver.contact_steps": 400}))
    runs = simulate_many(
        [
            contact.impact_case(
                contact.ALUMINA, 3.9, **settings, **contact.VERLET, **{"solver.contact_steps": n}
            )
            for n in (50, 100, 200)
        ]
    )

    def rebound(r):
        ev = r.events.iloc[0]
        return ev["rebound_normal_speed"] / ev["impact_normal_speed"]

    err = [abs(rebound(r) - rebound(ref)) for r in runs]
    assert err[2] < err[0]
    assert err[1] < 3e-4


def test_multirate_collision_case_agrees_at_a_third_of_the_evaluations():
    """On the riser's collision case (80 contacts, three quarters of the steps in contact) the
    multirate step takes fewer than half the right-hand sides (37 533 of 91 247 measured) and
    the metrics stay within 2e-5 of the Dormand-Prince run (4.8e-6 measured)."""
    full = simulate(load_case(None, COLLISION))
    multi = simulate(load_case(None, {**COLLISION, **contact.VERLET}))
    assert multi.status == "ok" and len(multi.events) == len(full.events) == 80
    assert multi.timing["rhs_evaluations"] < 0.5 * full.timing["rhs_evaluations"]
    for key in ("xr_am_over_D", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U"):
        assert multi.metrics[key] == pytest.approx(full.metrics[key], rel=2e-5), key
    assert multi.metrics["phase"] == pytest.approx(full.metrics["phase"], abs=2e-5)
    np.testing.assert_allclose(multi.events["duration"], full.events["duration"], rtol=1e-3)
    np.testing.assert_allclose(multi.events["max_overlap"], full.events["max_overlap"], rtol=1e-3)
    assert multi.metrics != full.metrics  # a different computation, not the same one


@pytest.mark.parametrize(
    "extra",
    [{"forces.rotation": True}, {"forces.added_mass_derivative": "path"}, {"solver.mode": "paper"}],
)
def test_multirate_step_refused_where_it_cannot_hold_the_fluid(extra):
    with pytest.raises(ConfigError, match="solver.impact_step = 'verlet' cannot be combined"):
        load_case(None, {**contact.VERLET, **extra})
