"""The result of a swarm run: trajectories on (particle, time) in the manner of the CF
trajectory conventions, every wall and pair contact, ensemble metrics over the averaging window,
and a Zarr store holding them all (docs/model.md §7.2).
"""

from __future__ import annotations

import json
import math
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from orelift import __version__
from orelift.analysis.metrics import METRIC_NAMES, Series, compute_metrics
from orelift.analysis.wear import swarm_wall_wear
from orelift.config import Case, to_toml
from orelift.core import status
from orelift.core.integrator import C_CONTACT_STEPS, C_RHS, C_STEPS
from orelift.core.params import N_SAMPLE, S_SPIN, riser_motion
from orelift.result import events_table, json_ready, motion_provenance, replace_folder
from orelift.simulate import merge_contact_states
from orelift.swarm import section as sec
from orelift.swarm.driver import (
    D_GROUP_STEPS,
    D_GROUPED_PARTICLES,
    D_GROUPS,
    D_LARGEST_GROUP,
    D_MACRO_STEPS,
    D_MISSED_CONTACTS,
    D_REDONE_CONTACTS,
)

PAIR_COLUMNS: dict[str, tuple[str | tuple[str, int], str, str]] = {
    # name: (field of the pair record, or (field, component), units, description)
    "t_start": ("t_start", "s", "contact start (where the surface gap changed sign)"),
    "t_end": ("t_end", "s", "contact end (NaN while still in contact)"),
    "particle_i": ("particle_i", "1", "the lower-numbered particle"),
    "particle_j": ("particle_j", "1", "its partner"),
    "impact_normal_speed": ("vn_in", "m/s", "normal approach speed of the pair"),
    "impact_tangential_speed": ("vt_in", "m/s", "tangential speed of the pair at impact"),
    "rebound_normal_speed": ("vn_out", "m/s", "normal separation speed at contact end"),
    "rebound_tangential_speed": ("vt_out", "m/s", "tangential speed at contact end"),
    "max_overlap": ("max_overlap", "m", "largest overlap at step ends"),
    "hertz_time": ("t_hertz", "s", "elastic Hertz contact time of the pair at the impact speed"),
    "steps": ("steps", "1", "integration steps taken in contact"),
    "max_step": ("h_max", "s", "largest integration step taken in the impact"),
    "impulse_x": (("impulse", 0), "N s", "impulse of the contact force on the first particle, x"),
    "impulse_y": (("impulse", 1), "N s", "impulse of the contact force on the first particle, y"),
    "impulse_z": (("impulse", 2), "N s", "impulse of the contact force on the first particle, z"),
    "elevation": ("elevation", "m", "elevation of the contact point"),
    "axis_distance": ("axis_distance", "m", "distance of the contact point from the riser axis"),
}
RADIAL_BINS = 10  # annuli of the radial concentration profile
BLOCK = 16  # particles read at a time from a finished run's trajectories (their whole length)
SAMPLED = ("x", "y", "z", "vx", "vy", "vz")  # the samples' first six columns
SPIN = ("wx", "wy", "wz")  # the samples' columns from S_SPIN, with forces.rotation
PERCENTILES = (5, 95)


def _column(rows: np.ndarray, at: str | tuple[str, int]) -> np.ndarray:
    """A field of a table of records, or one component of a vector field."""
    if isinstance(at, str):
        return rows[at]
    name, component = at
    return rows[name][:, component]


def pair_table(rows: np.ndarray) -> pd.DataFrame:
    """The pair contacts of ``rows`` (records, in the order of the particles that hold them)
    sorted by their start (ties in that order)."""
    rows = rows[np.argsort(rows["t_start"], kind="stable")]
    cols = {name: _column(rows, at) for name, (at, _, _) in PAIR_COLUMNS.items()}
    for name in ("particle_i", "particle_j", "steps"):
        cols[name] = cols[name].astype(np.int64)
    cols["duration"] = cols["t_end"] - cols["t_start"]
    return pd.DataFrame(cols)


def wall_table(cases: list[Case], records: list[np.ndarray]) -> pd.DataFrame:
    """Every particle's wall contacts (``orelift.result.events_table``; ``records[i]``: particle
    i's), with its number."""
    frames = []
    for i, (c, rows) in enumerate(zip(cases, records)):
        if len(rows):
            table = events_table(c, rows)
            table.insert(0, "particle", i)
            frames.append(table)
    return (
        pd.concat(frames, ignore_index=True)
        if frames
        else events_table(cases[0], records[0][:0]).assign(particle=0)
    )


