"""The result of one run: an xarray Dataset of time series and contact events, metrics, status."""

from __future__ import annotations

import functools
import json
import math
import os
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from orelift import __version__
from orelift.analysis.regime import Regime
from orelift.config import Case, to_toml
from orelift.core.contact_record import SUSTAINED_CONTACT
from orelift.core.params import S_SPIN, TERMS, riser_motion
from orelift.core.rhs import force_history
from orelift.core.status import EXPLANATIONS
from orelift.physics.rotation import SPHERE_INERTIA

EVENT_COLUMNS = {
    # name: (field of the wall record, units, description)
    "t_start": ("t_start", "s", "contact start"),
    "t_end": ("t_end", "s", "contact end (NaN while still in contact)"),
    "impact_normal_speed": ("vn_in", "m/s", "normal approach speed relative to the wall"),
    "impact_tangential_speed": ("vt_in", "m/s", "tangential speed relative to the wall at impact"),
    "rebound_normal_speed": ("vn_out", "m/s", "normal separation speed at contact end"),
    "rebound_tangential_speed": ("vt_out", "m/s", "tangential speed at contact end"),
    "max_overlap": ("max_overlap", "m", "largest overlap delta_n (eq. 20) at step ends"),
    "hertz_time": ("t_hertz", "s", "elastic Hertz contact time at the impact speed"),
    "steps": ("steps", "1", "integration steps taken in contact"),
    "max_step": (
        "h_max",
        "s",
        f"largest integration step taken in the impact (its first {SUSTAINED_CONTACT:g} t_c)",
    ),
    "restitution": ("restitution", "1", "restitution the dashpot was set for at this impact"),
}
# a contact step above t_c / 30 is reported (as LIGGGHTS' fix check/timestep/gran does above its
# fraction of the Hertz time): the coarsest at which both impact steps pass every contact check
STEP_GUARD = 30
WALL_LOAD_COLUMNS = {
    # name: (units, description), derived per contact by ``wall_load``
    "theta": (
        "degree",
        "where on the circumference: angle of the contact point from +x in the riser's frame",
    ),
    "elevation": ("m", "height of the particle centre at contact start"),
    "impact_angle": ("degree", "angle of the impact velocity to the wall surface (90: head-on)"),
    "normal_impulse": ("N s", "impulse of the contact force along the wall normal"),
    "tangential_impulse": ("N s", "impulse of the contact force along the wall"),
    "impact_normal_energy": (
        "J",
        "kinetic energy of the normal approach, m_p v_n^2 / 2, relative to the wall",
    ),
    "impact_tangential_energy": ("J", "kinetic energy of the tangential motion at impact, m_p v_t^2 / 2"),
    "energy_dissipated": (
        "J",
        "kinetic energy relative to the wall lost across the contact (m_p; with "
        "rotation the spin's energy I omega^2 / 2 too)",
    ),
    "impact_spin": ("rad/s", "particle spin |omega| at contact start (NaN without forces.rotation)"),
    "rebound_spin": ("rad/s", "particle spin |omega| at contact end (NaN without forces.rotation)"),
}


