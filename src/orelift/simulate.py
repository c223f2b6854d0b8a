"""``simulate(case) -> Result`` for one case and ``simulate_many(cases) -> [Result]`` for a batch.

Both run the same compiled kernel (``orelift.core.integrator.integrate``); a batch runs it in
parallel over cases (``orelift.core.batch.integrate_batch``). A batch can keep only the
metrics and contact events (``keep="metrics"``): then only the final averaging window is sampled.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from orelift.analysis.metrics import Series, compute_metrics, transient_periods, velocity_scale
from orelift.analysis.regime import Regime, classify, scaled_section
from orelift.analysis.wear import wall_wear
from orelift.config import Case
from orelift.core import status
from orelift.core.integrator import (
    N_COUNTERS,
    WALL_RECORD,
    integrate,
)
from orelift.core.params import N_SAMPLE, S_HISTORY, S_SPIN, history_table, initial_state, pack, riser_motion
from orelift.core.rhs import overlap
from orelift.physics.flow import axis_series
from orelift.result import Result, Samples, event_columns, step_warnings


def backend_function(name: str):
    """The integrator of a backend: the compiled core or the SciPy reference path."""
    if name == "compiled":
        return integrate
    if name == "scipy":
        from orelift.core.reference import integrate_reference

        return integrate_reference
    raise ValueError(f"backend = {name!r}: must be 'compiled' or 'scipy'")


def section_times(case: Case) -> np.ndarray:
    """The Poincaré section of the run: every time of riser phase 0, 2 pi f t + phi_0 = 2 pi k."""
    first = (-case.phase0 / (2 * math.pi)) % 1.0 * case.period
    return np.arange(first, case.duration * (1 + 1e-12), case.period)


def output_times(case: Case, window_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Uniform output grid, samples_per_period per riser period, both ends included (only the final
    averaging window and one period before it, for the phase search, when ``window_only``), with
    the section times merged in (a grid time within 1e-9 of a step stands for one); and the
    indices of the section times in it."""
    t_end = case.duration
    step = case.run.output_step or case.period / case.run.samples_per_period
    t = np.linspace(0.0, t_end, int(round(t_end / step)) + 1)
    if window_only:
        t = t[t >= t_end - (case.averaging_periods + 1) * case.period * (1 + 1e-12)]
    sec = section_times(case) if case.domain == "riser" else np.empty(0)
    i = np.clip(np.searchsorted(t, sec), 1, len(t) - 1)
    nearest = t[np.where(np.abs(t[i - 1] - sec) < np.abs(t[i] - sec), i - 1, i)]
    sec = np.where(np.abs(nearest - sec) <= 1e-9 * step, nearest, sec)  # snapped to the grid
    at = np.searchsorted(t, sec)
    off_grid = t[np.minimum(at, len(t) - 1)] != sec
    t = np.insert(t, at[off_grid], sec[off_grid])  # the union, both sorted (no sort of the whole grid)
    return t, np.searchsorted(t, sec)


def event_capacity(case: Case) -> int:
    """Contact records kept at first (a run that fills them is rerun with twice the room)."""
    return int(50 * case.duration / case.period) + 100


@dataclass
class Prepared:
    """A case packed for the kernel, with its output buffers."""

    case: Case
    p: np.void  # the particle record (orelift.core.params.PARAMS)
    o: np.void  # the options record (orelift.core.params.OPTIONS)
    motion: np.ndarray
    y0: np.ndarray
    t_out: np.ndarray
    section: np.ndarray  # indices of the Poincaré section times in t_out
    t_end: float
    hist: np.ndarray


def prepare(case: Case, window_only: bool = False) -> Prepared:
    p, o, motion = pack(case)
    t_out, section = output_times(case, window_only)
    return Prepared(
        case, p, o, motion, initial_state(case), t_out, section, case.duration, history_table(case)
    )


