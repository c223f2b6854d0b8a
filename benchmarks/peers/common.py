"""What every peer runner shares: the benchmark cases, the metrics of a sampled trajectory
(orelift's own metric code), and the driver that resolves wall contacts with a solver that stops
at events.

A contact is resolved as orelift resolves it (docs/model.md §4): the solver stops at the located
start of the contact (overlap = 0 rising), the tangential spring is reset, the contact force is
switched on and the step is capped at t_c/N (t_c the Hertz time at the measured normal impact
speed, ``orelift.core.integrator.hertz_step``); it stops again at the end of the contact, where
the spring is reset and free flight resumes with the free-flight step cap. The end is located
``EPS_END`` outside the wall (the event function of ``numba_rhs.events``), because a root finder
may land a little inside the wall at the start; the contact force acts only while the overlap
is positive, so that changes where the solver restarts, not the equations.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, field

import numpy as np

from orelift.analysis.metrics import Series, compute_metrics
from orelift.config import Case, load_case, make_case
from orelift.core.integrator import (
    WALL_RECORD,
    _normal_tangential,
    hertz_step,
)
from orelift.core.params import N_SAMPLE, N_STATE, riser_motion
from orelift.simulate import Prepared, merge_contact_states, prepare

# (a) no wall contact: f D/U = 0.1, A/D = 0.5, released off the axis (x, y) = (5, 10) mm
FREE = {"riser.motion.frequency": 1.0, "riser.motion.amplitude": 0.05, "release.x": 0.005, "release.y": 0.01}
# (b) the collision case: f D/U = 0.15, A/D = 1 (two contacts per period)
COLLISION = {"riser.motion.frequency": 1.5}
# the tight-tolerance reference the metric errors are measured against
REFERENCE = {"solver.rtol": 1e-12, "solver.atol": 1e-14, "solver.contact_steps": 400}
METRICS = ("xr_am_over_D", "phase", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U")
EPS_END = 1e-8  # m: above numbalsoda's event-time tolerance (1e-8 s) times the impact speed
WINDOW = 600  # output times per solver call in the segmented drivers (more than half a period)


@dataclass
class Setup:
    """One benchmark case, packed for the kernels (history force off: the default)."""

    name: str
    case: Case
    prep: Prepared
    contact: bool

    @property
    def rtol(self) -> float:
        return self.case.solver.rtol

    @property
    def atol(self) -> float:
        return self.case.solver.atol

    @property
    def max_step(self) -> float:
        return self.case.solver.max_step


def with_settings(case: Case, settings: dict) -> Case:
    """``case`` with dotted settings ({"solver.rtol": 1e-12, ...}) replaced."""
    data = case.model_dump()
    for key, value in settings.items():
        section, name = key.split(".")
        data[section][name] = value
    return make_case(data)


def tightened(case: Case) -> Case:
    """``case`` at the reference tolerances (``REFERENCE``)."""
    return with_settings(case, REFERENCE)


def setup(name: str, overrides: dict, contact: bool) -> Setup:
    case = load_case(None, overrides)
    assert not case.forces.history, "the peers have no history force"
    return Setup(name, case, prepare(case), contact)


@dataclass
class PeerRun:
    """A peer's trajectory at the output times, its contacts, and its counters."""

    states: np.ndarray  # (n_out, N_STATE)
    contacts: list = field(default_factory=list)  # (t_start, y_start, t_end, y_end) per contact
    steps: int | None = None  # accepted steps, where the peer exposes or lets us count them
    rhs_evaluations: int | None = None
    rhs_evaluations_derived: bool = False  # derived from the steps, not counted
    contact_step_caps: list = field(default_factory=list)  # t_c/N used per contact
    hertz_times: list = field(default_factory=list)


