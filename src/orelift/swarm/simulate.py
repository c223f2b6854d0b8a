"""``simulate_swarm(case) -> SwarmResult``: many particles in a periodic section of the riser.

The case's ``swarm`` section gives the particles (``orelift.swarm.population``); each is packed
for the compiled core as a single-particle case of its own diameter and density, and the swarm
is integrated by ``orelift.swarm.driver.run_swarm``. One particle gives the single-particle run.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from orelift.config import Case
from orelift.core import status
from orelift.core.dispersion import N_WALK
from orelift.core.dopri import N_STAGES
from orelift.core.integrator import N_COUNTERS, N_WORK, STEPPER, WALL_RECORD
from orelift.core.params import (
    GRAVITY,
    N_SAMPLE,
    N_TERMS,
    history_table,
    initial_state,
    pack,
)
from orelift.physics.history import N_HS
from orelift.physics.voidage import VOIDAGE_LAWS, VOIDAGE_NONE, VOIDAGE_RICHARDSON_ZAKI, richardson_zaki_chi
from orelift.simulate import output_times
from orelift.swarm import stream
from orelift.swarm.cluster import PAIR_RECORD
from orelift.swarm.driver import N_DIAGNOSTICS, local_voidage, run_swarm, set_voidage
from orelift.swarm.pair import pair_material
from orelift.swarm.population import initial_positions, population
from orelift.swarm.result import SwarmResult, build_swarm_dataset, finish_swarm
from orelift.swarm.section import U_ROW, SectionFlow, flow_arrays, flux_case
from orelift.swarm.state import Settings, Swarm


def particle_case(case: Case, diameter: float, density: float, position, velocity) -> Case:
    """The single-particle case of one member: its diameter and density, released at
    ``position`` (relative to the axis) with ``velocity`` relative to the fluid."""
    c = case.model_copy(deep=True)
    c.particle.__dict__.update(diameter=float(diameter), density=float(density))
    c.release.__dict__.update(
        x=float(position[0]),
        y=float(position[1]),
        z=float(position[2]),
        vx=float(velocity[0]),
        vy=float(velocity[1]),
        vz=float(velocity[2]),
    )
    return c


def prepare_particles(case: Case, positions=None, velocities=None):
    """(members' cases, p rows, o, motion, initial states) of the swarm; ``positions`` and
    ``velocities`` (N, 3) replace the random placement at rest relative to the fluid."""
    d, rho = population(case)
    pos = initial_positions(case, d) if positions is None else np.asarray(positions, dtype=float)
    if len(d) > 1 and velocities is None:
        velocities = np.zeros((len(d), 3))
    elif velocities is None:  # one particle: the single-particle case's release
        velocities = [[case.release.vx, case.release.vy, case.release.vz]]
    if len(pos) != len(d) or len(velocities) != len(d):
        raise ValueError(f"positions and velocities need one row per particle ({len(d)})")
    cases = [particle_case(case, d[i], rho[i], pos[i], velocities[i]) for i in range(len(d))]
    packed = {}
    rows = []
    for c in cases:
        key = (c.particle.diameter, c.particle.density)
        if key not in packed:
            packed[key] = pack(c)
        rows.append(packed[key][0])
    p_all = np.array(rows)
    _, o, motion = packed[next(iter(packed))]
    o = o.copy()
    law = VOIDAGE_LAWS.get(case.swarm.voidage_drag, VOIDAGE_NONE) if len(d) > 1 else VOIDAGE_NONE
    o["voidage_law"] = law
    if law == VOIDAGE_RICHARDSON_ZAKI:
        for i, c in enumerate(cases):
            p_all[i]["chi"] = richardson_zaki_chi(
                c.particle.diameter,
                c.particle.density,
                case.fluid.density,
                case.fluid.viscosity,
                GRAVITY,
                o["drag_law"],
            )
    y0 = np.array([initial_state(c) for c in cases])
    return cases, p_all, o, motion, y0


def fraction_slab(case: Case, diameters: np.ndarray) -> float:
    return case.swarm.fraction_slab or max(2.0 * case.riser.diameter, 8.0 * float(diameters.max()))


def simulate_swarm(case: Case, positions=None, velocities=None) -> SwarmResult:
    """Run the swarm of ``case`` (``swarm`` section) and return its trajectories, wall and pair
    contacts, ensemble metrics and status. ``positions`` (relative to the axis, z in [0, L)) and
    ``velocities`` (relative to the local fluid), (N, 3) each, replace the random placement at
    rest."""
    run = SwarmRun.start(case, positions, velocities)
    run.advance()
    return run.finish()


# the arrays of a run's state that ``run_swarm`` changes, in a checkpoint (``orelift.swarm.checkpoint``)
STATE_ARRAYS = (
    "p_all",
    "events",
    "pair_events",
    "n_pair",
    "counters",
    "work",
    "k",
    "terms",
    "hs",
    "st",
    "diagnostics",
    "hist",
    "clock",
    "walk",
)


@dataclass
class SwarmRun:
    """A swarm run between two macro steps: the case, its particles and every array that
    ``orelift.swarm.driver.run_swarm`` integrates (``STATE_ARRAYS``, the samples and the section's
    ``flow``). ``advance`` goes on to a pause or the end, ``finish`` makes the result."""

    case: Case
    cases: list[Case]
    diameters: np.ndarray
    p_all: np.ndarray  # the particles' records (orelift.core.params.PARAMS), one per particle
    o: np.void  # the options record, shared
    motion: np.ndarray
    y0: np.ndarray
    t_out: np.ndarray
    samples: np.ndarray  # the samples of output times base, base + 1, ... (every one, or a window)
    events: np.ndarray
    pair_events: np.ndarray
    n_pair: np.ndarray
    counters: np.ndarray
    work: np.ndarray
    k: np.ndarray
    terms: np.ndarray
    hs: np.ndarray
    st: np.ndarray
    diagnostics: np.ndarray
    hist: np.ndarray
    clock: np.ndarray  # the time reached, the next voidage update, the next walk, the pause
    walk: np.ndarray
    flow: SectionFlow
    material: np.ndarray
    slab: float
    voidage_on: bool
    mixture: bool
    macro: float
    started: bool = False  # run_swarm has set the steppers up (it resumes from then on)
    code: int = 0
    wall: float = 0.0  # integration wall time [s]
    base: int = 0  # the output time of the samples' first row
    store: Path | None = None  # where the samples and closed contact records go (``orelift.swarm.stream``)
    written: tuple[int, int] = (0, 0)  # the wall and pair contact records in the store

    @classmethod
    def start(cls, case: Case, positions=None, velocities=None, window: int | None = None) -> SwarmRun:
        """The run of ``case`` at t = 0 (``simulate_swarm``'s arguments), holding the samples of
        ``window`` output times at once (all of them if None; a streamed run's, ``run_checkpointed``,
        are written to its store as they fill) and its contact records for as long."""
        if case.flow.control != "velocity":  # released at rest in the flow the flux gives at t = 0
            d, _ = population(case)
            section = np.pi * (case.riser.diameter / 2) ** 2 * case.swarm.length
            case = flux_case(case, float(np.sum(np.pi / 6 * d**3)) / section)
        cases, p_all, o, motion, y0 = prepare_particles(case, positions, velocities)
        n = len(cases)
        diameters = np.array([c.particle.diameter for c in cases])
        sampled = case.model_copy(deep=True)
        sampled.run.__dict__.update(samples_per_period=case.swarm.samples_per_period, output_step=None)
        t_out, _ = output_times(sampled)
        rows = len(t_out) if window is None else min(window, len(t_out))
        slab = fraction_slab(case, diameters)
        voidage_on = o["voidage_law"] != VOIDAGE_NONE
        mixture = (
            n > 1
            and case.swarm.buoyancy == "mixture"
            and case.forces.gravity
            and case.flow.control == "velocity"
        )
        rho_solid = float(np.sum(p_all["rho_p"] * diameters**3) / np.sum(diameters**3))
        if voidage_on or mixture:
            eps = local_voidage(
                y0[:, 2], np.pi / 6 * diameters**3, case.riser.diameter / 2, case.swarm.length, slab
            )
            set_voidage(eps, rho_solid, voidage_on, mixture, p_all)
        macro = case.swarm.macro_step or case.period / 50.0
        pt, ct = case.particle, case.contact
        capacity = swarm_event_capacity(case, rows / len(t_out))
        return cls(
            case=case,
            cases=cases,
            diameters=diameters,
            p_all=p_all,
            o=o,
            motion=motion,
            y0=y0,
            t_out=t_out,
            samples=np.full((n, rows, N_SAMPLE), np.nan),
            events=np.empty((n, capacity), dtype=WALL_RECORD),
            pair_events=np.full((n, capacity), np.nan, dtype=PAIR_RECORD),
            n_pair=np.zeros(n, dtype=np.int64),
            counters=np.zeros((n, N_COUNTERS), dtype=np.int64),
            work=np.zeros((n, N_WORK, y0.shape[1])),  # N_STATE, or N_STATE_SPIN with spin
            k=np.zeros((n, N_STAGES, y0.shape[1])),
            terms=np.zeros((n, N_TERMS, 3)),
            hs=np.zeros((n, N_HS)),
            st=np.zeros(n, dtype=STEPPER),
            diagnostics=np.zeros(N_DIAGNOSTICS, dtype=np.int64),
            hist=np.tile(history_table(case), (n, 1, 1)),  # each particle's own history modes
            clock=np.array([0.0, macro, 0.0, np.inf]),
            walk=np.zeros((n, N_WALK)),  # the particles' random walks (forces.turbulent_dispersion)
            flow=flow_arrays(case, n, rows, rho_solid, slab),  # the two-way coupled section
            material=pair_material(
                pt.youngs_modulus,
                pt.poisson_ratio,
                ct.restitution,
                ct.tangential_restitution,
                ct.friction,
                ct.normal_force == "clipped",
            ),
            slab=slab,
            voidage_on=voidage_on,
            mixture=mixture,
            macro=macro,
        )

    @property
    def t(self) -> float:
        """The time reached [s]."""
        return float(self.clock[0])

    @property
    def done(self) -> bool:
        """Whether the run reached its end or stopped at a failure."""
        return self.code != status.OK or self.t >= self.case.duration

    @property
    def samples_done(self) -> int:
        """How many output times every particle has been sampled at, up to the time reached (a
        lone particle's pending step may have sampled past it: ``orelift.core.integrator.rewind``)."""
        reached = int(np.searchsorted(self.t_window, self.t, side="right"))
        return self.base + min(int(self.st["i_out"].min()), reached)

    @property
    def t_window(self) -> np.ndarray:
        """The output times of the samples' rows."""
        return self.t_out[self.base : self.base + self.samples.shape[1]]

    @property
    def pause_limit(self) -> float:
        """The latest pause that the samples' rows cover (a macro step ends after a pause, the
        shortest by less than a macro step; infinite where they reach the end)."""
        t = self.t_window
        return np.inf if self.base + len(t) == len(self.t_out) else float(t[-1]) - 2.0 * self.macro

    @property
    def filled(self) -> float:
        """The largest share of its room that the samples or a particle's contact records fill."""
        wall = self.st["n_ev"].max() / self.events.shape[1]
        pair = self.n_pair.max() / self.pair_events.shape[1]
        return max((self.samples_done - self.base) / self.samples.shape[1], wall, pair)

    @property
    def contacts(self) -> int:
        """The wall and pair contact records so far (held, and in the store)."""
        return int(self.st["n_ev"].sum() + self.n_pair.sum()) + sum(self.written)

    def shift(self, rows: int) -> None:
        """Drop the first ``rows`` samples (in the store now), and the coupled section's series
        rows with them: the rows after them move to the front."""
        if rows <= 0:
            return
        self.samples[:] = np.roll(self.samples, -rows, axis=1)
        self.samples[:, -rows:] = np.nan
        self.st["i_out"] -= rows
        if self.case.flow.control != "velocity":
            series, sums = self.flow.series, self.flow.sums
            series[:] = np.roll(series, -rows, axis=0)
            series[-rows:] = np.nan
            sums[U_ROW] -= rows
        self.base += rows

    def swarm(self, t_out: np.ndarray) -> Swarm:
        """The particles' arrays as ``run_swarm`` takes them, sampled at ``t_out``."""
        return Swarm(
            radii=self.diameters / 2,
            p_all=self.p_all,
            work=self.work,
            k=self.k,
            terms=self.terms,
            hs=self.hs,
            hist=self.hist,
            st=self.st,
            counters=self.counters,
            events=self.events,
            samples=self.samples,
            pair_events=self.pair_events,
            n_pair_events=self.n_pair,
            open_from=np.zeros(len(self.cases), dtype=np.int64),
            o=np.array([self.o]),  # the options record, held once (a record array: see state.Swarm)
            motion=self.motion,
            t_out=t_out,
            material=self.material,
            length=self.case.swarm.length,
        )

    def settings(self) -> Settings:
        """How ``run_swarm`` steps this run, and its section."""
        return Settings(
            t_end=self.case.duration,
            macro_step=self.macro,
            skin_fraction=self.case.swarm.skin,
            max_group=self.case.swarm.max_group,
            lanes=numba.get_num_threads(),
            pipe_radius=self.case.riser.diameter / 2,
            slab=self.slab,
            voidage_on=self.voidage_on,
            mixture_buoyancy=self.mixture,
        )

    def advance(self, t_pause: float = np.inf) -> None:
        """Integrate on to the end of the first macro step that reaches ``t_pause`` (or to the end,
        or a failure, or the last pause that the samples' rows cover): the macro steps are those of
        the run without pauses."""
        self.clock[3] = min(t_pause, self.pause_limit)
        window = self.t_window
        w0 = time.perf_counter()
        while True:
            code, _ = run_swarm(
                self.y0,
                self.swarm(window),
                self.settings(),
                self.clock,
                self.diagnostics,
                self.walk,
                self.flow,
                self.started,
            )
            self.started = True
            if code != status.EVENT_OVERFLOW:
                break
            # a macro step filled a particle's contact records: it was put back, the records get room
            self.events, self.pair_events = doubled(self.events, 0.0), doubled(self.pair_events, np.nan)
        self.code = int(code)
        self.wall += time.perf_counter() - w0
        if self.pause_limit < np.inf and self.st["i_out"].max() >= len(window):
            raise RuntimeError(f"the swarm's samples overran their {len(window)} rows at t = {self.t}")

    def finish(self) -> SwarmResult:
        """The result of the run as far as it went (a streamed run's in its store,
        ``orelift.swarm.stream.finish_store``)."""
        if self.store is not None:
            return stream.finish_store(self)
        done = self.samples_done
        ds = build_swarm_dataset(self.case, self.cases, self.t_out[:done], self.samples[:, :done])
        n = len(self.cases)
        walls = [self.events[i, : self.st[i]["n_ev"]] for i in range(n)]
        pairs = np.concatenate([self.pair_events[i, : self.n_pair[i]] for i in range(n)])
        return finish_swarm(
            self.case,
            self.cases,
            self.code,
            self.t,
            ds,
            walls,
            pairs,
            self.counters,
            self.diagnostics,
            self.wall,
            self.flow,
            self.flow.series[:done],
        )


def swarm_event_capacity(case: Case, share: float = 1.0) -> int:
    """Wall and pair contact records kept per particle at first for ``share`` of the run (a run
    doubles them as it needs)."""
    return int(10 * share * case.duration / case.period) + 20


def doubled(records: np.ndarray, fill: float) -> np.ndarray:
    """``records`` (particle, record) with room for twice the records per particle."""
    out = np.full((records.shape[0], 2 * records.shape[1]), fill, dtype=records.dtype)
    out[:, : records.shape[1]] = records
    return out
