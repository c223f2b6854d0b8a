"""``simulate(case) -> Result``: one particle in the vibrating riser, end to end."""

from __future__ import annotations

import math
import time

import numpy as np

from orelift.analysis.metrics import Series, compute_metrics, transient_periods
from orelift.config import Case
from orelift.core import status
from orelift.core.integrator import (
    E_T_END, E_T_START, E_Y_END, E_Y_START, N_COUNTERS, N_EVENT_FIELDS, integrate,
)
from orelift.core.params import N_STATE, O_MOTION, initial_state, pack
from orelift.core.reference import integrate_reference
from orelift.core.rhs import force_history
from orelift.physics.flow import riser_state
from orelift.result import Result, build_dataset, events_table


def output_times(case: Case) -> np.ndarray:
    """Uniform output grid: samples_per_period per riser period, both ends included."""
    n = int(round(case.run.periods * case.run.samples_per_period))
    return np.linspace(0.0, case.run.periods * case.period, n + 1)


def event_capacity(case: Case) -> int:
    return int(50 * case.run.periods) + 100


def merge_contact_states(t, states, events):
    """Insert the states at every contact start and end into the sampled series (sorted)."""
    extra_t, extra_y = [], []
    for ev in events:
        for col_t, col_y in ((E_T_START, E_Y_START), (E_T_END, E_Y_END)):
            if np.isfinite(ev[col_t]):
                y = np.zeros(N_STATE)
                y[:6] = ev[col_y:col_y + 6]
                extra_t.append(ev[col_t])
                extra_y.append(y)
    if not extra_t:
        return t, states
    t_all = np.concatenate([t, extra_t])
    y_all = np.vstack([states, np.array(extra_y)])
    order = np.argsort(t_all, kind="stable")
    return t_all[order], y_all[order]


def in_contact_mask(t, events):
    mask = np.zeros(len(t), dtype=np.bool_)
    for ev in events:
        end = ev[E_T_END] if np.isfinite(ev[E_T_END]) else np.inf
        mask |= (t > ev[E_T_START]) & (t < end)
    return mask


def simulate(case: Case, backend: str = "compiled") -> Result:
    """Run one case and return its time series, contact events, metrics and status.

    ``backend`` is ``"compiled"`` (the numba core) or ``"scipy"`` (the solve_ivp reference path of
    :mod:`orelift.core.reference`, for cross-checks and benchmarks). A numerical failure (step budget, step-size underflow, NaN, wall penetration) ends the
    integration early and is reported in ``Result.status``; metrics are then not computed.
    """
    p, o = pack(case)
    y0 = initial_state(case)
    t_out = output_times(case)
    t_end = float(t_out[-1])
    samples = np.full((len(t_out), N_STATE), np.nan)
    events = np.empty((event_capacity(case), N_EVENT_FIELDS))
    counters = np.zeros(N_COUNTERS, dtype=np.int64)

    w0 = time.perf_counter()
    run = {"compiled": integrate, "scipy": integrate_reference}.get(backend)
    if run is None:
        raise ValueError(f"backend = {backend!r}: must be 'compiled' or 'scipy'")
    code, n_ev, t_final = run(y0, t_end, p, o, t_out, samples, events, counters)
    wall = time.perf_counter() - w0
    events = events[:n_ev]

    done = np.isfinite(samples[:, 0])
    t, states = merge_contact_states(t_out[done], samples[done], events)
    mot = case.riser.motion
    riser = np.column_stack(riser_state(o[O_MOTION], mot.amplitude, mot.frequency, mot.phase, t))
    contact_mask = in_contact_mask(t, events)
    forces = force_history(t, states, contact_mask, p, o)

    metrics, drift, transient = None, math.nan, None
    name = status.NAMES[int(code)]
    if code == status.OK:
        series = Series(
            t=t, x_rel=states[:, 0] - riser[:, 0], vx_rel=states[:, 3] - riser[:, 1],
            vx=states[:, 3], vz=states[:, 5],
        )
        n_avg = case.run.averaging_periods
        metrics, drift = compute_metrics(
            series, events[:, E_T_START], t_end, case.period, n_avg, mot.phase,
            case.riser.diameter, case.riser.axial_velocity,
        )
        transient = transient_periods(
            series, case.period, int(math.floor(case.run.periods + 1e-9)), case.riser.diameter,
            case.run.settle_tolerance,
        )
        if drift > case.run.settle_tolerance:
            name = status.NAMES[status.NOT_SETTLED]

    timing = {
        "backend": backend,
        "integrate_s": wall,
        "steps": int(counters[0]),
        "rejected_steps": int(counters[1]),
        "rhs_evaluations": int(counters[2]),
        "contact_steps": int(counters[3]),
    }
    ds = build_dataset(case, t, states, riser, forces, contact_mask, events)
    return Result(
        case=case,
        status=name,
        t_final=float(t_final),
        dataset=ds,
        events=events_table(case, events),
        metrics=metrics,
        settle_drift=float(drift),
        transient_periods=transient,
        timing=timing,
    )