def merge_contact_states(t, samples, events):
    """Insert the states at every contact start and end into the sampled series (sorted), so that
    the extremes at the velocity jumps of a contact are in the series; the history force there is
    interpolated from the neighbouring samples."""
    t_min = t[0] if len(t) else 0.0
    times, states = [], []
    spins = []
    for at_t, at_y, at_w in (("t_start", "y_start", "w_start"), ("t_end", "y_end", "w_end")):
        keep = np.isfinite(events[at_t]) & (events[at_t] >= t_min)
        times.append(events[at_t][keep])
        states.append(events[at_y][keep])
        spins.append(np.nan_to_num(events[at_w][keep]))  # zero without rotation
    extra_t = np.concatenate(times)
    if not len(extra_t):
        return t, samples
    extra_y = np.zeros((len(extra_t), N_SAMPLE))
    extra_y[:, :6] = np.concatenate(states)
    extra_y[:, S_SPIN : S_SPIN + 3] = np.concatenate(spins)
    for i in range(3):
        extra_y[:, S_HISTORY + i] = np.interp(extra_t, t, samples[:, S_HISTORY + i])
    order = np.argsort(extra_t, kind="stable")  # each after the samples at its time: a stable merge
    at = np.searchsorted(t, extra_t[order], "right")
    return _insert_rows(t, at, extra_t[order]), _insert_rows(samples, at, extra_y[order])