def metrics_of(case: Case, t_out: np.ndarray, states: np.ndarray, contacts: list) -> dict:
    """The metrics (30)-(34) of a sampled trajectory, by ``orelift.analysis.metrics`` on the same
    series ``orelift.simulate.finish`` builds: the samples plus the exact states at each contact
    start and end."""
    events = np.full(len(contacts), np.nan, dtype=WALL_RECORD)
    for i, (ts, ys, te, ye) in enumerate(contacts):
        events["t_start"][i] = ts
        events["y_start"][i] = ys[:6]
        if te is not None:
            events["t_end"][i] = te
            events["y_end"][i] = ye[:6]
    samples = np.zeros((len(t_out), N_SAMPLE))
    samples[:, :N_STATE] = states
    t, st = merge_contact_states(t_out, samples, events)
    riser = np.column_stack(riser_motion(case, t))
    series = Series(
        t=t, x_rel=st[:, 0] - riser[:, 0], vx_rel=st[:, 3] - riser[:, 2], vx=st[:, 3], vz=st[:, 5]
    )
    mot = case.riser.motion
    metrics, _ = compute_metrics(
        series,
        events["t_start"],
        case.duration,
        case.period,
        case.run.averaging_periods,
        mot.phase,
        case.riser.diameter,
        case.riser.axial_velocity,
    )
    return metrics


def metric_errors(metrics: dict, reference: dict) -> dict:
    """Absolute error of each metric (they are per D, per U or per period) and whether the
    collision count matches."""
    err = {k: abs(metrics[k] - reference[k]) for k in METRICS}
    err["max"] = max(err[k] for k in METRICS)
    err["collisions_per_period_matches"] = (
        metrics["collisions_per_period"] == reference["collisions_per_period"]
    )
    return err


def timed(fn, repeats: int):
    """(median wall time, all wall times, last result) of ``fn()`` called ``repeats`` times."""
    walls, out = [], None
    for _ in range(repeats):
        w0 = time.perf_counter()
        out = fn()
        walls.append(time.perf_counter() - w0)
    return statistics.median(walls), walls, out


def contact_step(s: Setup, t: float, y: np.ndarray) -> tuple[float, float]:
    """(t_c, t_c/N) at the normal impact speed of state y, as orelift's ``open_record``."""
    vn, _ = _normal_tangential(t, y, s.prep.p, s.prep.o, s.prep.motion)
    return hertz_step(s.prep.p, s.prep.o, vn)


def drive(s: Setup, solve_segment, run: PeerRun) -> PeerRun:
    """Integrate 0 -> t_end in segments, resolving every contact (module docstring).

    ``solve_segment(t0, y0, t1, window, in_contact, max_step)`` integrates from (t0, y0) towards
    t1 = window[-1], with the contact force on or off, stopping at the contact event, and returns
    (n, ys, event, t_event, y_event): the states at the first n times of ``window`` (those before
    the event), and where the event stopped it. Without an event it ran to t1, whose state is
    ys[-1]."""
    t_out = s.prep.t_out
    run.states[0] = s.prep.y0
    t, y = 0.0, s.prep.y0.copy()
    i = 1
    in_contact = False
    h_contact = s.max_step
    while i < len(t_out):
        window = t_out[i : i + WINDOW]
        n, ys, event, t_ev, y_ev = solve_segment(
            t, y, window, in_contact, h_contact if in_contact else s.max_step
        )
        run.states[i : i + n] = ys[:n]
        i += n
        if event:
            t, y = t_ev, np.array(y_ev, dtype=float)
            y[6:9] = 0.0  # the tangential spring is reset at contact start and end
            if not in_contact:
                t_c, h_contact = contact_step(s, t, y)
                run.contacts.append([t, y.copy(), None, None])
                run.contact_step_caps.append(h_contact)
                run.hertz_times.append(t_c)
            else:
                run.contacts[-1][2:] = [t, y.copy()]
            in_contact = not in_contact
        else:
            t, y = float(window[n - 1]), np.array(ys[n - 1], dtype=float)
    return run
