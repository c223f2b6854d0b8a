"""Every script in examples/ runs (at reduced sizes) and gives what it says."""

import importlib.util
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).parents[1] / "examples"


def example(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_example_is_tested():
    tested = {
        "reference_case",
        "figure_eight",
        "regime_map",
        "gondret_validation",
        "tabulated_motion",
        "swarm_concentration",
        "riser_transients",
        "turbulent_dispersion",
    }
    assert {p.stem for p in EXAMPLES.glob("*.py")} == tested


def test_reference_case(tmp_path):
    metrics = example("reference_case").main(tmp_path, periods=8, averaging_periods=4)
    assert (tmp_path / "reference_case.png").stat().st_size > 10_000
    assert metrics["collisions_per_period"] == 0 and 0.2 < metrics["vpz_ave_over_U"] < 0.35


def test_figure_eight(tmp_path):
    metrics = example("figure_eight").main(tmp_path, periods=8, averaging_periods=4, amplitude_y=0.05)
    assert (tmp_path / "figure_eight.png").stat().st_size > 10_000
    # the in-line motion doubles the wall collisions per period at f D/U = 0.15, A/D = 1
    assert metrics["harmonic"]["collisions_per_period"] == 2
    assert metrics["figure of eight"]["collisions_per_period"] == 4


def test_regime_map(tmp_path):
    ds = example("regime_map").main(tmp_path, n=2, periods=6, averaging_periods=3)
    assert ds.sizes["case"] == 4 and bool(ds["done"].all())
    assert (tmp_path / "regime_map.png").exists() and (tmp_path / "regime_map.zarr").is_dir()
    corner = ds.set_index(case=["f_star", "a_star"])["collisions_per_period"]
    assert float(corner.sel(f_star=0.2, a_star=2.0)) > 0  # the fast, wide corner reaches the wall
    assert float(corner.sel(f_star=0.05, a_star=0.25)) == 0  # the slow, narrow one does not


def test_gondret_validation(tmp_path):
    checks = example("gondret_validation").main(tmp_path)
    assert len(checks) == 4 and all(c.passed for c in checks)
    assert (tmp_path / "gondret.png").exists()


def test_tabulated_motion(tmp_path):
    """The shipped two-frequency record is the one the script writes; run from it, the metric
    period is the 1.5 Hz spectral peak's and the particle hits the wall twice a period."""
    module = example("tabulated_motion")
    assert module.RECORD.read_text() == module.record_text()
    summary = module.main(tmp_path, periods=8, averaging_periods=4)
    assert summary["metric_period_source"] == "the spectral peak of the table"
    assert summary["metric_period_s"] == pytest.approx(1 / 1.5, rel=1e-3)
    assert (
        summary["metrics"]["collisions_per_period"] == 2 and summary["wear"]["max_thinning_mm_per_year"] > 0
    )
    assert (tmp_path / "tabulated_motion.png").exists() and (tmp_path / "tabulated_motion_wear.png").exists()


def test_swarm_concentration(tmp_path):
    """The study's table at one small fraction: the single particle, then equal and spread sizes."""
    module = example("swarm_concentration")
    table = module.study(2, 0.3, fractions=(0.02,), cases={"collision": 1.5})
    assert list(table["sizes"]) == ["single", "equal", "lognormal"]
    assert (table["transport_velocity_over_U"] > 0.1).all() and (table["particles"][1:] > 1).all()
    assert (table["thinning_per_solids_flow"] > 0).all()  # the collision case hits the wall
    module.figure(table).savefig(tmp_path / "study.png")
    assert (tmp_path / "study.png").stat().st_size > 10_000


def test_riser_transients(tmp_path):
    """The riser study in a 300 m riser: the surge's slug front at its Rankine-Hugoniot speed, no
    plug; the stop's bed on the foot, lifted at the restart; the solids conserved."""
    res = example("riser_transients").main(tmp_path, length=300.0, duration=500.0, start=50.0)
    s, p = res["surge"], res["stop"]
    assert (
        s["status"] == "ok"
        and abs(s["front_speed_m_s"] / s["rankine_hugoniot_speed_of_the_slug_front_m_s"] - 1) < 0.02
    )
    assert p["status"] == "plug" and p["packed_bed_height_m"] > 0 and p["bed_lifted_after_restart_s"] < 10
    assert 25.0 < p["fall_back_at_the_top_m"] < 45.0  # 58 s at the settling speed, about 0.6 m/s
    assert max(s["mass_balance_relative_error"], p["mass_balance_relative_error"]) < 1e-12
    assert (tmp_path / "riser_stop_foot.png").stat().st_size > 10_000


def test_turbulent_dispersion(tmp_path):
    """The dispersion study on four S1 cases with two seeds: the deterministic run and every
    realisation complete, the realisations differ, and the paper's collision case keeps touching
    the wall."""
    from orelift import studies

    s1 = [c for g, c in studies.cases("S1") if g["f_star"] == 0.15 and g["a_star"] in (0.25, 0.5, 1.0, 2.0)]
    res = example("turbulent_dispersion").main(tmp_path, seeds=2, periods=6.0, s1=s1)
    cases, table = res["cases"].set_index("case"), res["s1"]
    assert len(table) == 4 and (table["ok_on"] == 2).all() and (table["status_off"] != "failed").all()
    assert (cases["vpz_ave_over_U_on_std"] > 0).all()
    assert (
        cases.loc["collision", "with_contact_on"] == 1.0
        and cases.loc["collision", "collisions_per_period_off"] > 0
    )
    assert (tmp_path / "dispersion_s1.png").stat().st_size > 10_000
