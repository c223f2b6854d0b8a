"""The 1-D riser read at each elevation's own vibration (issue #28): a table closure with a
vibration axis and the riser's modal motion (closure.vibration_shapes / vibration_histories). A
riser vibrating alike along it is the one-amplitude run bit for bit; a steady riser holds at each
level the state that carries the feed; the Engquist-Osher flux between levels keeps the solids
mass; bad input is refused with the rule."""

import numpy as np
import pytest

from orelift.riser import TableClosure, load_spec, simulate_riser
from orelift.riser import scheme as S
from orelift.riser.closure import drift_flux, inflow_state
from test_riser import SHORT, refused, stop_and_restart, synthetic_table, write

HISTORY = "t,sway\n0,0\n0.25,0.1\n0.5,0\n0.75,-0.1\n1,0\n"  # one mode swinging 0.1 m either way


def shapes(path, phi):
    """A mode shape 'sway' phi(z) over the 300 m riser of SHORT, 31 nodes from the foot."""
    z = np.linspace(0.0, 300.0, 31)
    return write(path, "z,sway\n" + "".join(f"{a:g},{b:.17g}\n" for a, b in zip(z, phi(z))))


def profile(tmp_path, phi):
    table = synthetic_table(tmp_path / "table.nc", vibration=True)  # slip 1.2 x at A = 0.2 m
    return {
        "closure.kind": "table",
        "closure.table": table,
        "closure.vibration_shapes": shapes(tmp_path / "shapes.csv", phi),
        "closure.vibration_histories": write(tmp_path / "history.csv", HISTORY),
    }


def test_a_riser_vibrating_alike_along_it_is_the_one_amplitude_run(tmp_path):
    """A uniform mode shape of amplitude 0.1 m: a surge runs bit for bit as with
    closure.vibration_amplitude = 0.1 (the one level it makes)."""
    keys = profile(tmp_path, np.ones_like)
    surge = write(tmp_path / "feed.csv", "t,rate\n0,4\n50,4\n52,8\n112,8\n114,4\n1000,4\n")
    base = {**SHORT, "feed.file": surge}
    modal = simulate_riser(load_spec(None, {**base, **keys}))
    one = {k: keys[k] for k in ("closure.kind", "closure.table")}
    alike = simulate_riser(load_spec(None, {**base, **one, "closure.vibration_amplitude": 0.1}))
    assert modal.closure["vibration_levels"] == 1 and modal.closure["vibration_amplitude_m"]["max"] == 0.1
    for var in ("concentration", "pump_pressure", "delivered_flow"):
        np.testing.assert_array_equal(modal.dataset[var].values, alike.dataset[var].values)


def test_a_steady_riser_holds_at_each_level_the_state_that_carries_the_feed(tmp_path):
    """A mode shape rising from 0 at the foot to 2 at the top (A from 0 to 0.2 m): the steady
    initial state is each cell's inflow state at its level, more solids held where the riser
    vibrates more; the scheme keeps it (first order beside a change of level) to 1e-12, and
    the top delivers the feed."""
    keys = profile(tmp_path, lambda z: 2.0 * z / 300.0)
    res = simulate_riser(load_spec(None, {**SHORT, **keys}))
    c = res.dataset["concentration"].values
    assert res.status == "ok" and res.closure["vibration_levels"] == 65
    q = 4.0 / 3.6 / (2000.0 * load_spec().area)
    low, high = (TableClosure.read(keys["closure.table"], 0.58, a) for a in (0.0, 0.2))
    assert c[0, 0] == inflow_state(low, q, 2.0) and c[0, -1] == inflow_state(high, q, 2.0)
    assert np.all(np.diff(c[0]) >= 0) and c[0, -1] > 1.05 * c[0, 0]
    assert np.abs(c[-1] - c[0]).max() < 1e-12
    flow = res.dataset["delivered_flow"].values
    np.testing.assert_allclose(flow, 4.0, rtol=1e-10)


