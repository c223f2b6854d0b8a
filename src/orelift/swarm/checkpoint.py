"""Checkpoints of a swarm run: its whole state at a macro step's end, and the run resumed from it.

A checkpoint (``checkpoint.npz`` in the run's folder) holds every array that the swarm's
integration changes (``orelift.swarm.simulate.STATE_ARRAYS`` and the section's ``flow``: the
steppers, their history modes, the contact records with their springs, the voidage and flow
in ``p_all``, the counters, the random walks and the clocks) with the case as TOML and the
version that wrote it; the samples are in the run's store (``orelift.swarm.stream``), written
before it, but for those that a lone particle's pending step took past the time reached
(``samples_ahead``). It is written to a temporary file renamed into place: a kill leaves the last one
whole. The resumed run makes the same macro steps as the run that was not stopped, so it ends
with the same result bit for bit.
"""

from __future__ import annotations

import io
import json
import os
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import zarr

from orelift import __version__
from orelift.config import Case, ConfigError, from_toml, to_toml
from orelift.result import restore_folder, write_atomic
from orelift.swarm import stream
from orelift.swarm.section import SectionFlow
from orelift.swarm.simulate import STATE_ARRAYS, SwarmRun

CHECKPOINT = "checkpoint.npz"
PAUSE_S = 0.5  # a run pauses about this often (wall time) to report its progress [s]


def parse_every(text: str) -> tuple[str, float]:
    """``--checkpoint-every``: ``"600"`` or ``"600s"`` (seconds of wall time), ``"5p"`` or
    ``"5periods"`` (periods of simulated time); (``"s"`` or ``"p"``, the positive amount)."""
    raw = text.strip().lower()
    unit = "s"
    for suffix, name in (("periods", "p"), ("period", "p"), ("p", "p"), ("s", "s")):
        if raw.endswith(suffix):
            raw, unit = raw[: -len(suffix)], name
            break
    try:
        value = float(raw)
    except ValueError:
        value = float("nan")
    if not value > 0 or value == float("inf"):
        raise ConfigError(
            f"--checkpoint-every {text!r}: give a positive number of seconds of wall time (600 or 600s) "
            "or of periods of simulated time (5p)"
        )
    return unit, value


def save_checkpoint(folder: Path, run: SwarmRun, case: Case, every: tuple[str, float]) -> None:
    """The run's state into ``folder/checkpoint.npz`` (``case``: the case as given, that
    ``resume_run`` starts again from; ``every``: how often it is written, for the resumed run)."""
    arrays = {name: getattr(run, name) for name in STATE_ARRAYS}
    arrays |= {f"flow_{i}": a for i, a in enumerate(run.flow)}
    arrays["events"] = run.events[:, : int(run.st["n_ev"].max())]  # the records written
    arrays["pair_events"] = run.pair_events[:, : int(run.n_pair.max())]
    arrays["samples_ahead"] = run.samples[:, run.samples_done - run.base : int(run.st["i_out"].max())]
    meta = {
        "orelift_version": __version__,
        "config_toml": to_toml(case),
        "t": run.t,
        "samples_done": run.samples_done,
        "base": run.base,
        "window": run.samples.shape[1],
        "written": list(run.written),
        "integrate_s": run.wall,
        "record_capacity": run.events.shape[1],
        "every": list(every),
    }
    buffer = io.BytesIO()
    np.savez(buffer, meta=np.array(json.dumps(meta)), **arrays)
    write_atomic(folder / CHECKPOINT, lambda tmp: Path(tmp).write_bytes(buffer.getvalue()))


def read_checkpoint(folder: Path) -> tuple[dict, dict]:
    """The checkpoint's metadata and arrays; a clear error for a missing or unreadable one."""
    path = folder / CHECKPOINT
    if not path.is_file():
        raise ConfigError(f"--resume {folder}: no checkpoint there ({CHECKPOINT}): nothing to resume")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = json.loads(str(data["meta"]))
            arrays = {name: data[name] for name in data.files if name != "meta"}
    except (OSError, ValueError, KeyError, EOFError) as exc:
        raise ConfigError(f"--resume {folder}: {CHECKPOINT} is not a readable checkpoint ({exc})") from None
    return meta, arrays


