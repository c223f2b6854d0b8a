"""Swarm runs that pause, checkpoint and resume (orelift.swarm.checkpoint): the resumed run is the
run that was never stopped, bit for bit, and its store opens at every moment."""

import json

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import zarr

from orelift.config import ConfigError, load_case
from orelift.core.contact_record import as_records
from orelift.core.integrator import WALL_RECORD
from orelift.stores import open_result
from orelift.swarm import checkpoint
from orelift.swarm.cluster import PAIR_RECORD
from orelift.swarm.simulate import SwarmRun, simulate_swarm

COLLIDING = {  # wall and pair contacts in one period
    "riser.motion.frequency": 1.5,
    "riser.motion.amplitude": 0.1,
    "swarm.count": 40,
    "swarm.length": 0.3,
    "run.periods": 1,
}
WINDOW = 24  # output times a streamed run holds (40 a period)
CASES = {
    "colliding": COLLIDING,
    "random walk": COLLIDING | {"forces.turbulent_dispersion": "pipe"},
    "flux": COLLIDING | {"flow.control": "flux", "flow.flux": 1.0, "run.periods": 2},
}


def assert_same_run(a, b):
    """Trajectories, contact tables, metrics and step counts equal bit for bit."""
    assert a.status == b.status == "ok"
    for name, var in a.dataset.data_vars.items():
        assert np.array_equal(var.to_numpy(), b.dataset[name].to_numpy(), equal_nan=True), name
    pd.testing.assert_frame_equal(a.wall_contacts, b.wall_contacts, check_exact=True)
    pd.testing.assert_frame_equal(a.pair_contacts, b.pair_contacts, check_exact=True)
    assert json.dumps(a.metrics, default=str) == json.dumps(b.metrics, default=str)
    for key in ("particle_steps", "rhs_evaluations", "macro_steps", "wall_contacts", "pair_contacts"):
        assert a.timing[key] == b.timing[key], key


@pytest.fixture(scope="module")
def uninterrupted():
    return {name: simulate_swarm(load_case(None, sets)) for name, sets in CASES.items()}


@pytest.mark.parametrize("name", list(CASES))
def test_a_run_paused_anywhere_is_the_run_without_pauses(name, uninterrupted):
    """Pauses at random times end macro steps where the run without them ends them."""
    run = SwarmRun.start(load_case(None, CASES[name]))
    rng = np.random.default_rng(7)
    pauses = np.sort(rng.uniform(0.0, run.case.duration, 9))
    for t in pauses:
        run.advance(t)
        assert run.t >= t or run.done
    run.advance()
    assert run.done
    result = run.finish()
    assert_same_run(uninterrupted[name], result)
    assert result.timing["pair_contacts"] > 0 and result.timing["wall_contacts"] > 0


@pytest.mark.parametrize("name", list(CASES))
def test_a_run_resumed_from_its_checkpoint_is_the_run(tmp_path, name, uninterrupted):
    """Checkpoints every tenth of a period; the run is dropped after its third and resumed from
    the folder (state from the checkpoint, samples from the store): the same result. The run
    holds WINDOW samples at once, streaming the rest and its closed contact records to its store."""
    case = load_case(None, CASES[name])
    run = SwarmRun.start(case, window=WINDOW)
    seen = []

    def stop_after_three(r):
        if len(seen) == 3:
            raise KeyboardInterrupt
        if (tmp_path / checkpoint.CHECKPOINT).exists():
            stamp = (tmp_path / checkpoint.CHECKPOINT).stat().st_mtime_ns
            if not seen or seen[-1] != stamp:
                seen.append(stamp)

    with pytest.raises(KeyboardInterrupt):
        checkpoint.run_checkpointed(tmp_path, run, case, ("p", 0.1), stop_after_three)
    kind, ds, summary = open_result(tmp_path / "swarm.zarr")
    assert kind == "swarm" and summary["status"] == "interrupted"
    written = summary["samples_written"]
    assert 0 < written < ds.sizes["time"]
    assert np.isfinite(ds["x"][:, :written]).all() and np.isnan(ds["x"][:, written:]).all()
    resumed, started, every = checkpoint.resume_run(tmp_path)
    assert started == case and resumed.t < case.duration and every == ("p", 0.1)
    checkpoint.run_checkpointed(tmp_path, resumed, started, ("p", 0.1))
    assert_same_run(uninterrupted[name], resumed.finish())


def test_a_run_resumed_from_any_of_its_checkpoints_is_the_run(tmp_path):
    """Resumed from each of its checkpoints (every quarter period, two periods), the run ends as
    the run that was never stopped, bit for bit. At some of them a lone particle's pending step
    had sampled past the time reached: those samples, not yet in the store, come back from the
    checkpoint (without them the resumed trajectory had gaps after the checkpoint)."""
    import shutil

    case = load_case(None, COLLIDING | {"run.periods": 2})
    reference = simulate_swarm(case)
    work = tmp_path / "run"
    work.mkdir()
    copies: list = []

    def keep_each_checkpoint(_):
        path = work / checkpoint.CHECKPOINT
        if path.exists() and (not copies or copies[-1][0] != path.stat().st_mtime_ns):
            copies.append((path.stat().st_mtime_ns, shutil.copytree(work, tmp_path / f"c{len(copies)}")))

    checkpoint.run_checkpointed(work, SwarmRun.start(case), case, ("p", 0.25), keep_each_checkpoint)
    assert len(copies) >= 6
    ahead = 0
    for _, folder in copies:
        ahead += bool(np.isfinite(checkpoint.read_checkpoint(folder)[1]["samples_ahead"]).any())
        resumed, started, every = checkpoint.resume_run(folder)
        checkpoint.run_checkpointed(folder, resumed, started, every)
        assert_same_run(reference, resumed.finish())
    assert ahead > 0


