"""Every script in examples/ runs (at reduced sizes) and gives what it says."""

import importlib.util
from pathlib import Path

import pytest

from test_riser import synthetic_table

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
        "two_way_section",
        "fluidised_bed",
        "section_bump",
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


def test_section_bump(tmp_path):
    """The cross-scale check reduced (docs/riser.md §4): a concentration sine in a 1.2 m two-way
    section (400 particles, 0.5 s) travels with the particles (within 5 %; measured 1.1 %), more
    than 10 % faster than the kinematic wave of Richardson-Zaki's closure (measured 13 %)."""
    s = example("section_bump").main(tmp_path, length=1.2, bump=0.5, duration=0.5, skip=0.2)
    assert abs(s["bump_speed_m_s"] / s["mean_solids_velocity_m_s"] - 1.0) < 0.05
    assert s["relative_difference"]["richardson_zaki"] > 0.1
    assert (tmp_path / "section_bump.png").stat().st_size > 10_000


def test_riser_transients(tmp_path):
    """The riser study in a 300 m riser: the surge's slug front at its Rankine-Hugoniot speed, no
    plug; the stop's bed on the foot, lifted at the restart; the solids conserved."""
    table = synthetic_table(tmp_path / "table.nc", vibration=True)
    res = example("riser_transients").main(
        tmp_path, length=300.0, duration=500.0, start=50.0, closure_table=table
    )
    s, p = res["surge"], res["stop"]
    # the first bending mode (nil at the ends) between the still and the uniformly vibrating riser
    pressure = [
        res[f"surge_table_{k}"]["pump_pressure_base_mpa"] for k in ("still", "first_mode", "vibrating")
    ]
    assert pressure[0] < pressure[1] < pressure[2]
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


def test_two_way_section(tmp_path):
    table = example("two_way_section").study(tmp_path, 2, 0.2, [1.0, 3.0], [0.05], ["none"])
    assert list(table["status"]) == ["ok", "ok"]
    assert (tmp_path / "section_study.png").stat().st_size > 10_000 and (tmp_path / "study.csv").exists()
    slow, fast = table.iloc[0], table.iloc[1]
    assert fast["hydraulic_gradient"] > slow["hydraulic_gradient"] > 0  # the water's friction grows
    assert slow["delivered"] < slow["in_situ"]  # at 1 m/s the solids hold up
    assert abs(slow["excess_over_estimate"]) < 0.02  # the engineering estimate, without vibration


def test_fluidised_bed(tmp_path):
    """A 3 cm column instead of 0.1 m (the same bed, ten times fewer particles)."""
    out = example("fluidised_bed").bed_voidage([0.27, 0.3], 0.01, 1, "di_felice1994", diameter=0.03)
    for r in out["runs"]:
        assert r["solids_velocity"] < 0  # both settle: the bed is denser
        # the fluid and the wall hold the buoyant weight, less the mixture's acceleration (a short
        # run: the bed is still settling from its release at the fluid's velocity)
        held = (
            r["carried_over_buoyant_weight"]
            + r["wall_over_buoyant_weight"]
            - r["inertia_over_buoyant_weight"]
        )
        assert held == pytest.approx(1.0, abs=0.02) and r["carried_over_buoyant_weight"] > 0.85
    assert 0.55 < out["voidage"] < out["runs"][1]["eps"]