def resume_run(folder: Path, case: Case | None = None) -> tuple[SwarmRun, Case, tuple[str, float]]:
    """The run of the checkpoint in ``folder``, its samples read back from the store, the case
    it was started from and how often it was checkpointed. ``case`` (if given) must be that case;
    the checkpoint must be of this version of orelift."""
    meta, arrays = read_checkpoint(folder)
    if meta["orelift_version"] != __version__:
        raise ConfigError(
            f"--resume {folder}: the checkpoint was written by orelift {meta['orelift_version']}, this is "
            f"{__version__}: a run resumes with the version that started it"
        )
    started = from_toml(meta["config_toml"])
    if case is not None and to_toml(case) != meta["config_toml"]:
        raise ConfigError(
            f"--resume {folder}: the checkpoint is of another case than the one given: resume without "
            "a config and --set (the checkpoint has its own)"
        )
    store = folder / stream.STORE
    restore_folder(store)  # where a kill left it aside while the finished store was put in place
    if not store.is_dir():
        raise ConfigError(f"--resume {folder}: the run's store {stream.STORE} is missing: cannot resume")
    if "wall_records" not in zarr.open_group(store, mode="r"):
        raise ConfigError(
            f"--resume {folder}: the run has finished (its result is {stream.STORE}): nothing to resume"
        )
    run = SwarmRun.start(started, window=meta["window"])
    for name in STATE_ARRAYS:
        if name in ("events", "pair_events"):  # the records written, in their room
            records = getattr(run, name)
            room = np.full((records.shape[0], meta["record_capacity"]), np.nan, dtype=records.dtype)
            room[:, : arrays[name].shape[1]] = arrays[name]
            setattr(run, name, room)
        else:
            setattr(run, name, arrays[name])
    run.flow = SectionFlow(*(arrays[f"flow_{i}"] for i in range(len(run.flow))))
    run.started = True
    run.wall = float(meta["integrate_s"])
    run.base, run.written, run.store = int(meta["base"]), tuple(meta["written"]), store
    stream.reopen(run)
    ahead = arrays["samples_ahead"]  # sampled past the time reached, not in the store
    filled = run.samples_done - run.base
    run.samples[:, filled : filled + ahead.shape[1]] = ahead
    unit, amount = meta["every"]
    return run, started, (unit, float(amount))


def run_checkpointed(
    folder: Path,
    run: SwarmRun,
    case: Case,
    every: tuple[str, float] | None,
    progress: Callable[[SwarmRun], None] | None = None,
) -> None:
    """Advance ``run`` to its end in pauses about PAUSE_S apart (``progress`` called at each; the
    first after 1/200 of the run, each next one's span scaled by how long the last took), with a
    checkpoint (samples into the store, then the state) every ``every`` (``parse_every``)."""
    duration = run.case.duration
    unit, amount = every or ("s", float("inf"))
    span = amount * run.case.period if unit == "p" else float("inf")
    if run.store is None:
        run.store = folder / stream.STORE
        stream.create_store(run.store, run)
    next_t = run.t + span
    last_wall = time.perf_counter()
    tick = duration / 200.0
    while not run.done:
        w0 = time.perf_counter()
        run.advance(min(run.t + tick, next_t))
        tick *= min(2.0, max(0.5, PAUSE_S / max(time.perf_counter() - w0, 1e-3)))
        if progress is not None:
            progress(run)
        due = run.t >= next_t or (unit == "s" and time.perf_counter() - last_wall >= amount)
        if every is not None and due and not run.done:
            stream.flush(run)
            save_checkpoint(folder, run, case, every)
            next_t = run.t + span
            last_wall = time.perf_counter()
        elif run.filled >= 0.5 and not run.done:
            stream.flush(run)


def forget_checkpoint(folder: Path) -> None:
    """Remove the checkpoint of a run that has finished (its store is then the result), and the
    temporary files of checkpoints that a kill tore."""
    for path in (folder / CHECKPOINT, *folder.glob(f".{CHECKPOINT}.*.tmp")):
        if path.exists():
            os.remove(path)
