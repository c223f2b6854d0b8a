"""Robustness: failure statuses, property-based input validation, determinism, interruption."""

import json
import math
import os
import signal
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from orelift import simulate
from orelift.cli import app
from orelift.config import ConfigError, load_case
from orelift.core import status
from orelift.result import write_atomic

runner = CliRunner()
COLLIDE = [
    "--set",
    "riser.motion.frequency=1.5",
    "--set",
    "run.periods=21",
    "--set",
    "run.averaging_periods=20",
]


@pytest.mark.parametrize(
    "sets, expected",
    [
        (["--set", "solver.max_steps=10"], "max_steps"),
        (["--set", "particle.youngs_modulus=1e3"], "wall_penetration"),
        (
            ["--set", "particle.youngs_modulus=1e35", "--set", "riser.youngs_modulus=1e35"],
            "step_size_underflow",
        ),
    ],
)
def test_failure_status_reported_in_json_and_exit_code(tmp_path, sets, expected):
    res = runner.invoke(app, ["run", *COLLIDE, *sets, "--out", str(tmp_path / "o"), "--json"])
    assert res.exit_code == 1, res.output
    doc = json.loads(res.stdout)
    assert doc["status"] == expected and doc["metrics"] is None
    assert doc["explanation"] == status.EXPLANATIONS[expected]
    assert doc["failure"]["time_s"] >= 0 and len(doc["failure"]["position_m"]) == 3
    if expected == "wall_penetration":
        assert doc["failure"]["wall_overlap_m"] > 0.05 * 0.015
    assert (tmp_path / "o" / "result.nc").exists()  # what was computed is kept, flagged


def test_not_settled_is_a_status_not_an_average():
    r = simulate(load_case(None, {"run.periods": 21}))
    assert r.status == "not_settled" and r.settle_drift > r.case.run.settle_tolerance


def test_non_finite_state_stops_with_status():
    from orelift.core.integrator import N_COUNTERS, WALL_RECORD, integrate
    from orelift.core.params import N_SAMPLE, N_STATE, initial_state, pack

    case = load_case(None, {"run.periods": 2, "run.averaging_periods": 1})
    p, o, motion = pack(case)
    p["mu_f"] = math.nan  # no valid configuration gets here: the guard is for the kernel itself
    samples = np.full((10, N_SAMPLE), np.nan)
    code, _, _ = integrate(
        initial_state(case),
        2.0,
        p,
        o,
        motion,
        np.linspace(0, 2, 10),
        samples,
        np.empty(10, dtype=WALL_RECORD),
        np.zeros(N_COUNTERS, dtype=np.int64),
        np.zeros((0, 5)),
        np.zeros(N_STATE),
    )
    assert status.NAMES[code] == "non_finite"


def test_a_loose_tolerance_steps_back_from_a_stage_beyond_the_wall():
    """At rtol 1e-4 the free-flight steps of the collision case grow long enough that a trial's
    stage lands beyond the pipe wall, where the power-law profile's shear and Laplacian overflow
    (the trial's state is NaN): the trial is rejected and retried at a tenth of the step, and the
    run finds every contact of the run at
    the default tolerances, its metrics within 1e-3 (it stopped at t = 0.21 s, non_finite,
    before)."""
    loose = simulate(
        load_case(None, {"riser.motion.frequency": 1.5, "solver.rtol": 1e-4, "solver.atol": 1e-6})
    )
    default = simulate(load_case(None, {"riser.motion.frequency": 1.5}))
    assert loose.status == default.status == "ok"
    assert len(loose.events) == len(default.events) == 80
    for name in ("xr_am_over_D", "vpz_ave_over_U", "vpxre_am_over_U"):
        assert abs(loose.metrics[name] - default.metrics[name]) < 1e-3, name


def test_extreme_parameters_finish():
    """A/D = 10, f D/U = 1, lambda = 0.5, beta = 10: a documented status, within the step budget."""
    r = simulate(
        load_case(
            None,
            {
                "riser.motion.amplitude": 1.0,
                "riser.motion.frequency": 10.0,
                "particle.diameter": 0.05,
                "particle.density": 10000.0,
            },
        )
    )
    assert r.status in status.NAMES.values()
    assert r.timing["steps"] < r.case.solver.max_steps


