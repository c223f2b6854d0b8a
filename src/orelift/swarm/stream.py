"""A streamed swarm run's Zarr store (``orelift run`` of a swarm): its samples and closed contact
records written as the run goes, so that its memory does not grow with its length.

The store is made at the start with the whole time axis and its samples unwritten (NaN, chunks
not stored). The run holds a window of samples (``SwarmRun.samples``) and its contact records
for a few periods; as they fill, ``flush`` writes the samples into the store (region writes)
and appends the closed contact records to the groups ``wall_records`` and ``pair_records``
(``records`` (record, field), ``particle`` (record): the particle that holds it), and moves the
rest to the front of their rooms. Zarr writes every chunk file and the attributes to a temporary
file renamed into place, so a run killed at any moment leaves a store that opens, its summary
saying ``interrupted`` and how far the samples and the records go. ``finish_store`` makes the
result from the store, reading it a block of particles at a time, and puts the finished store
(``orelift.swarm.result.SwarmResult.save``) in its place.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import dask.array
import numpy as np
import xarray as xr
import zarr

from orelift import __version__
from orelift.core import status
from orelift.core.contact_record import as_records, as_rows
from orelift.core.integrator import WALL_RECORD
from orelift.core.params import N_SAMPLE, S_SPIN, riser_motion
from orelift.result import motion_provenance, replace_folder
from orelift.swarm.cluster import PAIR_RECORD
from orelift.swarm.result import (
    SAMPLED,
    SECTION_SERIES,
    SPIN,
    SwarmResult,
    build_swarm_dataset,
    finish_swarm,
)
from orelift.swarm.section import U_ROW

STORE = "swarm.zarr"
WINDOW = 256  # output times a streamed run holds at once (flushed when half full)
TIME_CHUNK = 256  # output times in a chunk of the store
CHUNK_PARTICLES = 64  # particles in a chunk of the store
RECORDS = ("wall_records", "pair_records")
RECORD_KINDS = (WALL_RECORD, PAIR_RECORD)  # stored as float rows of their fields (``as_rows``)


def _array(group: zarr.Group, name: str) -> zarr.Array:
    array = group[name]
    assert isinstance(array, zarr.Array), name
    return array


def interrupted_summary(run) -> dict:
    """The summary of a store whose run has not finished: how far it went, nothing computed."""
    return {
        "status": "interrupted",
        "explanation": status.EXPLANATIONS["interrupted"],
        "particles": len(run.cases),
        "metrics": None,
        "t_final": run.t,
        "samples_written": run.samples_done,
        "wall_records_written": run.written[0],
        "pair_records_written": run.written[1],
        "config": run.case.model_dump(mode="json"),
        **motion_provenance(run.case),
        "orelift_version": __version__,
    }


def create_store(path: Path, run) -> None:
    """The store of a run that starts streaming: every output time, no samples, no records."""
    n, n_t = len(run.cases), len(run.t_out)
    chunk = (min(n, CHUNK_PARTICLES), TIME_CHUNK)
    empty = dask.array.full((n, n_t, N_SAMPLE), np.nan, chunks=(*chunk, N_SAMPLE))
    ds = build_swarm_dataset(run.case, run.cases, run.t_out, empty)
    if run.case.flow.control != "velocity":
        for name, _, units, long_name in SECTION_SERIES:
            ds[name] = ("time", np.full(n_t, np.nan), {"units": units, "long_name": long_name})
    ds.attrs["summary_json"] = json.dumps(interrupted_summary(run))
    encoding = {name: {"chunks": chunk} for name, v in ds.data_vars.items() if v.dims == ("particle", "time")}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        ds.to_zarr(tmp, mode="w", consolidated=False, encoding=encoding)
        root = zarr.open_group(tmp, mode="r+")
        for name, kind in zip(RECORDS, RECORD_KINDS):
            fields = kind.itemsize // 8
            group = root.require_group(name)
            group.create_array(
                "records", shape=(0, fields), chunks=(4096, fields), dtype="f8", fill_value=np.nan
            )
            group.create_array("particle", shape=(0,), chunks=(4096,), dtype="i8", fill_value=-1)
        replace_folder(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def flush(run, final: bool = False) -> None:
    """Write the run's samples so far into its store and append its closed contact records (every
    record if ``final``), then the summary (that never counts what is not there); the samples
    and records written leave the run's rooms."""
    group = zarr.open_group(run.store, mode="r+")
    filled = run.samples_done - run.base
    rows = run.samples[:, :filled]
    span = slice(run.base, run.samples_done)
    axis_x, axis_y, *_ = riser_motion(run.case, run.t_out[span], np.zeros(filled))
    for c, name in enumerate(SAMPLED):
        _array(group, name)[:, span] = rows[:, :, c]
    if "wx" in group:
        for c, name in enumerate(SPIN):
            _array(group, name)[:, span] = rows[:, :, S_SPIN + c]
    _array(group, "x_rel")[:, span] = rows[:, :, 0] - axis_x[None, :]
    _array(group, "y_rel")[:, span] = rows[:, :, 1] - axis_y[None, :]
    coupled = run.case.flow.control != "velocity"
    done = filled if final or not coupled else min(filled, int(run.flow.sums[U_ROW]))
    if coupled:
        for name, col, _, _ in SECTION_SERIES:
            _array(group, name)[run.base : run.base + done] = run.flow.series[:done, col]
    wall, pair = closed_records(run, final)
    run.written = tuple(
        append_records(group[name], rows, owners, written)
        for name, (rows, owners), written in zip(RECORDS, (wall, pair), run.written)
    )
    group.attrs["summary_json"] = json.dumps(interrupted_summary(run))
    run.shift(done)


