"""A 1-D transient riser run: the spec's closure, schedules and initial state through the compiled
scheme (``orelift.riser.scheme``), into c(z, t), v_s(z, t), the delivered solids flow, the pump's
pressure and the packing events (``RiserResult``)."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import xarray as xr

from orelift import __version__
from orelift.config import ConfigError
from orelift.motion_table import MotionTableError, modal_amplitude
from orelift.physics.drag import DRAG_CLIFT_GAUVIN, DRAG_PAPER, DRAG_STOKES
from orelift.riser.closure import G, RichardsonZaki, TableClosure, VibrationProfile, drift_flux, inflow_state
from orelift.riser.schedule import read_schedule
from orelift.riser.scheme import LIMITER_MINMOD, LIMITER_VAN_LEER, PACKED_TOL, STATUS_OK, solve
from orelift.riser.spec import RiserSpec

DRAG_LAWS = {"paper": DRAG_PAPER, "clift_gauvin": DRAG_CLIFT_GAUVIN, "stokes": DRAG_STOKES}
T_PER_H = 1000.0 / 3600.0  # kg/s per t/h


def closure_of(spec: RiserSpec):
    """The spec's closure object."""
    c = spec.closure
    if c.kind == "table" and c.table is not None and c.vibration_shapes and c.vibration_histories:
        z = cell_centres(spec)
        try:
            amplitude = modal_amplitude(c.vibration_shapes, c.vibration_histories, z)
        except MotionTableError as exc:
            raise ConfigError(f"closure.vibration_shapes: {exc}") from None
        return VibrationProfile.read(c.table, c.c_max, amplitude, z)
    if c.kind == "table" and c.table is not None:  # the spec requires the table with this kind
        return TableClosure.read(c.table, c.c_max, c.vibration_amplitude)
    return RichardsonZaki.for_particle(
        spec.particle.diameter,
        spec.particle.density,
        spec.fluid.density,
        spec.fluid.viscosity,
        DRAG_LAWS[c.drag_law],
        c.c_max,
        spec.pipe.diameter,
        spec.pipe.roughness,
        c.terminal_velocity,
        c.exponent,
    )


def cell_centres(spec: RiserSpec) -> np.ndarray:
    """The cells' centres, from the foot [m]."""
    return (np.arange(spec.cells) + 0.5) * (spec.pipe.length / spec.cells)