def wall_load(case: Case, events: np.ndarray) -> dict[str, np.ndarray]:
    """Per contact: where it hits, at what angle, the contact impulse split along the wall normal
    (outward, from the axis through the contact point; -z on the plane wall) and the wall, and the
    particle's kinetic energy relative to the wall (particle mass: the added mass is the fluid's)."""
    x, y, z = (events["y_start"][:, i] for i in range(3))
    if case.domain == "plane_wall":
        nx, ny, nz = np.zeros_like(x), np.zeros_like(x), -np.ones_like(x)
        theta = np.full_like(x, np.nan)
    else:
        xc, yc, *_ = riser_motion(case, events["t_start"], z)
        dx, dy = x - xc, y - yc
        r = np.hypot(dx, dy)
        nx, ny, nz = dx / r, dy / r, np.zeros_like(x)
        theta = np.degrees(np.arctan2(dy, dx))
    jx, jy, jz = (events["impulse"][:, i] for i in range(3))
    jn = -(jx * nx + jy * ny + jz * nz)  # the wall pushes the particle inwards
    jt = np.sqrt(np.maximum(jx * jx + jy * jy + jz * jz - jn * jn, 0.0))
    m = case.particle.density * math.pi * case.particle.diameter**3 / 6
    vn_in, vt_in = events["vn_in"], events["vt_in"]
    vn_out, vt_out = events["vn_out"], events["vt_out"]
    spin_in = np.linalg.norm(events["w_start"], axis=1)
    spin_out = np.linalg.norm(events["w_end"], axis=1)
    spin_lost = 0.5 * SPHERE_INERTIA * m * case.particle.diameter**2 * (spin_in**2 - spin_out**2)
    return {
        "theta": theta,
        "elevation": z,
        "impact_angle": np.degrees(np.arctan2(vn_in, vt_in)),
        "normal_impulse": jn,
        "tangential_impulse": jt,
        "impact_normal_energy": 0.5 * m * vn_in**2,
        "impact_tangential_energy": 0.5 * m * vt_in**2,
        "energy_dissipated": 0.5 * m * (vn_in**2 + vt_in**2 - vn_out**2 - vt_out**2)
        + (spin_lost if case.forces.rotation else 0.0),
        "impact_spin": spin_in,
        "rebound_spin": spin_out,
    }


def event_columns(case: Case, events: np.ndarray) -> dict[str, np.ndarray]:
    """The columns of ``events_table``: one value per wall contact, with its phase in the riser
    period, its duration and its load on the wall (``wall_load``)."""
    cols = {name: events[at] for name, (at, _, _) in EVENT_COLUMNS.items()}
    cols["phase"] = np.mod(case.frequency * cols["t_start"] + case.phase0 / (2 * math.pi), 1.0)
    cols["duration"] = cols["t_end"] - cols["t_start"]
    cols["steps"] = cols["steps"].astype(int)
    cols["step_ok"] = cols["max_step"] <= cols["hertz_time"] / STEP_GUARD
    cols.update(wall_load(case, events))
    return cols


def events_table(case: Case, events: np.ndarray) -> pd.DataFrame:
    """One row per wall contact (``event_columns``)."""
    return pd.DataFrame(event_columns(case, events), copy=False)  # built whole: a column added costs ~0.2 ms


def step_warnings(events) -> list[str]:
    """One warning per run whose contact steps exceeded t_c/STEP_GUARD (under-resolved contacts);
    ``events``: the contacts' columns (a table or ``event_columns``)."""
    ok = np.asarray(events["step_ok"])
    if ok.all():
        return []
    worst = (np.asarray(events["max_step"]) / np.asarray(events["hertz_time"]))[~ok].max()
    return [
        f"{np.count_nonzero(~ok)} of {len(ok)} contacts were stepped coarser than t_c/{STEP_GUARD} "
        f"(largest step {worst:.3g} t_c): reduce solver.paper_contact_step or raise solver.contact_steps"
    ]


@dataclass
class Samples:
    """A run's sampled states (with the states at its contact starts and ends), the axis motion
    there (x_c, y_c, u_cx, u_cy, a_cx, a_cy), its raw contact records and its packed parameters:
    what ``build_dataset`` needs, kept until ``Result.dataset`` is first read."""

    t: np.ndarray
    states: np.ndarray
    riser: np.ndarray
    events: np.ndarray
    p: np.void  # the particle record (orelift.core.params.PARAMS)
    o: np.void  # the options record (orelift.core.params.OPTIONS)
    motion: np.ndarray


def contact_dashpot(t, events):
    """Per sample, the dashpot constant of the contact it lies in (NaN outside contacts)."""
    dashpot = np.full(len(t), np.nan)
    for ev in events:
        end = ev["t_end"] if np.isfinite(ev["t_end"]) else np.inf
        dashpot[(t > ev["t_start"]) & (t < end)] = ev["dashpot"]
    return dashpot


