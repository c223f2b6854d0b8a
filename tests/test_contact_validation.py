"""Contact mechanics on the plane wall (VERIFY.md 2), the wet restitution model and the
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


@pytest.mark.parametrize("name, material, speed, dmax, fmax, tc", [
    ("aluminium", contact.ALUMINIUM, 0.2, 49.7e-6, 11.37e3, 732e-6),
    ("alumina", contact.ALUMINA, 3.9, 8.09e-6, 615.0, 6.11e-6),
])
def test_elastic_hertz_impacts(name, material, speed, dmax, fmax, tc):
    checks = {c.quantity: c for c in contact.elastic(name, material, speed)}
    assert all(c.passed for c in checks.values())
    # and the VERIFY.md table values themselves, within their printed precision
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


def test_wet_restitution_per_impact():
    """e_wet = e_dry exp(-35/St), St = rho_p d v/(9 mu), evaluated at each impact (steel in oil)."""
    c = load_case(None, {"domain": "plane_wall", "particle.diameter": 0.003, "particle.density": 7800.0,
                         "fluid.density": 935.0, "fluid.viscosity": 0.01, "forces.drag_law": "clift_gauvin",
                         "release.z": 0.01, "contact.restitution": 0.97,
                         "contact.restitution_model": "wet_legendre2005", "run.duration": 0.15,
                         "run.output_step": 1e-4})
    ev = simulate(c).events
    assert len(ev) >= 3
    for _, row in ev.head(3).iterrows():
        st = 7800.0 * 0.003 * row["impact_normal_speed"] / (9 * 0.01)
        assert row["restitution"] == pytest.approx(0.97 * math.exp(-35 / st), rel=1e-12)
    assert ev["restitution"].is_monotonic_decreasing  # slower impacts, lower St, more film loss
    dry = simulate(c.model_copy(update={"contact": c.contact.model_copy(update={"restitution_model": "dry"})}))
    assert (dry.events["restitution"] == 0.97).all()


def test_wet_model_is_the_same_on_both_backends_and_in_the_reported_force():
    """The per-impact dashpot of the wet model is set by the contact record both backends share,
    and the force time series recomputes the contact force with each contact's own dashpot."""
    c = load_case(None, {"domain": "plane_wall", "particle.diameter": 0.003, "particle.density": 7800.0,
                         "fluid.density": 935.0, "fluid.viscosity": 0.01, "forces.drag_law": "clift_gauvin",
                         "release.z": 0.005, "release.vz": -0.5, "contact.restitution": 0.97,
                         "contact.restitution_model": "wet_legendre2005", "run.duration": 0.02,
                         "run.output_step": 1e-7})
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
    assert impulse == pytest.approx(m_eff * (e_fast["impact_normal_speed"] + e_fast["rebound_normal_speed"]), rel=0.005)


def test_coarse_contact_step_is_reported():
    r = simulate(load_case(None, {"riser.motion.frequency": 1.5, "solver.mode": "paper",
                                  "solver.paper_contact_step": 5e-6, "run.periods": 21,
                                  "run.averaging_periods": 20}))
    assert not r.events["step_ok"].any()
    assert r.warnings and "t_c/50" in r.warnings[0]
    fine = simulate(load_case(None, {"riser.motion.frequency": 1.5, "run.periods": 21, "run.averaging_periods": 20}))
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
    """St = 152: first two rebound velocities within 5 % of the data-derived values and the first
    apex within 10 % (the third bounce is 19 % slow, reported by `orelift validate`)."""
    from orelift.validation import gondret

    checks, data = gondret.run()
    by_case = {(c.case, c.quantity.split(" [")[0]): c for c in checks}
    assert by_case[("bounce 1", "rebound velocity")].passed
    assert by_case[("bounce 2", "rebound velocity")].passed
    assert by_case[("bounce 1", "apex height")].passed
    assert len(data["table"]) == 3
    # the wet model lowers e with every slower impact, with the same settings for every bounce
    e = [row["restitution_used"] for row in data["table"]]
    assert e[0] > e[1] > e[2]