def schedules(spec: RiserSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(t, j_m [m/s]) of the pump and (t, feed [t/h]) of the feed."""
    T = spec.run.duration
    if spec.pump.file is not None:
        pump = read_schedule(spec.pump.file, "flux", "m/s", T)
    else:
        pump = (np.array([0.0]), np.array([spec.pump.flux]))
    if spec.feed.file is not None:
        feed = read_schedule(spec.feed.file, "rate", "t/h", T)
    else:
        feed = (np.array([0.0]), np.array([spec.feed.rate]))
    return (*pump, *feed)


def _check_coverage(closure, spec, pump_t, pump_j, feed_t, feed_q) -> None:
    """A table closure must hold the pump's flux over the run and the state the feed enters at (at
    every vibration level it passes through)."""
    if isinstance(closure, VibrationProfile):
        for level in closure.levels:
            _check_coverage(level, spec, pump_t, pump_j, feed_t, feed_q)
        return
    if not isinstance(closure, TableClosure):
        return
    js = closure.mixture_flux
    for t, j in zip(pump_t, pump_j):
        if not js[0] <= j <= js[-1]:
            raise ConfigError(
                f"{closure.source} does not cover the run's state j_m = {j:g} m/s at t = {t:g} s "
                f"(its mixture_flux axis spans {js[0]:g} to {js[-1]:g} m/s)"
            )
    times = np.union1d(pump_t, feed_t)
    times = times[times <= spec.run.duration]
    for t in times:
        j, q = np.interp(t, pump_t, pump_j), np.interp(t, feed_t, feed_q)
        c_in = inflow_state(closure, q, j)
        if not np.isfinite(c_in):  # the state the feed enters at lies beyond the table, if anywhere
            raise ConfigError(
                f"{closure.source} does not cover the run's state: the feed of {q:.4g} m/s (solids volume "
                f"per pipe area) entering at j_m = {j:g} m/s, t = {t:g} s needs a concentration beyond the "
                f"table's c up to {closure.concentration[-1]:g}"
            )


def _initial(spec, closure, j0, q0, n) -> np.ndarray:
    c0 = spec.initial.concentration
    if c0 == "steady":  # each vibration level at the state that carries the feed
        levels = getattr(closure, "levels", (closure,))
        level = getattr(closure, "cell_level", np.zeros(n, dtype=np.int64))
        c_in = np.array([inflow_state(lv, q0, j0) for lv in levels])
        if not np.all(np.isfinite(c_in)):
            raise ConfigError(
                f"initial.concentration = 'steady': the pump's j_m = {j0:g} m/s cannot carry the feed at "
                "t = 0 at any concentration up to closure.c_max (no steady state)"
            )
        return c_in[level]
    if not closure.covers(c0, j0):
        raise ConfigError(
            f"initial.concentration = {c0:g}: outside the closure's states ({closure.describe()})"
        )
    return np.full(n, float(c0))


@dataclass
class RiserResult:
    """A riser run: ``dataset`` (c(z, t), v_s(z, t) and the series), ``events`` (packing onsets
    and releases), ``status`` ('ok', 'plug': some cell packed, 'closure_range': the state left
    the closure's table and the run stopped there), ``explanation``, ``mass_balance``."""

    spec: RiserSpec
    dataset: xr.Dataset
    status: str
    explanation: str
    mass_balance: dict
    closure: dict
    timing: dict
    plug: dict | None = None
    stop: dict | None = None
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status != "closure_range"

    def summary(self) -> dict:
        ds = self.dataset
        flow = ds["delivered_flow"].values
        p = ds["pump_pressure"].values
        return {
            "status": self.status,
            "explanation": self.explanation,
            "mass_balance": self.mass_balance,
            "plug": self.plug,
            "stop": self.stop,
            "closure": self.closure,
            "delivered_flow_t_per_h": {
                "final": float(flow[-1]),
                "min": float(np.nanmin(flow)),
                "max": float(np.nanmax(flow)),
            },
            "pump_pressure_pa": {
                "final": float(p[-1]),
                "min": float(np.nanmin(p)),
                "max": float(np.nanmax(p)),
            },
            "max_packed_height_m": float(ds["packed_height"].max()),
            "timing": self.timing,
            "spec": self.spec.model_dump(mode="json"),
            "version": __version__,
            "warnings": self.warnings,
        }

    def to_netcdf(self, path: str | Path) -> None:
        """The dataset as NetCDF (h5netcdf), written atomically."""
        from orelift.result import write_atomic

        write_atomic(Path(path), lambda tmp: self.dataset.to_netcdf(tmp, engine="h5netcdf"))


def simulate_riser(spec: RiserSpec, initial: np.ndarray | None = None) -> RiserResult:
    """Run the 1-D riser of ``spec`` (``initial``: cell concentrations from the foot, overriding
    ``spec.initial``). Bad input (a schedule or closure table that breaks a rule, a table that
    does not cover the run's states) raises ``ConfigError``."""
    closure = closure_of(spec)
    pump_t, pump_j, feed_t, feed_rate = schedules(spec)
    rho_p, area, n, dz = spec.particle.density, spec.area, spec.cells, spec.pipe.length / spec.cells
    feed_q = feed_rate * T_PER_H / (rho_p * area)  # solids volume per pipe area and time [m/s]
    _check_coverage(closure, spec, pump_t, pump_j, feed_t, feed_q)
    if initial is None:
        c = _initial(spec, closure, pump_j[0], feed_q[0], n)
    else:
        c = np.array(initial, dtype=float)
        if c.shape != (n,) or not np.all(closure.covers(c, pump_j[0])):
            raise ConfigError(f"initial: {n} concentrations in the closure's states are needed")
    law, table, c_top = closure.kernel_law()
    tables = np.atleast_2d(table)
    level = getattr(closure, "cell_level", np.zeros(n, dtype=np.int64))
    T, step = spec.run.duration, spec.run.output_interval
    t_out = np.arange(0.0, T * (1 + 1e-12), step)
    if T - t_out[-1] > 1e-9 * T:
        t_out = np.append(t_out, T)
    limiter = LIMITER_MINMOD if spec.grid.limiter == "minmod" else LIMITER_VAN_LEER
    c_start = c.copy()
    t0 = time.perf_counter()
    status, filled, samples, fed, out, refused, events, n_ev, steps, cuts, stop_t, stop_cell = solve(
        c,
        dz,
        t_out,
        pump_t,
        pump_j,
        feed_t,
        feed_q,
        law,
        tables,
        level,
        spec.closure.c_max,
        c_top,
        spec.grid.order,
        limiter,
        spec.grid.cfl,
        spec.run.max_events,
    )
    wall = time.perf_counter() - t0
    times = t_out[:filled].copy()
    if status != STATUS_OK:
        times[-1] = stop_t
    samples, fed, out, refused = samples[:filled], fed[:filled], out[:filled], refused[:filled]
    z = cell_centres(spec)
    ds = _dataset(spec, closure, times, z, samples, fed, out, refused, pump_t, pump_j, feed_t, feed_rate)
    kg = rho_p * area
    m0, m1 = kg * dz * math.fsum(c_start), kg * dz * math.fsum(c)
    balance = {
        "fed_kg": kg * fed[-1],
        "delivered_kg": kg * out[-1],
        "in_pipe_start_kg": m0,
        "in_pipe_end_kg": m1,
        "refused_feed_kg": kg * refused[-1],
    }
    scale = max(balance["fed_kg"], balance["delivered_kg"], m0, m1, 1e-300)
    balance["relative_error"] = abs(balance["fed_kg"] - balance["delivered_kg"] - (m1 - m0)) / scale
    kept = min(n_ev, spec.run.max_events)
    packed_at_start = c_start >= spec.closure.c_max - PACKED_TOL
    ev = events[:kept]
    ds = ds.assign(
        event_time=("event", ev[:, 0], {"units": "s"}),
        event_z=(
            "event",
            z[ev[:, 1].astype(int)] if kept else np.zeros(0),
            {"units": "m", "long_name": "cell centre"},
        ),
        event_kind=("event", np.where(ev[:, 2] > 0, "packed", "released").astype(str)),
    )
    warnings = []
    if n_ev > kept:
        warnings.append(f"{n_ev - kept} packing events beyond run.max_events = {kept} were not kept")
    if balance["refused_feed_kg"] > 0:
        warnings.append(
            f"{balance['refused_feed_kg']:.4g} kg of the feed could not enter: the riser's foot was packed"
        )
    plug = stop = None
    if status != STATUS_OK:
        stop = {
            "time_s": float(stop_t),
            "z_m": float(z[int(stop_cell)]),
            "concentration": float(c[int(stop_cell)]),
        }
        state = "closure_range"
        explanation = (
            f"stopped at t = {stop_t:.6g} s: c = {stop['concentration']:.4g} at z = {stop['z_m']:.4g} m left "
            f"the closure's table (c up to {c_top:g}); no extrapolation"
        )
    elif kept or packed_at_start.any():
        onset = ev[ev[:, 2] > 0]
        cells = np.concatenate([np.nonzero(packed_at_start)[0], onset[:, 1].astype(int)])
        first_t, first_cell = (0.0, cells[0]) if packed_at_start.any() else (onset[0, 0], int(onset[0, 1]))
        plug = {
            "first_time_s": float(first_t),
            "first_z_m": float(z[first_cell]),
            "lowest_z_m": float(z[cells.min()]),
            "highest_z_m": float(z[cells.max()]),
            "packing_onsets": len(onset),
            "max_packed_height_m": float(ds["packed_height"].max()),
        }
        state = "plug"
        explanation = (
            f"packed (c = c_max = {spec.closure.c_max:g}) first at z = {plug['first_z_m']:.4g} m, "
            f"t = {plug['first_time_s']:.6g} s; packed up to {plug['max_packed_height_m']:.4g} m of riser at a sample"
        )
    else:
        state = "ok"
        explanation = "no cell reached the packing limit"
    timing = {"integrate_s": wall, "steps": int(steps), "cells": int(n), "flux_cuts": int(cuts)}
    ds.attrs.update({"status": state, "explanation": explanation, "orelift_version": __version__})
    return RiserResult(
        spec, ds, state, explanation, balance, closure.describe(), timing, plug, stop, warnings
    )


def _dataset(spec, closure, times, z, samples, fed, out, refused, pump_t, pump_j, feed_t, feed_rate):
    rho_p, area, L = spec.particle.density, spec.area, spec.pipe.length
    dz = z[1] - z[0]
    kg = rho_p * area
    j = np.interp(times, pump_t, pump_j)
    v_s = j[:, None] - (1.0 - samples) * np.stack([closure.slip(s, jj) for s, jj in zip(samples, j)])
    pressure = np.array(
        [
            dz * np.sum(closure.pressure_gradient(s, jj)) - spec.fluid.density * G * L
            for s, jj in zip(samples, j)
        ]
    )
    flow = np.full(len(times), np.nan)
    if len(times) > 1:
        flow[1:] = np.diff(out) / np.diff(times) * kg / T_PER_H
    flow[0] = max(float(drift_flux(closure, samples[0], j[0])[-1]), 0.0) * kg / T_PER_H
    packed = samples >= spec.closure.c_max - PACKED_TOL
    bed = np.where(packed.all(axis=1), len(z), np.argmin(packed, axis=1)) * dz
    return xr.Dataset(
        {
            "concentration": (
                ("time", "z"),
                samples,
                {"units": "1", "long_name": "solids volume fraction c"},
            ),
            "solids_velocity": (("time", "z"), v_s, {"units": "m/s", "long_name": "v_s = j_m - (1 - c) w"}),
            "mixture_flux": ("time", j, {"units": "m/s", "long_name": "pump flux j_m"}),
            "feed_rate": ("time", np.interp(times, feed_t, feed_rate), {"units": "t/h"}),
            "delivered_flow": (
                "time",
                flow,
                {
                    "units": "t/h",
                    "long_name": "solids leaving the top, mean over the interval before the sample",
                },
            ),
            "fed_mass": (
                "time",
                kg * fed,
                {"units": "kg", "long_name": "solids entered at the foot since t = 0"},
            ),
            "delivered_mass": (
                "time",
                kg * out,
                {"units": "kg", "long_name": "solids left at the top since t = 0"},
            ),
            "refused_mass": ("time", kg * refused, {"units": "kg", "long_name": "feed that could not enter"}),
            "solids_in_riser": ("time", kg * dz * samples.sum(axis=1), {"units": "kg"}),
            "pump_pressure": (
                "time",
                pressure,
                {
                    "units": "Pa",
                    "long_name": "integral of -dp/dz along the riser less the sea's hydrostatic rho_f g L",
                },
            ),
            "packed_height": (
                "time",
                dz * packed.sum(axis=1),
                {"units": "m", "long_name": "riser length at c_max"},
            ),
            "bed_height": ("time", bed, {"units": "m", "long_name": "packed column on the foot"}),
        },
        coords={
            "time": ("time", times, {"units": "s"}),
            "z": ("z", z, {"units": "m", "long_name": "cell centre"}),
        },
    )