def build_dataset(case: Case, s: Samples, table: pd.DataFrame) -> xr.Dataset:
    """CF-style Dataset: time series on ``time`` with the force terms at every sample, contact
    events (``table``, ``events_table``) on ``contact``; built in one go from a dict of variables
    (adding them one by one aligns and merges each: 1 ms a variable)."""
    t, states, riser = s.t, s.states, s.riser
    dashpot = contact_dashpot(t, s.events)
    forces = force_history(t, states, dashpot, s.p, s.o, s.motion)
    data = {
        "particle_position": (("time", "component"), states[:, :3], {"units": "m"}),
        "particle_velocity": (("time", "component"), states[:, 3:6], {"units": "m/s"}),
        "riser_position": ("time", riser[:, 0], {"units": "m", "long_name": "axis x_c"}),
        "riser_velocity": ("time", riser[:, 2], {"units": "m/s", "long_name": "axis u_cx"}),
        "riser_position_y": ("time", riser[:, 1], {"units": "m", "long_name": "axis y_c"}),
        "riser_velocity_y": ("time", riser[:, 3], {"units": "m/s", "long_name": "axis u_cy"}),
        "relative_displacement": (
            "time",
            states[:, 0] - riser[:, 0],
            {"units": "m", "long_name": "x_p - x_c"},
        ),
        "relative_lateral_velocity": (
            "time",
            states[:, 3] - riser[:, 2],
            {"units": "m/s", "long_name": "v_px - u_cx"},
        ),
        "axis_distance": (
            "time",
            np.hypot(states[:, 0] - riser[:, 0], states[:, 1] - riser[:, 1]),
            {"units": "m", "long_name": "distance of the particle centre from the riser axis"},
        ),
        "force": (("time", "term", "component"), forces, {"units": "N"}),
    }
    if case.forces.rotation:
        data["particle_angular_velocity"] = (
            ("time", "component"),
            states[:, S_SPIN : S_SPIN + 3],
            {"units": "rad/s"},
        )
    data["in_contact"] = ("time", np.isfinite(dashpot).astype(np.int8), {"long_name": "wall contact flag"})
    columns = {name: (units, desc) for name, (_, units, desc) in EVENT_COLUMNS.items()}
    columns["phase"] = ("1", "phase in the riser period")
    columns.update(WALL_LOAD_COLUMNS)
    for name, (units, desc) in columns.items():
        data[f"contact_{name}"] = ("contact", table[name].to_numpy(), {"units": units, "long_name": desc})
    attrs = {
        "title": "orelift single-particle riser simulation",
        "orelift_version": __version__,
        "config_toml": to_toml(case),
        "Conventions": "CF-1.10",
        **motion_provenance(case),
    }
    coords = {
        "time": ("time", t, {"units": "s", "standard_name": "time"}),
        "component": ["x", "y", "z"],
        "term": list(TERMS),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def motion_provenance(case: Case) -> dict:
    """The metric period, where it comes from, and the digest of a motion table (stored with the
    results so that a run names the data it was driven by)."""
    out = {"metric_period_s": case.period, "metric_period_source": case.period_source}
    if case.riser.motion.from_data:
        out["motion_table_sha256"] = case.riser.motion.record().digest
    return out


@dataclass
class Result:
    """Everything one run produced. ``status`` is a name from ``orelift.core.status``."""

    case: Case
    status: str
    t_final: float
    event_columns: dict = field(repr=False)  # behind ``events``
    metrics: dict | None
    settle_drift: float
    transient_periods: int | None
    timing: dict = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    failure: dict | None = None  # where a numerical failure stopped the run
    section: np.ndarray | None = (
        None  # Poincaré section: rows (t, x - x_c, y - y_c, z, v_x - u_cx, v_y - u_cy, v_z)
    )
    regime: Regime | None = None  # the settled motion over the window (riser runs that finished)
    wear: dict | None = None  # load and wear on the wall over the window (``orelift.analysis.wear``)
    settling_velocity: float | None = None  # still fluid (U = 0): fall per second over the window [m/s]
    samples: Samples | None = field(default=None, repr=False)  # behind ``dataset`` (None: metrics only)

    @functools.cached_property
    def events(self) -> pd.DataFrame:
        """One row per wall contact (``events_table``), built on first access."""
        return pd.DataFrame(self.event_columns, copy=False)

    @functools.cached_property
    def dataset(self) -> xr.Dataset | None:
        """The time series and contact events (``build_dataset``), built on first access: a
        caller that needs only the metrics does not pay for it. None when only the metrics were
        kept (``simulate_many(keep="metrics")``)."""
        return None if self.samples is None else build_dataset(self.case, self.samples, self.events)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    @property
    def series(self) -> xr.Dataset:
        """``dataset``, for a result that kept its time series (every ``simulate`` result)."""
        if self.dataset is None:
            raise ValueError(
                "this result kept only its metrics (simulate_many(keep='metrics')): no time series"
            )
        return self.dataset

    @property
    def explanation(self) -> str:
        return EXPLANATIONS[self.status]

    def summary(self) -> dict:
        """JSON-ready summary: status, metrics, config, timing."""
        return {
            "status": self.status,
            "explanation": self.explanation,
            "metrics": json_ready(self.metrics) if self.metrics else self.metrics,
            "settling_velocity": self.settling_velocity,
            "settle_drift": None if math.isnan(self.settle_drift) else self.settle_drift,
            "transient_periods": self.transient_periods,
            "t_final": self.t_final,
            "config": self.case.model_dump(mode="json"),
            **motion_provenance(self.case),
            "timing": self.timing,
            "warnings": self.warnings,
            "failure": self.failure,
            "regime": json_ready(self.regime.to_dict()) if self.regime else None,
            "wear": json_ready(self.wear) if self.wear else None,
            "orelift_version": __version__,
        }

    def to_netcdf(self, path: str | Path) -> None:
        ds = self.series.copy()
        ds.attrs["status"] = self.status
        if self.metrics:
            ds.attrs["metrics_json"] = json.dumps(json_ready(self.metrics))
        write_atomic(Path(path), lambda tmp: ds.to_netcdf(tmp, engine="h5netcdf"))


def json_ready(record: dict) -> dict:
    """Arrays as lists and NaN as None (JSON has no NaN)."""
    out = {}
    for k, v in record.items():
        v = v.tolist() if isinstance(v, np.ndarray) else v
        out[k] = (
            [None if isinstance(x, float) and math.isnan(x) else x for x in v]
            if isinstance(v, list)
            else (None if isinstance(v, float) and math.isnan(v) else v)
        )
    return out


REPLACED = ".replaced"  # a folder's old version while ``replace_folder`` swaps the new one in


def replace_folder(new: Path, path: Path) -> None:
    """Put the folder ``new`` in the place of ``path``: the old one is renamed aside first, so that
    a kill leaves the old or the new one whole (or, between the two renames, the old one aside,
    which ``restore_folder`` puts back), then removed."""
    aside = path.with_name("." + path.name + REPLACED)
    if aside.exists():
        shutil.rmtree(aside)
    if path.exists():
        path.rename(aside)
    new.rename(path)
    if aside.exists():
        shutil.rmtree(aside)


def restore_folder(path: Path) -> None:
    """A folder that a kill left aside in ``replace_folder`` back in its place."""
    aside = path.with_name("." + path.name + REPLACED)
    if not path.exists() and aside.is_dir():
        aside.rename(path)


def write_atomic(path: Path, writer) -> None:
    """Write via ``writer(tmp_path)`` to a temporary file in the same folder, then rename into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        writer(tmp)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
