"""What turbulent dispersion costs: the compiled core with forces.turbulent_dispersion = 'pipe'
against 'off', side by side in one run, on the reference case (f D/U = 0.1, A/D = 1.0, 40
periods) and the collision case (f D/U = 0.15), with the SciPy reference path (default
tolerances, dispersion off: it has no random walk) timed in the same run as the yardstick.

    python benchmarks/bench_dispersion.py [--repeats N] [--skip-scipy] [--json]

Integration wall time (``Result.timing["integrate_s"]``), median over the repeats; with the walk
on each repeat draws another seed. Also the steps, right-hand-side evaluations and walk intervals.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics

from orelift.config import load_case
from orelift.simulate import simulate

CASES = {"reference": {}, "collision": {"riser.motion.frequency": 1.5}}


def stats(runs) -> dict:
    return {
        "integrate_s": statistics.median(r.timing["integrate_s"] for r in runs),
        "steps": statistics.median(r.timing["steps"] for r in runs),
        "rhs_evaluations": statistics.median(r.timing["rhs_evaluations"] for r in runs),
        "status": sorted({r.status for r in runs}),
    }


def paired(sets: dict, repeats: int) -> tuple[dict, dict]:
    """Off and on, run by turns (so that the machine's drifts fall on both), each repeat of the
    walk with another seed."""
    off, on = [], []
    for k in range(repeats):
        off.append(simulate(load_case(None, sets)))
        on.append(
            simulate(
                load_case(None, {**sets, "forces.turbulent_dispersion": "pipe", "forces.dispersion_seed": k})
            )
        )
    return stats(off), stats(on)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=21)
    ap.add_argument("--skip-scipy", action="store_true")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    simulate(load_case(None, {"run.periods": 2, "forces.turbulent_dispersion": "pipe"}))  # compile
    rows = {}
    for name, sets in CASES.items():
        off, on = paired(sets, args.repeats)
        row = {"off": off, "pipe": on, "pipe_over_off": on["integrate_s"] / off["integrate_s"]}
        if not args.skip_scipy:
            row["scipy_off"] = stats([simulate(load_case(None, sets), backend="scipy")])
            row["scipy_over_pipe"] = row["scipy_off"]["integrate_s"] / on["integrate_s"]
        rows[name] = row
        print(
            f"{name:10s} off {off['integrate_s']:.4f} s ({off['steps']:.0f} steps)  pipe {on['integrate_s']:.4f} s "
            f"({on['steps']:.0f} steps)  pipe/off {row['pipe_over_off']:.3f}"
            + (
                f"  scipy (off) {row['scipy_off']['integrate_s']:.2f} s = {row['scipy_over_pipe']:.0f}x pipe"
                if "scipy_off" in row
                else ""
            ),
            flush=True,
        )
    if args.json:
        print(json.dumps({"cpus": os.cpu_count(), "repeats": args.repeats, "cases": rows}, indent=2))


if __name__ == "__main__":
    main()