def test_solids_settle_through_the_levels_into_the_bed_they_fill(tmp_path):
    """Pump stop and restart on a riser vibrating 0 to 0.2 m along it (the settling flux not
    monotone: the Engquist-Osher flux between levels): mass to 1e-12, a bed on the foot."""
    pump, feed = stop_and_restart(tmp_path)
    keys = profile(tmp_path, lambda z: 2.0 * z / 300.0)
    res = simulate_riser(load_spec(None, {**SHORT, **keys, "pump.file": pump, "feed.file": feed}))
    assert res.mass_balance["relative_error"] < 1e-12 and res.status == "plug"
    assert float(res.dataset["bed_height"].max()) > 0.0 and res.plug["lowest_z_m"] == 0.5
    assert float(res.dataset["concentration"].min()) >= 0.0


@pytest.mark.parametrize("j", [0.0, 0.3, 2.0])
def test_the_rising_part_of_the_flux(j):
    """f^+(u) = int_0^u max(f', 0) of the Richardson-Zaki flux: nondecreasing, f - f^+
    nonincreasing, and equal to the sum of f's rises on a fine grid."""
    work = np.array([0.6834784979374665, 2.356003542058419])
    ext, fext, dirs, chords = (
        np.zeros(S.MAX_EXTREMA),
        np.zeros(S.MAX_EXTREMA),
        np.zeros(9),
        np.zeros(S.N_SCAN),
    )
    m = S.prepare(S.LAW_RICHARDSON_ZAKI, work, j, 0.58, ext, fext, dirs, chords)
    u = np.union1d(np.linspace(0.0, 0.58, 2001), ext[:m])  # the sum of rises is exact on the pieces
    up = np.array([S.rising_part(v, j, S.LAW_RICHARDSON_ZAKI, work, ext, fext, dirs, m) for v in u])
    f = np.array([S.flux(S.LAW_RICHARDSON_ZAKI, work, v, j) for v in u])
    assert np.all(np.diff(up) >= -1e-15) and np.all(np.diff(f - up) <= 1e-15)
    np.testing.assert_allclose(
        up, np.concatenate([[0.0], np.cumsum(np.maximum(np.diff(f), 0.0))]), atol=1e-14
    )


def test_bad_vibration_input_is_refused_with_the_rule(tmp_path):
    keys = profile(tmp_path, np.ones_like)
    sets = [arg for k, v in keys.items() for arg in ("--set", f"{k}='{v}'")]
    out = refused(tmp_path, *sets, "--set", "pipe.length=400")
    assert "the mode shapes cover z = 0 to 300 m, not the elevations 0.5 to 399.5 m" in out
    big = shapes(tmp_path / "big.csv", lambda z: 3.0 * np.ones_like(z))
    out = refused(tmp_path, *sets, "--set", f"closure.vibration_shapes='{big}'", "--set", "pipe.length=300")
    assert "vibrates with A = 0.3 m at z = 0.5 m, outside the table" in out and "0 to 0.2 m" in out
    flat = synthetic_table(tmp_path / "flat.nc")
    out = refused(tmp_path, *sets, "--set", f"closure.table='{flat}'", "--set", "pipe.length=300")
    assert "has no vibration axis" in out
    out = refused(
        tmp_path,
        "--set",
        "closure.kind='table'",
        "--set",
        f"closure.table='{flat}'",
        "--set",
        f"closure.vibration_shapes='{big}'",
    )
    assert "closure.vibration_shapes and closure.vibration_histories: give both or neither" in out
    out = refused(tmp_path, *sets, "--set", "closure.vibration_amplitude=0.1")
    assert "give one of them" in out


def test_drift_flux_of_a_profile_is_per_cell(tmp_path):
    """The profile's slip and flux are each cell's at its own level."""
    from orelift.riser.simulate import closure_of

    spec = load_spec(None, {**SHORT, **profile(tmp_path, lambda z: 2.0 * z / 300.0)})
    closure = closure_of(spec)
    c = np.full(spec.cells, 0.05)
    f = drift_flux(closure, c, 2.0)
    low, high = closure.levels[0], closure.levels[-1]
    assert f[0] == drift_flux(low, 0.05, 2.0) and f[-1] == drift_flux(high, 0.05, 2.0)
