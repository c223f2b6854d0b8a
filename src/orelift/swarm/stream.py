"""A swarm run's Zarr store while it runs (``orelift run --checkpoint-every``).

The store is made at the first checkpoint with the whole time axis and its samples unwritten
(NaN, chunks not stored), and each checkpoint writes the samples since the last one into it
(region writes) before the checkpoint itself is written. Zarr writes every chunk file and the
attributes to a temporary file renamed into place, so a run killed at any moment leaves a store
that opens, its summary saying ``interrupted`` and how far the samples go. The finished run's
store replaces it (``orelift.swarm.result.SwarmResult.save``).
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

import numpy as np
import zarr

from orelift import __version__
from orelift.core import status
from orelift.core.params import S_SPIN, riser_motion
from orelift.result import motion_provenance, replace_folder
from orelift.swarm.result import build_swarm_dataset

STORE = "swarm.zarr"
SAMPLED = ("x", "y", "z", "vx", "vy", "vz")  # the samples' first six columns
SPIN = ("wx", "wy", "wz")  # from S_SPIN, with forces.rotation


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
        "config": run.case.model_dump(mode="json"),
        **motion_provenance(run.case),
        "orelift_version": __version__,
    }


def create_store(path: Path, run) -> None:
    """The store of a run that has just started streaming: every output time, no samples yet."""
    n = len(run.cases)
    empty = np.full((n, len(run.t_out), run.samples.shape[2]), np.nan)
    ds = build_swarm_dataset(run.case, run.cases, run.t_out, empty)
    ds.attrs["summary_json"] = json.dumps(interrupted_summary(run))
    chunk = (n, max(16, 2**20 // n))
    encoding = {name: {"chunks": chunk} for name, v in ds.data_vars.items() if v.dims == ("particle", "time")}
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    try:
        ds.to_zarr(tmp, mode="w", consolidated=False, encoding=encoding)
        replace_folder(tmp, path)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise


def append_samples(path: Path, run, start: int) -> None:
    """Write the samples of output times ``start`` to ``run.samples_done`` into the store, then
    its summary (so that the summary never counts a sample that is not there)."""
    stop = run.samples_done
    group = zarr.open_group(path, mode="r+")
    if stop > start:
        rows = run.samples[:, start:stop]
        t = run.t_out[start:stop]
        axis_x, axis_y, *_ = riser_motion(run.case, t, np.zeros_like(t))
        for c, name in enumerate(SAMPLED):
            _array(group, name)[:, start:stop] = rows[:, :, c]
        if "wx" in group:
            for c, name in enumerate(SPIN):
                _array(group, name)[:, start:stop] = rows[:, :, S_SPIN + c]
        _array(group, "x_rel")[:, start:stop] = rows[:, :, 0] - axis_x[None, :]
        _array(group, "y_rel")[:, start:stop] = rows[:, :, 1] - axis_y[None, :]
    group.attrs["summary_json"] = json.dumps(interrupted_summary(run))


def read_samples(path: Path, run, stop: int) -> None:
    """The samples of the first ``stop`` output times back from the store into ``run.samples``
    (the columns the store keeps: what the result is made of)."""
    group = zarr.open_group(path, mode="r")
    for c, name in enumerate(SAMPLED):
        run.samples[:, :stop, c] = _array(group, name)[:, :stop]
    if "wx" in group:
        for c, name in enumerate(SPIN):
            run.samples[:, :stop, S_SPIN + c] = _array(group, name)[:, :stop]