def test_results_are_bit_identical():
    c = load_case(None, {"riser.motion.frequency": 1.5, "run.periods": 21, "run.averaging_periods": 20})
    a, b = simulate(c), simulate(c)
    assert a.dataset["particle_velocity"].equals(b.dataset["particle_velocity"])
    assert a.events.equals(b.events)


def test_interrupted_write_leaves_nothing(tmp_path):
    target = tmp_path / "result.nc"

    def writer(tmp):
        with open(tmp, "wb") as f:
            f.write(b"partial")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(target, writer)
    assert not list(tmp_path.iterdir())


KILLING_RUN = """
import os, signal, sys
import orelift.result as result
stage, moment, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
real, calls = result.write_atomic, []

def write_atomic(path, writer):  # SIGKILL at a moment of the run's own progress
    calls.append(path)
    if len(calls) - 1 == stage and moment == "before":
        os.kill(os.getpid(), signal.SIGKILL)

    def half_written(tmp):
        writer(tmp)
        if len(calls) - 1 == stage and moment == "during":
            with open(tmp, "r+b") as f:
                f.truncate(os.path.getsize(tmp) // 2)
            os.kill(os.getpid(), signal.SIGKILL)

    real(path, half_written)

result.write_atomic = write_atomic
from orelift.cli import main
sys.argv = ["orelift", "run", "--set", "run.periods=5", "--set", "run.averaging_periods=2", "--out", out]
main()
"""
OUTPUTS = ("result.nc", "summary.json", "time_histories.png")  # in the order orelift run writes them


@pytest.mark.parametrize(
    "stage, moment", [(0, "before"), (0, "during"), (1, "during"), (2, "during"), (3, "never")]
)
def test_killed_run_never_leaves_a_truncated_result(tmp_path, stage, moment):
    """SIGKILL before or in the middle of each file `orelift run` writes (the file half written at
    its temporary name): every output is either absent or complete, never truncated."""
    out = tmp_path / "out"
    proc = subprocess.run(
        [sys.executable, "-c", KILLING_RUN, str(stage), moment, str(out)], capture_output=True, timeout=300
    )
    assert proc.returncode == (0 if moment == "never" else -signal.SIGKILL)
    visible = sorted(f.name for f in out.glob("*") if not f.name.startswith(".")) if out.exists() else []
    assert visible == sorted(OUTPUTS[:stage])  # the files finished before the kill, and no other
    if stage > 0:
        with xr.open_dataset(out / "result.nc", engine="h5netcdf") as ds:
            assert ds.sizes["time"] > 0 and "config_toml" in ds.attrs
    if stage > 1:
        assert json.loads((out / "summary.json").read_text())["status"] in {"ok", "not_settled"}


# --- property-based input validation ---------------------------------------------------------

POSITIVE_KEYS = [
    "fluid.density",
    "fluid.viscosity",
    "riser.diameter",
    "particle.diameter",
    "particle.density",
    "particle.youngs_modulus",
    "riser.youngs_modulus",
    "riser.motion.frequency",
    "run.periods",
]
BAD_VALUES = st.sampled_from([0.0, -1.0, -1e-9, math.nan, math.inf, -math.inf, "abc", [1, 2]])
RANGED = {
    "contact.restitution": st.one_of(
        st.floats(max_value=0.0, allow_nan=False),
        st.floats(min_value=1.0001, allow_nan=False, allow_infinity=False),
    ),
    "particle.poisson_ratio": st.one_of(
        st.floats(max_value=-1.0, allow_nan=False),
        st.floats(min_value=0.5, allow_nan=False, allow_infinity=False),
    ),
    "contact.friction": st.floats(max_value=-1e-12, allow_nan=False, allow_infinity=False),
    "riser.motion.amplitude": st.floats(max_value=-1e-12, allow_nan=False, allow_infinity=False),
}


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.sampled_from(POSITIVE_KEYS), BAD_VALUES)
def test_invalid_positive_fields_are_rejected_by_name(key, value):
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_case(None, {key: value})


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.sampled_from(sorted(RANGED)).flatmap(lambda k: st.tuples(st.just(k), RANGED[k])))
def test_out_of_range_fields_are_rejected_by_name(pair):
    key, value = pair
    with pytest.raises(ConfigError, match=key.replace(".", r"\.")):
        load_case(None, {key: value})


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.text(alphabet="abcdefghijklmnopqrstuvwxyz._", min_size=1, max_size=25))
def test_unknown_keys_are_rejected(key):
    from orelift.config import config_keys

    if key in config_keys():
        return
    with pytest.raises(ConfigError, match="unknown key"):
        load_case(None, {key: 1.0})


