"""Closure (b) of the 1-D riser from the two-way coupled section (orelift.riser.section_table,
`orelift closure-table`): a uniform state of the riser is steady, and its solids velocity is the
section's at the table's nodes and within the table's interpolation error between them."""

import math

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

from orelift import sweep as sw
from orelift.cli import app
from orelift.config import load_case
from orelift.riser.simulate import simulate_riser
from orelift.riser.spec import load_spec
from orelift.swarm.simulate import simulate_swarm

BASE = {
    "run.periods": 2,
    "run.averaging_periods": 1,
    "riser.motion.amplitude": 0.0,
    "swarm.length": 0.1,
    "flow.control": "flux",
    "flow.flux": 1.0,
    "swarm.concentration": 0.05,
}
AREA = math.pi * 0.05**2


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    """A 2 x 2 sweep of sections (5 and 10 %, 1 and 2 m/s) made into a table by the CLI."""
    folder = tmp_path_factory.mktemp("closure")
    spec = folder / "sweep.toml"
    base = "\n".join(f'"{k}" = {v!r}'.replace("'", '"') for k, v in BASE.items())
    spec.write_text(
        f'combine = "product"\n[base]\n{base}\n[axes]\n"swarm.concentration" = [0.05, 0.1]\n"flow.flux" = [1.0, 2.0]\n'
    )
    store = sw.run(sw.load_spec(spec), folder / "sweep.zarr", workers=1)
    res = CliRunner().invoke(
        app, ["closure-table", str(folder / "sweep.zarr"), "--out", str(folder / "closure.nc")]
    )
    assert res.exit_code == 0, res.output
    return folder / "closure.nc", store


def steady_riser(path, c, j):
    """A 100 m riser fed at the solids flux of the state (c, j) of the table, from that state."""
    ds = xr.load_dataset(path)
    w = ds["slip"].interp(concentration=c, mixture_flux=j).item()
    q = c * (j - (1.0 - c) * w) * 2000.0 * AREA * 3.6 * (1.0 - 1e-12)  # t/h (a hair inside a top node)
    spec = load_spec(
        None,
        {
            "pipe.length": 100.0,
            "run.duration": 60.0,
            "run.output_interval": 10.0,
            "pump.flux": j,
            "feed.rate": q,
            "closure.kind": "table",
            "closure.table": str(path),
        },
    )
    res = simulate_riser(spec)
    assert res.ok, res.status
    return res.dataset


def test_the_table_holds_the_sections_and_a_c0_row(table):
    path, store = table
    ds = xr.load_dataset(path)
    assert ds["concentration"].values[0] == 0.0 and len(ds["concentration"]) == 3
    assert list(ds["mixture_flux"].values) == [1.0, 2.0]
    for k in range(store.sizes["case"]):
        row = store.isel(case=k)
        node = ds.sel(concentration=row["solids_fraction"].item(), mixture_flux=row["flow.flux"].item())
        assert node["slip"].item() == row["slip_velocity"].item()
        assert node["pressure_gradient"].item() == row["pressure_gradient"].item()
    # the c = 0 row: water only; the slip above the hindered rows', below the terminal velocity
    assert np.all(ds["pressure_gradient"][0] < ds["pressure_gradient"][1])
    assert np.all(ds["slip"][0] > ds["slip"][1])


def test_a_uniform_state_is_steady_with_the_sections_solids_velocity(table):
    """At every node the 1-D riser holds the state uniform and its v_s is the section's to 1e-9;
    between the nodes (7.5 %, 1.5 m/s) a section run there agrees with the riser within the
    table's interpolation error (2 %)."""
    path, store = table
    for k in range(store.sizes["case"]):
        row = store.isel(case=k)
        c, j = row["solids_fraction"].item(), row["flow.flux"].item()
        ds = steady_riser(path, c, j)
        conc = ds["concentration"].values
        assert np.abs(conc - c).max() < 1e-9 * c
        v_section = j - (1.0 - c) * row["slip_velocity"].item()
        np.testing.assert_allclose(ds["solids_velocity"].values, v_section, rtol=1e-9)
    mid = simulate_swarm(load_case(None, BASE | {"swarm.concentration": 0.075, "flow.flux": 1.5}))
    s = mid.metrics["section"]
    ds = steady_riser(path, s["in_situ_concentration"], 1.5)
    assert ds["solids_velocity"].values[-1, -1] == pytest.approx(s["solids_velocity"], rel=0.02)


def test_closure_table_refuses_a_sweep_without_the_axes(tmp_path):
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        '[base]\n"swarm.count" = 4\n"run.periods" = 2\n[axes]\n"riser.motion.frequency" = [1.0]\n'
    )
    sw.run(sw.load_spec(spec), tmp_path / "s.zarr", workers=1)
    res = CliRunner().invoke(
        app, ["closure-table", str(tmp_path / "s.zarr"), "--out", str(tmp_path / "t.nc")]
    )
    assert res.exit_code == 2 and "swarm.concentration" in res.output
    assert not (tmp_path / "t.nc").exists()