def spread(values) -> dict:
    """Mean and the 5th and 95th percentiles (NaN when empty)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if not len(v):
        return {"mean": math.nan, "p5": math.nan, "p95": math.nan}
    lo, hi = np.percentile(v, PERCENTILES)
    return {"mean": float(v.mean()), "p5": float(lo), "p95": float(hi)}


def radial_profile(case: Case, held: np.ndarray, window_samples: int) -> pd.DataFrame:
    """Time-averaged solids fraction in annuli of the pipe (each particle's volume counted in the
    annulus of its centre at each of the window's ``window_samples`` samples: ``held``, from
    ``particle_pass``)."""
    radius = case.riser.diameter / 2
    edges = np.linspace(0.0, radius, RADIAL_BINS + 1)
    shell = np.pi * (edges[1:] ** 2 - edges[:-1] ** 2) * case.swarm.length
    return pd.DataFrame(
        {
            "r_inner": edges[:-1],
            "r_outer": edges[1:],
            "r_over_R": 0.5 * (edges[:-1] + edges[1:]) / radius,
            "solids_fraction": held / max(window_samples, 1) / shell,
        }
    )


def particle_metrics(case: Case, t: np.ndarray, state: np.ndarray, events: np.ndarray) -> dict:
    """The metrics (30)-(34) of one particle, from its sampled positions and velocities ``state``
    (time, 6) and the states at its contacts (its wall contact records ``events``)."""
    samples = np.zeros((len(t), N_SAMPLE))
    samples[:, :6] = state
    ti, yi = merge_contact_states(t, samples, events)
    riser = np.column_stack(riser_motion(case, ti, yi[:, 2]))
    series = Series(
        t=ti, x_rel=yi[:, 0] - riser[:, 0], vx_rel=yi[:, 3] - riser[:, 2], vx=yi[:, 3], vz=yi[:, 5]
    )
    m, drift = compute_metrics(
        series,
        events["t_start"],
        case.duration,
        case.period,
        case.averaging_periods,
        case.phase0,
        case.riser.diameter,
        case.riser.axial_velocity,
    )
    return {k: m[k] for k in METRIC_NAMES} | {"settle_drift": drift}


def particle_blocks(ds: xr.Dataset, names: tuple[str, ...]):
    """(first particle, {name: (particles, time) array}) for BLOCK particles at a time: what a
    finished run reads of its trajectories, in memory or from its store (C-ordered either way,
    so that the sums over them are the same bit for bit)."""
    for a in range(0, ds.sizes["particle"], BLOCK):
        block = ds.isel(particle=slice(a, a + BLOCK))
        yield a, {name: np.ascontiguousarray(block[name].to_numpy()) for name in names}  # one layout


@dataclass
class ParticlePass:
    """What the ensemble metrics need of every trajectory, gathered in one pass over the
    particles (``particle_pass``)."""

    z_edges: np.ndarray  # (particle, averaging periods + 1): the elevation at the periods' edges
    annuli: np.ndarray  # the particles' volumes summed over the window's samples, per annulus
    window_samples: int
    per_particle: pd.DataFrame | None  # the metrics (30)-(34) of each particle (with the flow)


def window_edges(case: Case) -> np.ndarray:
    """The times that bound the averaging window's periods."""
    return case.window_start + case.period * np.arange(case.averaging_periods + 1)


def particle_pass(case: Case, ds: xr.Dataset, walls: list[np.ndarray]) -> ParticlePass:
    t = ds["time"].to_numpy()
    edges = window_edges(case)
    bins = np.linspace(0.0, case.riser.diameter / 2, RADIAL_BINS + 1)
    window = t >= case.window_start
    volumes = np.pi / 6 * ds["diameter"].to_numpy() ** 3
    lifted = case.riser.axial_velocity > 0  # the metrics (30)-(34) need the flow
    z_edges = np.empty((ds.sizes["particle"], len(edges)))
    annuli = np.zeros(RADIAL_BINS)
    rows = []
    for a, v in particle_blocks(ds, SAMPLED + ("x_rel", "y_rel")):
        r = np.hypot(v["x_rel"], v["y_rel"])[:, window]
        for b in range(len(r)):
            z_edges[a + b] = np.interp(edges, t, v["z"][b])
            counts, _ = np.histogram(r[b], bins=bins)
            annuli += counts * volumes[a + b]
            if lifted:
                state = np.column_stack([v[name][b] for name in SAMPLED])
                rows.append(particle_metrics(case, t, state, walls[a + b]))
    return ParticlePass(z_edges, annuli, int(window.sum()), pd.DataFrame(rows) if lifted else None)