def _insert_rows(a: np.ndarray, at: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``np.insert(a, at, rows, axis=0)`` for sorted ``at``, copied block by block (a third of
    its time: it moves the rows through a boolean mask)."""
    out = np.empty((len(a) + len(at), *a.shape[1:]), dtype=a.dtype)
    prev = 0
    for k, i in enumerate(at):
        out[prev + k : i + k] = a[prev:i]
        out[i + k] = rows[k]
        prev = i
    out[prev + len(at) :] = a[prev:]
    return out


def finish(
    prep: Prepared,
    code,
    n_ev,
    t_final,
    samples,
    events,
    counters,
    wall,
    backend,
    y_final,
    keep_series: bool = True,
) -> Result:
    """Metrics, periodic-state check, Dataset and Result from the kernel's raw output."""
    case = prep.case
    events = events[:n_ev]
    done = np.isfinite(samples[:, 0])
    t_reached, reached = (prep.t_out, samples) if done.all() else (prep.t_out[done], samples[done])
    t, states = merge_contact_states(t_reached, reached, events)
    riser = axis_series(
        prep.motion, t, np.ascontiguousarray(states[:, 2])
    )  # x_c, y_c, u_cx, u_cy, a_cx, a_cy

    metrics, drift, transient, regime, wear, settling = None, math.nan, None, None, None, None
    section = section_points(prep, samples, done)
    columns = event_columns(case, events)
    code = outside_motion(case, code, states[:, 2])
    name = status.NAMES[int(code)]
    still = case.riser.axial_velocity == 0
    if code == status.OK and still:
        settling = settling_velocity(t, states[:, 2], case.window_start)
    if code == status.OK and case.domain == "riser":  # the metrics (30)-(34) are the riser's
        series = Series(
            t=t,
            x_rel=states[:, 0] - riser[:, 0],
            vx_rel=states[:, 3] - riser[:, 2],
            vx=states[:, 3],
            vz=states[:, 5],
        )
        metrics, drift = compute_metrics(
            series,
            events["t_start"],
            prep.t_end,
            case.period,
            case.averaging_periods,
            case.phase0,
            case.riser.diameter,
            case.riser.axial_velocity,
        )
        if keep_series:
            transient = transient_periods(
                series,
                case.period,
                int(math.floor(case.duration / case.period + 1e-9)),
                case.riser.diameter,
                case.run.settle_tolerance,
            )
        if drift > case.run.settle_tolerance and case.forces.turbulent_dispersion == "off":
            name = status.NAMES[status.NOT_SETTLED]  # a random walk never settles to a periodic state
        first = np.searchsorted(columns["t_start"], case.window_start)  # in order: the window's are the last
        window = {name: values[first:] for name, values in columns.items()}
        scale = velocity_scale(case.riser.axial_velocity, settling or 0.0, case.riser.diameter, case.period)
        regime = window_regime(case, section, window, scale)
        if not still:  # the wear is at the solids flow the lifting carries
            wear = wall_wear(case, window, metrics["vpz_ave_over_U"] * case.riser.axial_velocity)

    timing = {
        "backend": backend,
        "integrate_s": wall,
        "steps": int(counters[0]),
        "rejected_steps": int(counters[1]),
        "rhs_evaluations": int(counters[2]),
        "contact_steps": int(counters[3]),
    }
    failure = None
    if code not in (status.OK,):
        failure = {
            "time_s": float(t_final),
            "position_m": [float(v) for v in y_final[:3]],
            "velocity_m_s": [float(v) for v in y_final[3:6]],
            "wall_overlap_m": float(overlap(t_final, y_final, prep.p, prep.o, prep.motion)),
        }
    return Result(
        case=case,
        status=name,
        t_final=float(t_final),
        event_columns=columns,
        metrics=metrics,
        settle_drift=float(drift),
        transient_periods=transient,
        timing=timing,
        warnings=step_warnings(columns),
        failure=failure,
        section=section,
        regime=regime,
        wear=wear,
        settling_velocity=settling,
        samples=Samples(t, states, riser, events, prep.p, prep.o, prep.motion) if keep_series else None,
    )


def settling_velocity(t: np.ndarray, z: np.ndarray, t0: float) -> float:
    """The particle's fall per second from ``t0`` to the end (positive downwards): its terminal
    settling velocity in still fluid once the window starts after the transient."""
    return float((np.interp(t0, t, z) - z[-1]) / (t[-1] - t0))


def outside_motion(case: Case, code: int, z: np.ndarray) -> int:
    """``status.OUTSIDE_MOTION`` when a modal motion's shapes do not cover the elevations the
    particle reached (outside them the motion would be an extrapolation), else ``code``."""
    motion = case.riser.motion
    if code != status.OK or motion.kind != "modal" or not len(z):
        return code
    z0, z1 = motion.record().z_range
    return status.OUTSIDE_MOTION if z.min() < z0 or z.max() > z1 else code


def section_points(prep: Prepared, samples: np.ndarray, done: np.ndarray) -> np.ndarray:
    """The Poincaré section reached: rows (t, x - x_c, y - y_c, z, v_x - u_cx, v_y - u_cy, v_z)."""
    idx = prep.section[done[prep.section]] if len(prep.section) else prep.section
    t = prep.t_out[idx]
    y = samples[idx]
    xc, yc, ucx, ucy, _, _ = riser_motion(prep.case, t, y[:, 2])
    return np.column_stack([t, y[:, 0] - xc, y[:, 1] - yc, y[:, 2], y[:, 3] - ucx, y[:, 4] - ucy, y[:, 5]])


def window_regime(case: Case, section: np.ndarray, window, velocity: float) -> Regime:
    """``orelift.analysis.regime.classify`` over the averaging window: its section points (the
    velocities over ``velocity``, ``velocity_scale``) and its wall contacts (``window``: the
    contacts' columns over it)."""
    t0 = case.window_start
    pts = scaled_section(section[section[:, 0] >= t0], case.riser.diameter, velocity)
    contacts = {
        "phase": window["phase"],
        "side": np.cos(np.radians(window["theta"])),
        "speed": window["impact_normal_speed"],
        "duration": window["duration"],
        "hertz_time": window["hertz_time"],
        "window_s": case.duration - t0,
    }
    return classify(pts, contacts, case.averaging_periods)


def simulate(case: Case, backend: str = "compiled") -> Result:
    """Run one case and return its time series, contact events, metrics and status.

    ``backend`` is ``"compiled"`` (the numba core) or ``"scipy"`` (the solve_ivp reference path of
    ``orelift.core.reference``, for cross-checks and benchmarks). A numerical failure (step
    budget, step-size underflow, NaN, wall penetration) ends the integration early and is reported
    in ``Result.status``; metrics are then not computed.
    """
    run = backend_function(backend)
    if backend == "scipy" and case.forces.turbulent_dispersion != "off":
        raise NotImplementedError(
            f"forces.turbulent_dispersion = '{case.forces.turbulent_dispersion}' is modelled by the "
            "compiled backend only (the SciPy reference path has no random walk)"
        )
    prep = prepare(case)
    capacity = event_capacity(case)
    w0 = time.perf_counter()
    while True:  # a run is deterministic: the rerun with more room is the run that had it
        samples = np.full((len(prep.t_out), N_SAMPLE), np.nan)
        events = np.empty(capacity, dtype=WALL_RECORD)
        counters = np.zeros(N_COUNTERS, dtype=np.int64)
        y_final = np.zeros(len(prep.y0))
        code, n_ev, t_final = run(
            prep.y0,
            prep.t_end,
            prep.p,
            prep.o,
            prep.motion,
            prep.t_out,
            samples,
            events,
            counters,
            prep.hist,
            y_final,
        )
        if code != status.EVENT_OVERFLOW:
            break
        capacity *= 2
    wall = time.perf_counter() - w0
    return finish(prep, code, n_ev, t_final, samples, events, counters, wall, backend, y_final)


def simulate_many(cases: list[Case], keep: str = "metrics") -> list[Result]:
    """Run many cases in one parallel compiled call (numba threads over cases), one call per
    shape of the motion array and of the state (the kernel is compiled per motion kind).

    ``keep="metrics"`` samples only the averaging window and returns results without a Dataset;
    ``keep="series"`` returns full results as ``simulate`` does. ``Result.timing["integrate_s"]``
    is the wall time of the whole batch.
    """
    if keep not in ("metrics", "series"):
        raise ValueError(f"keep = {keep!r}: must be 'metrics' or 'series'")
    window_only = keep == "metrics"
    preps = [prepare(c, window_only) for c in cases]
    groups: dict[tuple, list[int]] = {}
    for i, pr in enumerate(preps):
        groups.setdefault((pr.motion.shape, len(pr.y0)), []).append(i)
    results: dict[int, Result] = {}
    for rows in groups.values():
        for i, r in zip(rows, _run_batch([preps[i] for i in rows], window_only)):
            results[i] = r
    return [results[i] for i in range(len(preps))]


def _run_batch(preps: list[Prepared], window_only: bool, capacity: int = 0) -> list[Result]:
    """``simulate_many`` for cases whose motion arrays and states have one shape; the cases that
    fill their ``capacity`` contact records (at least each case's ``event_capacity``) are rerun
    with twice the room."""
    from orelift.core.batch import integrate_batch

    n, n_out = len(preps), max(len(pr.t_out) for pr in preps)
    cap = max([capacity] + [event_capacity(pr.case) for pr in preps])
    t_out = np.full((n, n_out), np.inf)  # padding is never reached
    for i, pr in enumerate(preps):
        t_out[i, : len(pr.t_out)] = pr.t_out
    samples = np.full((n, n_out, N_SAMPLE), np.nan)
    events = np.empty((n, cap), dtype=WALL_RECORD)
    n_modes = max(len(pr.hist) for pr in preps)
    hist = np.zeros((n, n_modes, 5))  # zero-weight padding
    for i, pr in enumerate(preps):
        hist[i, : len(pr.hist)] = pr.hist
    counters = np.zeros((n, N_COUNTERS), dtype=np.int64)
    codes = np.zeros(n, dtype=np.int64)
    y_final = np.zeros((n, len(preps[0].y0)))
    n_evs = np.zeros(n, dtype=np.int64)
    t_final = np.zeros(n)
    w0 = time.perf_counter()
    integrate_batch(
        np.array([pr.y0 for pr in preps]),
        np.array([pr.t_end for pr in preps]),
        np.array([pr.p for pr in preps]),
        np.array([pr.o for pr in preps]),
        np.array([pr.motion for pr in preps]),
        t_out,
        samples,
        events,
        counters,
        hist,
        y_final,
        codes,
        n_evs,
        t_final,
    )
    wall = time.perf_counter() - w0
    results = [
        finish(
            pr,
            codes[i],
            n_evs[i],
            t_final[i],
            samples[i, : len(pr.t_out)],
            events[i],
            counters[i],
            wall,
            "compiled-batch",
            y_final[i],
            keep_series=not window_only,
        )
        for i, pr in enumerate(preps)
    ]
    full = [i for i in range(n) if codes[i] == status.EVENT_OVERFLOW]
    if full:
        for i, r in zip(full, _run_batch([preps[i] for i in full], window_only, 2 * cap)):
            results[i] = r
    return results
