"""Peak memory of a swarm run against its length: the streamed run of ``orelift run`` (samples
and closed contact records written to its store as they fill) beside the run held in memory
(``simulate_swarm``, then saved), each in a process of its own.

    python benchmarks/bench_swarm_memory.py [--count 500] [--periods 20 100] [--length 10] [--json]

The swarm benchmark's case (the paper's particle, f D/U = 0.15, A/D = 1) with ``--count``
particles in a ``--length`` m section (10 m: 1.1 % solids, a dilute swarm, so that 100 periods
of 500 particles take minutes). Per length: the peak resident memory (``ru_maxrss``) of each
process, the wall time, and the samples that the in-memory run holds (particles x output times
x columns). The streamed run's memory should not grow with the length; the in-memory run's does.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time

from orelift.core.params import N_SAMPLE

CHILD = r"""
import json, resource, sys, tempfile
mode, sets = sys.argv[1], json.loads(sys.argv[2])
out = tempfile.TemporaryDirectory()
if mode == "streamed":
    from orelift.cli import main
    args = [a for key, value in sets.items() for a in ("--set", f"{key}={value}")]
    sys.argv = ["orelift", "run", *args, "--out", out.name, "--json"]
    try:
        main()
    except SystemExit as exc:
        assert not exc.code, exc.code
else:
    from orelift.config import load_case
    from orelift.swarm.simulate import simulate_swarm
    result = simulate_swarm(load_case(None, sets))
    assert result.ok, result.status
    result.save(out.name + "/swarm.zarr")
out.cleanup()
sys.stderr.write(json.dumps({"peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))
"""


def measure(mode: str, sets: dict) -> dict:
    t0 = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", CHILD, mode, json.dumps(sets)], capture_output=True, text=True, check=True
    )
    return json.loads(done.stderr.strip().splitlines()[-1]) | {"wall_s": time.perf_counter() - t0}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=500)
    ap.add_argument("--periods", type=float, nargs="+", default=[20.0, 100.0])
    ap.add_argument("--length", type=float, default=10.0)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    base = {
        "riser.motion.frequency": 1.5,
        "riser.motion.amplitude": 0.1,
        "swarm.count": args.count,
        "swarm.length": args.length,
    }
    measure("streamed", base | {"swarm.count": 2, "run.periods": 1})  # compile (or load) the kernels
    rows = []
    for periods in args.periods:
        sets = base | {"run.periods": periods}
        output_times = int(round(periods * 40)) + 1  # swarm.samples_per_period
        rows.append(
            {
                "periods": periods,
                "samples_held_in_memory_mib": args.count * output_times * N_SAMPLE * 8 / 2**20,
                "streamed": measure("streamed", sets),
                "in_memory": measure("in_memory", sets),
            }
        )
    first, last = rows[0], rows[-1]
    report = {
        "particles": args.count,
        "section_length_m": args.length,
        "rows": rows,
        "streamed_peak_ratio": last["streamed"]["peak_rss_mib"] / first["streamed"]["peak_rss_mib"],
        "in_memory_peak_ratio": last["in_memory"]["peak_rss_mib"] / first["in_memory"]["peak_rss_mib"],
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(
        f"{args.count} particles in a {args.length:g} m section; peak resident memory [MiB] and wall time [s]"
    )
    print(f"{'periods':>8} {'streamed':>9} {'s':>6} {'in memory':>10} {'s':>6} {'samples held':>13}")
    for r in rows:
        s, m = r["streamed"], r["in_memory"]
        print(
            f"{r['periods']:>8g} {s['peak_rss_mib']:>9.0f} {s['wall_s']:>6.0f} {m['peak_rss_mib']:>10.0f} "
            f"{m['wall_s']:>6.0f} {r['samples_held_in_memory_mib']:>13.0f}"
        )
    print(
        f"peak ratio {last['periods']:g} / {first['periods']:g} periods: streamed "
        f"{report['streamed_peak_ratio']:.3f}, in memory {report['in_memory_peak_ratio']:.3f}"
    )


if __name__ == "__main__":
    main()
