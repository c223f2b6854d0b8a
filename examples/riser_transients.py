"""The whole riser's transients (docs/riser.md §4): a 2 km riser of the paper's pipe (D = 0.1 m)
and particle (d = 15 mm, 2000 kg/m^3) lifting 4 t/h at j_m = 2 m/s, closed by Richardson-Zaki:

(i) a feed surge: the feed doubled for 60 s; the slug it makes, how fast it travels, whether it
    steepens into a plug, the delivered flow and the pump's pressure;
(ii) a pump stop of 60 s (the feed stops with it) and the restart: how far the solids fall back,
    the packed bed on the foot, the time until the delivered flow is back.

    python examples/riser_transients.py [--out riser-study] [--length 2000] [--duration 3600]
        [--closure-table closure.nc]

With --closure-table (closure (b): the two-way coupled section's table, ``orelift closure-table``
of the sweep examples/section_closure.toml) the surge is run again on it without vibration, with
the paper's reference vibration (A = 0.1 m) all along, and with the riser's first bending mode
(pinned at the foot and at the vessel: A = 0.1 m sin(pi z / L), the table read at each cell's
own amplitude).

Writes the tables, riser_surge_*.png and riser_stop_*.png into --out and prints the numbers.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

from orelift.riser import figures, load_spec, simulate_riser
from orelift.riser.closure import drift_flux, inflow_state
from orelift.riser.simulate import closure_of

FEED, PUMP = 4.0, 2.0  # t/h, m/s
GAP, RAMP = 60.0, 2.0  # length of the surge or stop, its ramps [s]


def table(path: Path, column: str, base: float, during: float, duration: float, start: float) -> str:
    rows = [(0.0, base), (start, base), (start + RAMP, during), (start + GAP, during)]
    rows += [(start + GAP + RAMP, base), (duration, base)]
    path.write_text(f"t,{column}\n" + "\n".join(f"{t:g},{v:g}" for t, v in rows) + "\n")
    return str(path)


def first_mode(out: Path, length: float, amplitude: float) -> dict:
    """Closure keys of the riser swinging in its first bending mode sin(pi z / L), ``amplitude``
    at mid-length, at 1 Hz (the shapes and one period of the history written into ``out``)."""
    z = np.linspace(0.0, length, 101)
    (out / "first_mode_shape.csv").write_text(
        "z,first\n" + "".join(f"{a:g},{math.sin(math.pi * a / length):.17g}\n" for a in z)
    )
    t = np.linspace(0.0, 1.0, 41)
    (out / "first_mode_history.csv").write_text(
        "t,first\n" + "".join(f"{a:g},{amplitude * math.sin(2 * math.pi * a):.17g}\n" for a in t)
    )
    return {
        "closure.vibration_shapes": str(out / "first_mode_shape.csv"),
        "closure.vibration_histories": str(out / "first_mode_history.csv"),
    }


def recovery_time(ds, after: float, target: float, tol: float = 0.05) -> float:
    """Seconds after ``after`` until the delivered flow is within ``tol`` of ``target`` for good."""
    t, q = ds["time"].values, ds["delivered_flow"].values
    off = np.nonzero((t > after) & (np.abs(q - target) > tol * target))[0]
    return float(t[off[-1] + 1] - after) if len(off) and off[-1] + 1 < len(t) else float("nan")


def front_speed(closure, c0: float, c1: float, dz: float) -> float:
    """The slug front's Rankine-Hugoniot speed [q]/[c] from the foot's base state c0 to its slug
    state c1, the length over the time to rise through the cells (each level's states the ones
    that carry the base and slug fluxes)."""
    levels = getattr(closure, "levels", (closure,))
    cell_level = getattr(closure, "cell_level", np.zeros(1, dtype=np.int64))
    foot = levels[cell_level[0]]
    q0, q1 = (float(drift_flux(foot, c, PUMP)) for c in (c0, c1))
    if len(levels) == 1:
        return (q1 - q0) / (c1 - c0)
    speeds = np.array(
        [(q1 - q0) / (inflow_state(lv, q1, PUMP) - inflow_state(lv, q0, PUMP)) for lv in levels]
    )
    return len(cell_level) * dz / float(np.sum(dz / speeds[cell_level]))


def surge(out: Path, length: float, duration: float, start: float, closure=None, tag: str = "") -> dict:
    """The feed surge, on Richardson-Zaki or on the spec keys ``closure``; figures named with ``tag``."""
    base = {"pipe.length": length, "run.duration": duration, "run.output_interval": 5.0, **(closure or {})}
    spec = load_spec(
        None, {**base, "feed.file": table(out / "surge_feed.csv", "rate", FEED, 2 * FEED, duration, start)}
    )
    res = simulate_riser(spec)
    ds = res.dataset
    c = ds["concentration"].values
    c0, c_peak_in = float(c[0, 0]), float(c[:, 0].max())
    top = ds["delivered_flow"].values
    arrive = float(ds["time"].values[np.argmax(top > FEED * 1.02)])
    rh = front_speed(closure_of(spec), c0, c_peak_in, length / spec.cells)
    fig = figures.concentration_map(ds, "feed surge: 4 to 8 t/h for 60 s")
    fig.savefig(out / f"riser_surge{tag}_concentration.png", dpi=110)
    figures.delivery(ds, "feed surge: delivered solids and pump pressure").savefig(
        out / f"riser_surge{tag}_delivery.png", dpi=110
    )
    p = ds["pump_pressure"].values
    return {
        "status": res.status,
        "base_concentration": c0,
        "slug_concentration_at_the_foot": c_peak_in,
        "slug_peak_concentration_at_the_top": float(c[:, -1].max()),
        "front_arrival_at_the_top_s": arrive - start,
        "front_speed_m_s": length / (arrive - start),
        "rankine_hugoniot_speed_of_the_slug_front_m_s": rh,
        "solids_speed_m_s": float(ds["solids_velocity"].values[0, 0]),
        "peak_delivered_t_per_h": float(np.nanmax(top)),
        "surge_time_above_4_4_t_per_h_s": float(np.sum(top > 1.1 * FEED) * 5.0),
        "pump_pressure_base_mpa": float(p[0] / 1e6),
        "pump_pressure_peak_mpa": float(p.max() / 1e6),
        "mass_balance_relative_error": res.mass_balance["relative_error"],
    }


def stop(out: Path, length: float, duration: float, start: float) -> dict:
    base = {"pipe.length": length, "run.duration": duration, "run.output_interval": 2.0}
    spec = load_spec(
        None,
        {
            **base,
            "feed.file": table(out / "stop_feed.csv", "rate", FEED, 0.0, duration, start),
            "pump.file": table(out / "stop_pump.csv", "flux", PUMP, 0.0, duration, start),
        },
    )
    res = simulate_riser(spec)
    ds = res.dataset
    c0 = float(ds["concentration"].values[0, 0])
    at_restart = ds.sel(time=start + GAP)
    solids_top = float(at_restart["z"].values[at_restart["concentration"].values > 0.5 * c0].max())
    restart = start + GAP
    figures.concentration_map(ds, "pump stop of 60 s and restart").savefig(
        out / "riser_stop_concentration.png", dpi=110
    )
    figures.concentration_map(
        ds, "pump stop: the riser's foot", z_range=(0.0, 60.0), t_range=(start - 20.0, start + GAP + 60.0)
    ).savefig(out / "riser_stop_foot.png", dpi=110)
    figures.delivery(ds, "pump stop: delivered solids and pump pressure").savefig(
        out / "riser_stop_delivery.png", dpi=110
    )
    p = ds["pump_pressure"].values
    return {
        "status": res.status,
        "explanation": res.explanation,
        "fall_back_at_the_top_m": length - solids_top,
        "packed_bed_height_m": float(ds["bed_height"].max()),
        "bed_formed_after_stop_s": res.plug["first_time_s"] - start if res.plug else None,
        "bed_lifted_after_restart_s": float(
            ds["time"].values[(ds["time"].values > restart) & (ds["bed_height"].values == 0)][0] - restart
        ),
        "delivery_resumes_after_restart_s": float(
            ds["time"].values[(ds["time"].values > restart) & (ds["delivered_flow"].values > 0.05 * FEED)][0]
            - restart
        ),
        "recovered_within_5_percent_after_restart_s": recovery_time(ds, restart, FEED),
        "peak_delivered_t_per_h": float(np.nanmax(ds["delivered_flow"].values)),
        "pump_pressure_base_mpa": float(p[0] / 1e6),
        "pump_pressure_stopped_mpa": float(at_restart["pump_pressure"] / 1e6),
        "pump_pressure_peak_mpa": float(p.max() / 1e6),
        "mass_balance_relative_error": res.mass_balance["relative_error"],
    }


def main(
    out: Path, length: float = 2000.0, duration: float = 3600.0, start: float = 600.0, closure_table=None
) -> dict:
    """Both transients, ``start`` s into a run of ``duration`` s in a riser ``length`` m long; with
    ``closure_table``, the surge on the section's table without and with vibration too."""
    out.mkdir(parents=True, exist_ok=True)
    results = {"surge": surge(out, length, duration, start), "stop": stop(out, length, duration, start)}
    if closure_table is not None:
        table_keys = {"closure.kind": "table", "closure.table": str(closure_table)}
        for amplitude, tag in ((0.0, "_table_still"), (0.1, "_table_vibrating")):
            keys = {**table_keys, "closure.vibration_amplitude": amplitude}
            results[f"surge{tag}"] = surge(out, length, duration, start, keys, tag)
        keys = {**table_keys, **first_mode(out, length, 0.1)}
        results["surge_table_first_mode"] = surge(out, length, duration, start, keys, "_table_first_mode")
    (out / "riser_study.json").write_text(json.dumps(results, indent=2))
    return results


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("riser-study"))
    ap.add_argument("--length", type=float, default=2000.0)
    ap.add_argument("--duration", type=float, default=3600.0)
    ap.add_argument("--closure-table", type=Path, default=None)
    args = ap.parse_args()
    print(json.dumps(main(args.out, args.length, args.duration, closure_table=args.closure_table), indent=2))