@dataclass
class SwarmResult:
    """Everything a swarm run produced. ``status`` is a name from ``orelift.core.status``."""

    case: Case
    status: str
    t_final: float
    dataset: xr.Dataset
    wall_contacts: pd.DataFrame
    pair_contacts: pd.DataFrame
    metrics: dict | None
    per_particle: pd.DataFrame | None
    profile: pd.DataFrame | None
    wear: dict | None = None  # load and wear on the wall over the window (``orelift.analysis.wear``)
    timing: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def explanation(self) -> str:
        return status.EXPLANATIONS[self.status]

    def summary(self) -> dict:
        return {
            "status": self.status,
            "explanation": self.explanation,
            "particles": int(self.dataset.sizes["particle"]),
            "metrics": json_ready(self.metrics) if self.metrics else None,
            "t_final": self.t_final,
            "wear": json_ready(self.wear) if self.wear else None,
            "config": self.case.model_dump(mode="json"),
            **motion_provenance(self.case),
            "timing": self.timing,
            "warnings": self.warnings,
            "orelift_version": __version__,
        }

    def save(self, path: str | Path) -> None:
        """A Zarr store: the trajectories at its root, the wall and pair contacts and the radial
        profile as groups, the summary as JSON in the root's attributes; written to a temporary
        folder beside it and put in place of an earlier one (``orelift.result.replace_folder``: nothing
        half-written is left)."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
        try:
            ds = self.dataset.copy()
            ds.attrs["summary_json"] = json.dumps(self.summary())
            ds.to_zarr(tmp, mode="w", consolidated=False)
            for name, table in (
                ("wall_contacts", self.wall_contacts),
                ("pair_contacts", self.pair_contacts),
                ("radial_profile", self.profile),
            ):
                if table is not None:
                    xr.Dataset.from_dataframe(
                        table.reset_index(drop=True).rename_axis(name[:-1] if name.endswith("s") else "bin")
                    ).to_zarr(tmp, group=name, mode="a", consolidated=False)
            replace_folder(tmp, path)
        except BaseException:
            shutil.rmtree(tmp, ignore_errors=True)
            raise


def open_swarm(path: str | Path) -> tuple[xr.Dataset, dict]:
    """The trajectories of a saved swarm and its summary."""
    ds = xr.open_zarr(path, consolidated=False)
    return ds, json.loads(ds.attrs["summary_json"])


def build_swarm_dataset(case: Case, cases: list[Case], t: np.ndarray, samples: np.ndarray) -> xr.Dataset:
    riser = np.column_stack(riser_motion(case, t, np.zeros_like(t)))
    xs = samples[:, :, 0] - riser[None, :, 0]
    ys = samples[:, :, 1] - riser[None, :, 1]
    n = len(cases)
    ds = xr.Dataset(
        {
            "x": (("particle", "time"), samples[:, :, 0], {"units": "m", "long_name": "particle centre x"}),
            "y": (("particle", "time"), samples[:, :, 1], {"units": "m", "long_name": "particle centre y"}),
            "z": (
                ("particle", "time"),
                samples[:, :, 2],
                {"units": "m", "long_name": "particle elevation (not wrapped into the periodic section)"},
            ),
            "vx": (("particle", "time"), samples[:, :, 3], {"units": "m/s"}),
            "vy": (("particle", "time"), samples[:, :, 4], {"units": "m/s"}),
            "vz": (("particle", "time"), samples[:, :, 5], {"units": "m/s"}),
            "x_rel": (("particle", "time"), xs, {"units": "m", "long_name": "x - x_c (riser frame)"}),
            "y_rel": (("particle", "time"), ys, {"units": "m", "long_name": "y - y_c (riser frame)"}),
            "diameter": ("particle", np.array([c.particle.diameter for c in cases]), {"units": "m"}),
            "density": ("particle", np.array([c.particle.density for c in cases]), {"units": "kg/m3"}),
            "riser_x": ("time", riser[:, 0], {"units": "m", "long_name": "axis x_c"}),
            "riser_y": ("time", riser[:, 1], {"units": "m", "long_name": "axis y_c"}),
        },
        coords={
            "particle": (
                "particle",
                np.arange(n),
                {"cf_role": "trajectory_id", "long_name": "particle number"},
            ),
            "time": ("time", t, {"units": "s", "standard_name": "time"}),
        },
    )
    if case.forces.rotation:
        for c, name in enumerate(SPIN):
            ds[name] = (
                ("particle", "time"),
                samples[:, :, S_SPIN + c],
                {"units": "rad/s", "long_name": f"particle angular velocity {name[1]}"},
            )
    ds.attrs.update(
        {
            "title": "orelift swarm in a periodic riser section",
            "featureType": "trajectory",
            "Conventions": "CF-1.10",
            "orelift_version": __version__,
            "config_toml": to_toml(case),
            "section_length_m": case.swarm.length,
            **motion_provenance(case),
        }
    )
    return ds


def ensemble_metrics(
    case: Case, ds: xr.Dataset, walls: pd.DataFrame, pairs: pd.DataFrame, gathered: ParticlePass
) -> dict:
    """Over the averaging window: the mean solids velocity (transport velocity: the particles'
    mean rise, z unwrapped, between the window's edges over the time, exact where the edges are
    sample times, where a mean of the sampled velocities would miss the impacts' jumps) and its
    ratio to U, per period too; the solids flux; the per-particle metrics as distributions; wall
    and pair collisions per particle per period; the impact speeds. In still fluid (U = 0) the
    settling velocity is also given in the frame of zero net volume flux (eps times the slip)."""
    n = ds.sizes["particle"]
    t0, periods = case.window_start, case.averaging_periods
    U = case.riser.axial_velocity
    volumes = np.pi / 6 * ds["diameter"].to_numpy() ** 3
    fraction = float(volumes.sum() / (np.pi * (case.riser.diameter / 2) ** 2 * case.swarm.length))
    rho_s = float((volumes * ds["density"].to_numpy()).sum() / volumes.sum())
    edges, z = window_edges(case), gathered.z_edges
    v_s = float(np.mean(z[:, -1] - z[:, 0]) / (edges[-1] - edges[0]))
    per_period = [float(np.mean(z[:, k + 1] - z[:, k]) / (edges[k + 1] - edges[k])) for k in range(periods)]
    wall_w = walls[walls["t_start"] >= t0]
    pair_w = pairs[pairs["t_start"] >= t0]
    out = {
        "particles": n,
        "solids_fraction": fraction,
        "transport_velocity": v_s,
        "transport_velocity_over_U": v_s / U if U > 0 else math.nan,
        "transport_velocity_per_period": per_period,
        "solids_flux": fraction * rho_s * v_s,
        "wall_collisions_per_particle_per_period": len(wall_w) / n / periods,
        "pair_collisions_per_particle_per_period": 2 * len(pair_w) / n / periods,
        "wall_impact_speed": spread(wall_w["impact_normal_speed"]),
        "pair_impact_speed": spread(pair_w["impact_normal_speed"]),
    }
    if U == 0:
        out["settling_velocity_zero_flux_frame"] = -(1.0 - fraction) * v_s
    if gathered.per_particle is not None:
        out["per_particle"] = {k: spread(gathered.per_particle[k]) for k in METRIC_NAMES}
    return out


def swarm_wear(case: Case, ds: xr.Dataset, walls: pd.DataFrame, metrics: dict) -> dict:
    """The wall's load and wear from the swarm's wall contacts over the window
    (``orelift.analysis.wear.swarm_wall_wear``), at the solids flow the swarm carries."""
    window = walls[walls["t_start"] >= case.window_start]
    particle = window["particle"].to_numpy()
    d = ds["diameter"].to_numpy()[particle]
    masses = ds["density"].to_numpy()[particle] * np.pi / 6 * d**3
    wear = swarm_wall_wear(case, window, masses, d)
    wear["solids_flow_t_per_h"] = metrics["solids_flux"] * np.pi * (case.riser.diameter / 2) ** 2 * 3.6
    return wear


SECTION_SERIES = (  # the coupled section's rows at the samples: (name, column, units, long name)
    ("section_pressure_gradient", sec.SE_G, "Pa/m", "-dp/dz, mean over the section"),
    ("section_friction_gradient", sec.SE_FRICTION, "Pa/m", "the fluid's wall friction 4 tau_w / D"),
    ("section_fluid_velocity", sec.SE_FLUID_VELOCITY, "m/s", "the fluid's mean interstitial velocity"),
)


def add_section_series(case: Case, ds: xr.Dataset, series: np.ndarray | None) -> None:
    """The two-way coupled section's values at the output times (``orelift.swarm.section``): the
    prescribed flux, the pressure gradient, its friction part and the fluid's mean velocity held
    there (``series``, or None where ``ds`` has them: a streamed store), and the solids'
    volume-weighted mean axial velocity."""
    if series is not None:
        for name, col, units, long_name in SECTION_SERIES:
            ds[name] = ("time", series[:, col], {"units": units, "long_name": long_name})
    volumes = ds["diameter"].to_numpy() ** 3
    t = ds["time"].to_numpy()
    table = case.flow.table()
    ds["section_flux"] = (
        "time",
        np.interp(t, table[0], table[1]),
        {"units": "m/s", "long_name": f"prescribed {case.flow.control}"},
    )
    solids = np.zeros(len(t))
    for a, v in particle_blocks(ds, ("vz",)):
        solids += volumes[a : a + len(v["vz"])] @ v["vz"]
    ds["section_solids_velocity"] = (
        "time",
        solids / volumes.sum(),
        {"units": "m/s", "long_name": "the solids' volume-weighted mean axial velocity"},
    )


def finish_swarm(
    case: Case,
    cases: list[Case],
    code: int,
    t_final: float,
    ds: xr.Dataset,
    wall_records: list[np.ndarray],
    pair_records: np.ndarray,
    counters: np.ndarray,
    diagnostics: np.ndarray,
    wall: float,
    flow: sec.SectionFlow,
    series: np.ndarray | None = None,
) -> SwarmResult:
    """The result of a run from its trajectories ``ds`` (in memory, or read lazily from its
    store), ``wall_records[i]`` (particle i's wall contact records), ``pair_records`` (the pair
    contact records in the order of the particles that hold them), the coupled section's
    ``series`` at the samples (None where ``ds`` has them) and the integration's counters."""
    coupled = case.flow.control != "velocity"
    if coupled:
        add_section_series(case, ds, series)
    ds["steps"] = (
        "particle",
        counters[:, C_STEPS],
        {"long_name": "accepted steps (own stepper and in groups)"},
    )
    walls = wall_table(cases, wall_records)
    pairs = pair_table(pair_records)
    name = status.NAMES[code]
    metrics = per_particle = profile = wear = None
    if code == status.OK:
        gathered = particle_pass(case, ds, wall_records)
        per_particle = gathered.per_particle
        metrics = ensemble_metrics(case, ds, walls, pairs, gathered)
        wear = swarm_wear(case, ds, walls, metrics) if per_particle is not None else None
        profile = radial_profile(case, gathered.annuli, gathered.window_samples)
        if coupled:
            rho_solid = float(np.average(ds["density"], weights=ds["diameter"] ** 3))
            metrics["section"] = sec.section_report(
                case, flow, metrics["solids_fraction"], rho_solid, profile
            )
    timing = {
        "backend": "compiled-swarm",
        "integrate_s": wall,
        "particle_steps": int(counters[:, C_STEPS].sum()),
        "rhs_evaluations": int(counters[:, C_RHS].sum()),
        # particle-steps inside a wall contact, and inside a pair contact for both partners
        "contact_steps": int(counters[:, C_CONTACT_STEPS].sum()) + 2 * int(pairs["steps"].sum()),
        "wall_contacts": len(walls),
        "pair_contacts": len(pairs),
        "macro_steps": int(diagnostics[D_MACRO_STEPS]),
        "groups": int(diagnostics[D_GROUPS]),
        "grouped_particle_macro_steps": int(diagnostics[D_GROUPED_PARTICLES]),
        "particle_steps_in_groups": int(diagnostics[D_GROUP_STEPS]),
        "largest_group": int(diagnostics[D_LARGEST_GROUP]),
        "missed_contacts": int(diagnostics[D_MISSED_CONTACTS]),
        "redone_contacts": int(diagnostics[D_REDONE_CONTACTS]),
    }
    warnings = []
    if diagnostics[D_MISSED_CONTACTS]:
        warnings.append(
            f"{int(diagnostics[D_MISSED_CONTACTS])} pair overlaps were found at a macro step's start "
            "without a contact record (their onset was not resolved; each was resolved from there on): "
            "lower swarm.macro_step"
        )
    return SwarmResult(
        case=case,
        status=name,
        t_final=t_final,
        dataset=ds,
        wall_contacts=walls,
        pair_contacts=pairs,
        metrics=metrics,
        per_particle=per_particle,
        profile=profile,
        wear=wear,
        timing=timing,
        warnings=warnings,
    )
