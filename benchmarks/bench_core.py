"""Compiled core versus the SciPy reference path, measured side by side in one run.

    python benchmarks/bench_core.py [--repeats N] [--skip-paper-scipy] [--json]

Times, on the reference case (f D/U = 0.1, A/D = 1.0, 40 periods) and the collision case
(f D/U = 0.15, A/D = 1.0):
  (a) the SciPy reference path with the paper's settings (max step 1e-4 s, 1e-7 s near the wall);
  (b) the SciPy reference path at the default tolerances;
  (c) the compiled core, one case (warm);
  (d) the batch kernel on study S1 (91 cases) on all cores (warm);
  (e) the compiled core with the fluid forces held through the stages of each contact step
      (``solver.contact_fluid_forces = "held"``), and its largest metric difference from (c);
  (f) the whole ``simulate()`` call of (c) beside its kernel time, median of 10 each in the same
      calls, and their ratio (what a user calling ``simulate`` pays: packing, metrics, regime,
      contact table; the Dataset is built on first access and is not in it);
  (g) the compiled core with impacts by the multirate step (``solver.impact_step = "verlet"``),
      its right-hand sides and its largest metric difference from (c);
plus the cold compile time (empty numba cache, in a subprocess). Integration wall time only
(``Result.timing["integrate_s"]``) except in (f), medians over the repeats ((a) runs once: it takes
minutes).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

from orelift import studies
from orelift.config import load_case
from orelift.simulate import simulate, simulate_many

CASES = {"reference": {}, "collision": {"riser.motion.frequency": 1.5}}
METRICS = ("xr_am_over_D", "phase", "vpxre_am_over_U", "vpz_ave_over_U", "vpz_am_over_U")


def timed(case, backend, repeats):
    runs = [simulate(case, backend=backend) for _ in range(repeats)]
    return statistics.median(r.timing["integrate_s"] for r in runs), runs[-1]


def end_to_end(case, repeats=10):
    """Median wall time of the whole ``simulate()`` call and of its kernel, over the same calls."""
    calls, kernels = [], []
    for _ in range(repeats):
        t0 = time.perf_counter()
        r = simulate(case)
        calls.append(time.perf_counter() - t0)
        kernels.append(r.timing["integrate_s"])
    return statistics.median(calls), statistics.median(kernels)


def rel_diff(a, b):
    return max(abs(a.metrics[k] - b.metrics[k]) / max(abs(b.metrics[k]), 1e-12) for k in METRICS)


def cold_compile_seconds() -> float:
    """Time of the first simulate() in a fresh process with an empty numba cache (compile + run)."""
    code = (
        "import time; from orelift import Case, simulate; t = time.perf_counter(); "
        "simulate(Case()); print(time.perf_counter() - t)"
    )
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
    return float(out.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--skip-paper-scipy", action="store_true", help="skip (a), which takes minutes")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()

    compile_s = cold_compile_seconds()
    simulate_many([c for _, c in studies.cases("S1")][:2])  # warm the batch kernel
    rows, ratios_paper, ratios_tol, diffs = {}, [], [], []
    for name, over in CASES.items():
        case = load_case(None, over)
        t_c, r_c = timed(case, "compiled", args.repeats)
        t_e, t_k = end_to_end(case)
        t_b, r_b = timed(case, "scipy", max(1, args.repeats // 2))
        row = {
            "compiled_s": t_c,
            "simulate_end_to_end_s": t_e,
            "simulate_kernel_s": t_k,
            "end_to_end_over_kernel": t_e / t_k,
            "scipy_default_tol_s": t_b,
            "ratio_vs_same_tolerance": t_b / t_c,
            "diff_vs_scipy_default": rel_diff(r_c, r_b),
            "compiled_steps": r_c.timing["steps"],
            "compiled_rhs_evaluations": r_c.timing["rhs_evaluations"],
        }
        t_h, r_h = timed(
            load_case(None, {**over, "solver.contact_fluid_forces": "held"}), "compiled", args.repeats
        )
        row.update(
            {
                "compiled_held_s": t_h,
                "held_ratio_vs_same_tolerance": t_b / t_h,
                "held_diff_vs_compiled": rel_diff(r_h, r_c),
            }
        )
        t_v, r_v = timed(load_case(None, {**over, "solver.impact_step": "verlet"}), "compiled", args.repeats)
        row.update(
            {
                "compiled_verlet_s": t_v,
                "verlet_ratio_vs_same_tolerance": t_b / t_v,
                "verlet_rhs_evaluations": r_v.timing["rhs_evaluations"],
                "verlet_diff_vs_compiled": rel_diff(r_v, r_c),
            }
        )
        ratios_tol.append(t_b / t_c)
        diffs.append(row["diff_vs_scipy_default"])
        if not args.skip_paper_scipy:
            paper = load_case(None, {**over, "solver.mode": "paper"})
            t_a, r_a = timed(paper, "scipy", 1)
            row.update(
                {
                    "scipy_paper_settings_s": t_a,
                    "ratio_vs_paper_settings": t_a / t_c,
                    "diff_vs_scipy_paper": rel_diff(r_c, r_a),
                }
            )
            ratios_paper.append(t_a / t_c)
            diffs.append(row["diff_vs_scipy_paper"])
        rows[name] = row

    s1 = [c for _, c in studies.cases("S1")]
    walls = []
    for _ in range(max(1, args.repeats // 2)):
        w0 = time.perf_counter()
        simulate_many(s1, keep="metrics")
        walls.append(time.perf_counter() - w0)
    out = {
        "ratio_vs_paper_settings": min(ratios_paper) if ratios_paper else None,
        "ratio_vs_same_tolerance": min(ratios_tol),
        "s1_wall_s": statistics.median(walls),
        "compile_s": compile_s,
        "metric_max_rel_diff": max(diffs),
        "cases": rows,
        "threads": int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1)),
    }
    if args.json:
        print(json.dumps(out, indent=2))
        return
    for name, row in rows.items():
        print(f"{name}:")
        for k, v in row.items():
            print(f"  {k:28s} {v:.6g}")
    for k in (
        "ratio_vs_paper_settings",
        "ratio_vs_same_tolerance",
        "s1_wall_s",
        "compile_s",
        "metric_max_rel_diff",
    ):
        print(f"{k:30s} {out[k]}")


if __name__ == "__main__":
    main()