VALID = st.fixed_dictionaries(
    {
        "fluid.density": st.floats(800.0, 1200.0),
        "particle.density": st.floats(1100.0, 5000.0),
        "particle.diameter": st.floats(0.003, 0.03),
        "riser.motion.frequency": st.floats(0.3, 3.0),
        "riser.motion.amplitude": st.floats(0.0, 0.3),
        "contact.restitution": st.floats(0.05, 1.0),
        "contact.friction": st.floats(0.0, 1.0),
        "release.x": st.floats(-0.02, 0.02),
        "forces.drag_law": st.sampled_from(["paper", "clift_gauvin"]),
    }
)


@settings(derandomize=True, max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(VALID)
def test_valid_configs_run_or_report_a_documented_status(over):
    case = load_case(
        None, {**over, "run.periods": 3, "run.averaging_periods": 2, "run.samples_per_period": 64}
    )
    r = simulate(case)
    assert r.status in status.NAMES.values()
    if r.status in ("ok", "not_settled"):
        assert all(np.isfinite(v) for k, v in r.metrics.items() if k != "collision_phases")
    else:
        assert r.failure is not None


def test_validate_refuses_to_overwrite(tmp_path):
    (tmp_path / "validation.json").write_text("[]")
    res = runner.invoke(app, ["validate", "--only", "contact", "--out", str(tmp_path)])
    assert res.exit_code == 2 and "--force" in res.output
    assert os.path.getsize(tmp_path / "validation.json") == 2


def test_event_buffer_overflow_is_a_status():
    from orelift.core.integrator import N_COUNTERS, WALL_RECORD, integrate
    from orelift.core.params import N_SAMPLE, N_STATE, initial_state, pack

    case = load_case(None, {"riser.motion.frequency": 1.5})
    p, o, motion = pack(case)
    code, n_ev, t = integrate(
        initial_state(case),
        case.duration,
        p,
        o,
        motion,
        np.linspace(0, 1, 5),
        np.full((5, N_SAMPLE), np.nan),
        np.empty(2, dtype=WALL_RECORD),
        np.zeros(N_COUNTERS, dtype=np.int64),
        np.zeros((0, 5)),
        np.zeros(N_STATE),
    )
    assert status.NAMES[code] == "event_overflow" and n_ev == 2 and t < case.duration


def test_full_contact_records_are_given_room(monkeypatch):
    """A run that fills its contact records is rerun with twice the room until they suffice: from
    one record at first, single and batched runs give the roomy run's contacts and metrics."""
    import importlib

    core = importlib.import_module("orelift.simulate")  # the module (the package exports its function)
    case = load_case(None, {"riser.motion.frequency": 1.5, "run.periods": 6})
    roomy, (roomy_batch,) = simulate(case), core.simulate_many([case], keep="series")
    monkeypatch.setattr(core, "event_capacity", lambda c: 1)
    tight, (tight_batch,) = simulate(case), core.simulate_many([case], keep="series")
    assert len(roomy.events) > 4 and roomy.status == tight.status == tight_batch.status == "ok"
    for a, b in ((roomy, tight), (roomy_batch, tight_batch)):
        assert a.events.equals(b.events) and a.metrics == b.metrics
        assert a.dataset["particle_position"].equals(b.dataset["particle_position"])