def test_a_checkpoint_of_another_case_or_version_is_refused(tmp_path, monkeypatch):
    stopped_after_first_checkpoint(tmp_path, 0.2)
    with pytest.raises(ConfigError, match="another case"):
        checkpoint.resume_run(tmp_path, load_case(None, COLLIDING | {"swarm.count": 41}))
    monkeypatch.setattr(checkpoint, "__version__", "0.0.1")
    with pytest.raises(ConfigError, match="written by orelift"):
        checkpoint.resume_run(tmp_path)


def stop():
    raise KeyboardInterrupt


def stopped_after_first_checkpoint(folder, periods):
    """The colliding case checkpointed every ``periods`` into ``folder``, stopped after the first."""
    case = load_case(None, COLLIDING)
    with pytest.raises(KeyboardInterrupt):
        checkpoint.run_checkpointed(
            folder,
            SwarmRun.start(case, window=WINDOW),
            case,
            ("p", periods),
            lambda r: (folder / "checkpoint.npz").exists() and stop(),
        )


@pytest.mark.parametrize(
    ("text", "expected"),
    [("600", ("s", 600.0)), ("90s", ("s", 90.0)), ("5p", ("p", 5.0)), ("0.5periods", ("p", 0.5))],
)
def test_checkpoint_every_reads_seconds_or_periods(text, expected):
    assert checkpoint.parse_every(text) == expected


@pytest.mark.parametrize("text", ["0", "-3p", "abc", "inf", "5 minutes"])
def test_checkpoint_every_refuses_what_is_neither(text):
    with pytest.raises(ConfigError, match="--checkpoint-every"):
        checkpoint.parse_every(text)


def test_missing_or_corrupt_checkpoints_are_named(tmp_path):
    with pytest.raises(ConfigError, match="no checkpoint there"):
        checkpoint.resume_run(tmp_path)
    (tmp_path / checkpoint.CHECKPOINT).write_bytes(b"not a checkpoint")
    with pytest.raises(ConfigError, match="not a readable checkpoint"):
        checkpoint.resume_run(tmp_path)


def test_the_interrupted_store_is_a_swarm_store(tmp_path, uninterrupted):
    """xarray opens the store of a run stopped after its first checkpoint; its samples and its
    closed wall and pair contact records so far are there, those of the uninterrupted run."""
    stopped_after_first_checkpoint(tmp_path, 0.6)
    ds = xr.open_zarr(tmp_path / "swarm.zarr", consolidated=False)
    summary = json.loads(ds.attrs["summary_json"])
    assert summary["status"] == "interrupted"
    assert ds.sizes["particle"] == 40
    reference = uninterrupted["colliding"]
    written = summary["samples_written"]
    assert written > WINDOW  # more than the run holds at once
    assert np.array_equal(ds["x"][:, :written].to_numpy(), reference.dataset["x"][:, :written].to_numpy())
    for group, table, column in (
        ("wall_records", reference.wall_contacts, "particle"),
        ("pair_records", reference.pair_contacts, "particle_i"),
    ):
        records = zarr.open_group(tmp_path / "swarm.zarr", mode="r")[group]
        n = summary[f"{group[:4]}_records_written"]
        assert 0 < n == records["particle"].shape[0] < len(table)
        rows = as_records(records["records"][:], WALL_RECORD if group == "wall_records" else PAIR_RECORD)
        starts = rows["t_start"]
        assert np.isfinite(rows["t_end"]).all()  # closed
        holder = table.set_index("t_start")[column]  # each a contact of the run, by its start
        assert np.array_equal(holder.loc[starts].to_numpy(), records["particle"][:])


# a CLI run with a fault: killed (SIGKILL) halfway through writing its k-th checkpoint, or right
# after the k-th array write into its store, or (``none``) whenever the test kills it
LAUNCH = r"""
import os, signal, sys
fault, k = sys.argv[1], int(sys.argv[2])
calls = [0]
def die():
    os.kill(os.getpid(), signal.SIGKILL)
if fault == "checkpoint":
    from orelift.swarm import checkpoint
    real = checkpoint.write_atomic
    def half_written(path, writer):
        calls[0] += 1
        if calls[0] < k:
            return real(path, writer)
        def torn(tmp):
            writer(tmp)
            data = open(tmp, "rb").read()
            open(tmp, "wb").write(data[: len(data) // 2])
            die()
        real(path, torn)
    checkpoint.write_atomic = half_written
elif fault == "samples":
    import zarr
    real_set = zarr.Array.__setitem__
    def set_then_die(self, selection, value):
        calls[0] += 1
        real_set(self, selection, value)
        if calls[0] == k:
            die()
    zarr.Array.__setitem__ = set_then_die
from orelift.swarm import stream
stream.WINDOW = 24  # a few flushes of the samples a period
from orelift.cli import main
sys.argv = ["orelift", *sys.argv[3:]]
main()
"""
LONG = COLLIDING | {"run.periods": 4}


