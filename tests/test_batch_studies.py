"""The parallel batch kernel and the study presets."""

import pytest

from orelift import studies
from orelift.config import Case, load_case
from orelift.simulate import simulate, simulate_many


def test_batch_equals_single_runs_bit_for_bit():
    cases = [load_case(None, {"riser.motion.frequency": f, "run.periods": 24}) for f in (1.0, 1.5)]
    cases.append(load_case(None, {"particle.density": 2400.0, "run.periods": 24}))
    batch = simulate_many(cases, keep="series")
    metrics_only = simulate_many(cases, keep="metrics")
    for c, b, m in zip(cases, batch, metrics_only):
        single = simulate(c)
        assert b.metrics == single.metrics
        assert b.dataset["particle_position"].equals(single.dataset["particle_position"])
        assert m.dataset is None
        for k, v in single.metrics.items():
            assert m.metrics[k] == pytest.approx(v, rel=1e-12), k
        assert len(m.events) == len(single.events)


def test_batch_mixes_options_and_reports_failures():
    good = load_case(None, {})
    transient = load_case(None, {"run.periods": 21})  # the window holds the start-up transient
    starved = load_case(None, {"run.periods": 21, "solver.max_steps": 50})
    r_good, r_transient, r_bad = simulate_many([good, transient, starved])
    assert r_good.status == "ok"
    assert r_transient.status == "not_settled" and r_transient.settle_drift > good.run.settle_tolerance
    assert r_bad.status == "max_steps" and r_bad.metrics is None


def test_s1_is_table_1_exactly():
    pairs = studies.cases("S1")
    assert len(pairs) == 91
    by_f = {}
    for g, c in pairs:
        by_f.setdefault(round(g["f_star"], 4), []).append(g["a_star"])
        assert c.f_star == pytest.approx(g["f_star"]) and c.a_star == pytest.approx(g["a_star"])
        assert c.beta == 2.0 and c.lam == pytest.approx(0.15)
    assert by_f[0.05] == [0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.25, 1.5, 1.75, 2.0, 3.0, 4.0]
    assert by_f[0.06] == [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.25, 1.5, 1.75, 2.0, 2.5]
    common = [0.25, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.25, 1.5, 1.75, 2.0]
    for f in (0.07, 0.075, 0.1, 0.15, 0.2):
        assert by_f[f] == common
    assert sorted(by_f) == [0.05, 0.06, 0.07, 0.075, 0.1, 0.15, 0.2]


def test_s2_s3_definitions():
    s2 = studies.cases("S2")
    assert sorted({c.beta for _, c in s2}) == [1.5, 1.8, 2.0, 2.2, 2.4]
    assert {round(c.a_star, 6) for _, c in s2} == {0.5, 1.5}
    assert all(c.particle.diameter == pytest.approx(0.015) and c.f_star == pytest.approx(0.1) for _, c in s2)
    s3 = studies.cases("S3")
    assert sorted(round(c.lam, 6) for _, c in s3 if c.a_star == 0.5) == [0.1, 0.125, 0.15, 0.18, 0.2, 0.25]
    assert all(c.beta == 2.0 and c.riser.diameter == 0.1 for _, c in s3)


def test_study_from_a_user_base_case():
    base = load_case(None, {"riser.diameter": 0.2, "riser.axial_velocity": 2.0})
    _, c = studies.cases("S1", base)[0]
    assert c.riser.motion.frequency == pytest.approx(0.05 * 2.0 / 0.2)
    assert c.riser.motion.amplitude == pytest.approx(0.4 * 0.2)
    with pytest.raises(ValueError, match="S4"):
        studies.cases("S4")
    assert Case().riser.diameter == 0.1