def closed_records(run, final: bool) -> tuple[tuple[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """The wall and pair contact records that are done with, each with the particle that holds
    it, taken out of the run's rooms: every wall record but a particle's last, and the pair
    records before its first open one (neither past what the coupled section has counted), or
    all if ``final``."""
    coupled = run.case.flow.control != "velocity"
    counted = run.flow.counted
    wall: list[np.ndarray] = []
    pair: list[np.ndarray] = []
    owners: tuple[list[np.ndarray], list[np.ndarray]] = ([], [])
    for i in range(len(run.cases)):
        n_ev, n_pair = int(run.st[i]["n_ev"]), int(run.n_pair[i])
        wall_to, pair_to = n_ev, n_pair
        if not final:
            still_open = np.flatnonzero(np.isnan(run.pair_events["t_end"][i, :n_pair]))
            wall_to = max(n_ev - 1, 0)
            pair_to = int(still_open[0]) if len(still_open) else n_pair
            if coupled:
                wall_to, pair_to = min(wall_to, int(counted[i, 0])), min(pair_to, int(counted[i, 1]))
        wall.append(taken(run.events[i], wall_to, n_ev))
        pair.append(taken(run.pair_events[i], pair_to, n_pair))
        owners[0].append(np.full(wall_to, i))
        owners[1].append(np.full(pair_to, i))
        run.st[i]["n_ev"] -= wall_to
        run.n_pair[i] -= pair_to
        if coupled:
            counted[i] -= (wall_to, pair_to)
    return (np.concatenate(wall), np.concatenate(owners[0])), (
        np.concatenate(pair),
        np.concatenate(owners[1]),
    )


def taken(records: np.ndarray, first: int, held: int) -> np.ndarray:
    """A copy of the ``first`` of the ``held`` records of one particle; the others move to the front."""
    out = records[:first].copy()
    records[: held - first] = records[first:held]
    return out


def append_records(group, rows: np.ndarray, owners: np.ndarray, written: int) -> int:
    """Append ``rows`` and their ``owners`` after the first ``written`` records of ``group``."""
    records, particle = _array(group, "records"), _array(group, "particle")
    end = written + len(rows)
    if len(rows):
        records.resize((end, records.shape[1]))
        particle.resize((end,))
        records[written:end] = as_rows(rows)
        particle[written:end] = owners
    return end


def reopen(run) -> None:
    """A resumed run's store as its checkpoint left it: the records written after the checkpoint
    dropped, its samples since the window's first row read back into the run."""
    group = zarr.open_group(run.store, mode="r+")
    for name, written in zip(RECORDS, run.written):
        records = group[name]
        assert isinstance(records, zarr.Group), name
        for array in (_array(records, "records"), _array(records, "particle")):
            array.resize((written, *array.shape[1:]))
    span = slice(run.base, run.samples_done)
    filled = span.stop - span.start
    for c, name in enumerate(SAMPLED):
        run.samples[:, :filled, c] = _array(group, name)[:, span]
    if "wx" in group:
        for c, name in enumerate(SPIN):
            run.samples[:, :filled, S_SPIN + c] = _array(group, name)[:, span]


def stored_records(group, kind: np.dtype, by_particle: int | None = None):
    """The records (of dtype ``kind``) of ``group`` in the order of the particles that hold them
    (kept in the order written for each); split into one array per particle if ``by_particle``
    (their number)."""
    owners = np.asarray(_array(group, "particle")[:])
    order = np.argsort(owners, kind="stable")
    rows, owners = as_records(np.asarray(_array(group, "records")[:])[order], kind), owners[order]
    if by_particle is None:
        return rows
    return np.split(rows, np.searchsorted(owners, np.arange(1, by_particle)))


def finish_store(run) -> SwarmResult:
    """The result of a streamed run, made from its store (the trajectories read lazily, a block
    of particles at a time), and the finished store in the place of the streamed one."""
    flush(run, final=True)
    path = run.store
    group = zarr.open_group(path, mode="r")
    walls = stored_records(group["wall_records"], WALL_RECORD, len(run.cases))
    pairs = stored_records(group["pair_records"], PAIR_RECORD)
    ds = xr.open_zarr(path, consolidated=False).isel(time=slice(0, run.samples_done))
    for var in ds.variables.values():
        var.encoding = {}
    result = finish_swarm(
        run.case,
        run.cases,
        run.code,
        run.t,
        ds,
        walls,
        pairs,
        run.counters,
        run.diagnostics,
        run.wall,
        run.flow,
    )
    result.save(path)
    result.dataset = xr.open_zarr(path, consolidated=False)
    return result