def launch(fault, k, *args, threads=2):
    import os
    import subprocess
    import sys

    env = os.environ | {"NUMBA_NUM_THREADS": str(threads)}
    return subprocess.Popen(
        [sys.executable, "-c", LAUNCH, fault, str(k), *args],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
    )


def assert_store_opens(store):
    """The store, if there is one yet, opens and its samples load."""
    if store.exists():
        kind, ds, summary = open_result(store)
        assert kind == "swarm" and summary["status"] in ("interrupted", "ok")
        ds["x"].load()


def test_a_run_killed_at_any_moment_resumes_to_the_uninterrupted_result(tmp_path):
    """SIGKILL halfway through a checkpoint's write, in the middle of the samples' write into the
    store (the resumed run on one thread), and at a random moment between checkpoints: after each
    the store opens, and the last --resume ends (exit 0) with the result of the run that was never
    stopped, bit for bit."""
    import signal
    import time

    out = tmp_path / "run"
    sets = [a for key, value in LONG.items() for a in ("--set", f"{key}={value}")]
    every = ["--checkpoint-every", "0.25p"]
    resume = ["run", "--resume", str(out)]  # checkpointed as often as the run it resumes
    first = launch("checkpoint", 3, "run", *sets, "--out", str(out), *every)
    assert first.wait(timeout=600) == -signal.SIGKILL, first.stderr.read()
    assert_store_opens(out / "swarm.zarr")
    second = launch("samples", 11, *resume, threads=1)
    assert second.wait(timeout=600) == -signal.SIGKILL, second.stderr.read()
    assert_store_opens(out / "swarm.zarr")
    third = launch("none", 0, *resume)
    stamp = (out / "checkpoint.npz").stat().st_mtime_ns
    while (out / "checkpoint.npz").stat().st_mtime_ns == stamp and third.poll() is None:
        time.sleep(0.02)
    time.sleep(np.random.default_rng().uniform(0.0, 0.3))
    third.kill()
    third.wait(timeout=60)
    assert_store_opens(out / "swarm.zarr")
    last = launch("none", 0, *resume)
    assert last.wait(timeout=600) == 0, last.stderr.read()
    assert not (out / "checkpoint.npz").exists() and not list(
        out.glob(".checkpoint.npz.*")
    )  # the torn one too

    reference = simulate_swarm(load_case(None, LONG))
    kind, ds, summary = open_result(out / "swarm.zarr")
    assert summary["status"] == "ok"
    for name in ("x", "y", "z", "vx", "vy", "vz", "steps"):
        assert np.array_equal(ds[name].to_numpy(), reference.dataset[name].to_numpy()), name
    for group, table in (
        ("wall_contacts", reference.wall_contacts),
        ("pair_contacts", reference.pair_contacts),
    ):
        stored = xr.open_zarr(out / "swarm.zarr", group=group, consolidated=False)
        for column in table.columns:
            assert np.array_equal(stored[column].to_numpy(), table[column].to_numpy(), equal_nan=True)
    assert json.dumps(summary["metrics"]) == json.dumps(reference.summary()["metrics"])


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--set", "swarm.count=4", "--checkpoint-every", "soon"], "--checkpoint-every 'soon'"),
        (["--checkpoint-every", "5p"], "checkpoints are for swarm runs"),
        (["--resume", "{tmp}"], "no checkpoint there"),
        (["--resume", "{tmp}/missing"], "no checkpoint there"),
    ],
)
def test_bad_checkpoint_options_exit_2_with_the_rule(tmp_path, args, words):
    from typer.testing import CliRunner

    from orelift.cli import app

    args = [a.replace("{tmp}", str(tmp_path)) for a in args]
    res = CliRunner().invoke(app, ["run", *args, "--out", str(tmp_path / "out")])
    assert res.exit_code == 2 and words in " ".join(res.output.split()), res.output
    assert "Traceback" not in res.output


def test_resume_refuses_another_case_from_the_command_line(tmp_path):
    from typer.testing import CliRunner

    from orelift.cli import app

    stopped_after_first_checkpoint(tmp_path, 0.2)
    res = CliRunner().invoke(app, ["run", "--set", "swarm.count=41", "--resume", str(tmp_path)])
    assert res.exit_code == 2 and "another case" in res.output
    sets = [a for key, value in COLLIDING.items() for a in ("--set", f"{key}={value}")]
    res = CliRunner().invoke(app, ["run", *sets, "--out", str(tmp_path)])  # started again over it
    assert res.exit_code == 2 and f"--resume {tmp_path}" in " ".join(res.output.split())
