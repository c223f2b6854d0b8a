"""A single sphere settling in still fluid (U = 0) in every domain: the run ends ok with its
settling velocity, the terminal velocity of the model's own drag law; nothing is divided by U."""

import json
import math
import warnings

import pytest
from scipy.optimize import brentq
from typer.testing import CliRunner

from orelift import simulate
from orelift.cli import app
from orelift.config import load_case
from orelift.core.params import pack
from orelift.physics.drag import DRAG_PAPER, drag_factor_walls

STILL = {"riser.axial_velocity": 0.0, "riser.motion.amplitude": 0.0, "run.duration": 3.0}
DOMAINS = {
    "unbounded": {"domain": "unbounded"},
    "plane_wall": {"domain": "plane_wall", "release.z": 5.0},  # it falls about 2 m: the wall is not reached
    "riser": {"domain": "riser"},  # on the axis: the drag's wall factor of d/D
}


def terminal_velocity(case) -> float:
    """Drag (with the wall factors the kernel packs for this domain) equal to the weight less the
    buoyancy."""
    p, _, _ = pack(case)
    rho, mu, d = case.fluid.density, case.fluid.viscosity, case.particle.diameter
    weight = (case.particle.density - rho) * math.pi / 6 * d**3 * 9.81

    def balance(w):
        f = drag_factor_walls(DRAG_PAPER, rho * d * w / mu, p["k"], p["kf1"], p["kf2"])
        return 3 * math.pi * mu * d * f * w - weight

    return brentq(balance, 1e-6, 10.0, xtol=1e-14)


@pytest.mark.parametrize("domain", DOMAINS)
def test_settling_velocity_is_the_terminal_velocity(domain):
    case = load_case(None, {**STILL, **DOMAINS[domain]})
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no division by U = 0 anywhere
        r = simulate(case)
    assert r.ok
    assert r.settling_velocity == pytest.approx(terminal_velocity(case), rel=1e-9)
    assert math.isnan(case.f_star)
    if domain == "riser":
        assert r.metrics["xr_am_over_D"] == pytest.approx(0.0, abs=1e-12)
        assert r.metrics["collisions_per_period"] == 0
        for key in ("vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U"):
            assert math.isnan(r.metrics[key]), key
        assert r.wear is None
        assert r.regime.regime == "no_contact"
    else:
        assert r.metrics is None


@pytest.mark.parametrize("domain", DOMAINS)
def test_still_fluid_run_from_the_command_line(domain, tmp_path):
    """The issue's command (the riser moving as by default in the riser domain) exits 0 with the
    settling velocity in the summary, no NaN in its JSON."""
    sets = {"riser.axial_velocity": 0, "run.duration": 2, **DOMAINS[domain]}
    args = ["run", "--json", "--out", str(tmp_path)]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    res = CliRunner().invoke(app, args)
    assert res.exit_code == 0, res.output
    out = json.loads(res.stdout)
    assert out["status"] == "ok"
    assert 0.5 < out["settling_velocity"] < 0.8  # m/s, a 15 mm sphere of twice the water's density
    summary = json.loads((tmp_path / "summary.json").read_text(), parse_constant=pytest.fail)
    assert summary["settling_velocity"] == out["settling_velocity"]
    assert (tmp_path / "time_histories.png").stat().st_size > 0
