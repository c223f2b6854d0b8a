"""Work-precision diagrams: the error of the metrics (30)-(34) against wall time, orelift and the
peers of ``bench_peers.py``, over tolerances from 1e-4 to 1e-11.

    python benchmarks/bench_precision.py [--json] [--figure docs/figures/work_precision.png]
                                         [--tolerances 1e-4 1e-5 ...] [--only numbalsoda,cvode]

The two single-particle cases of ``bench_peers.py``: (a) no wall contact (40 periods) and (b) the
collision case (80 contacts), 500 samples per period, contacts resolved by every solver as
orelift resolves them (``peers/common.py``). For each relative tolerance rtol (atol = rtol / 100,
orelift's default ratio) and solver: the wall time (the median of five calls where a call takes
under half a second, else one call, after a first untimed call per solver that compiles it) and
the largest absolute error of the five metrics against orelift at rtol 1e-12, atol 1e-14 (contact
steps t_c/400; from rtol 1e-10 on every solver steps the collision case's contacts at t_c/400
too). orelift is timed twice on the same calls: ``simulate`` whole (metrics, events table, regime
and wear included) and its integration alone (``Result.timing``: integrate and sample, what a
peer's call does). Then, for each error level from 1e-4 to 1e-9, each solver's least time to
reach it (over the tolerances whose error is at or below it) and the peers' ratio to orelift's,
whole and integration alone (> 1: orelift is faster). The numba kernels compile from the warm
cache.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from bench_peers import machine
from orelift.simulate import prepare, simulate
from peers import common

TOLERANCES = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11)
# from this rtol on, contacts are stepped at t_c/400 (the reference's), by every solver: at
# t_c/100 the contact stepping alone leaves an error of 2e-9 in the collision case
TIGHT_RTOL, TIGHT_CONTACT_STEPS = 1e-10, 400
LEVELS = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9)
FAST_S = 0.5  # a call under this is timed five times more
REPEATS = 5
INTEGRATION = "orelift integration"  # the integration alone, of the same calls
STYLES = {"orelift": dict(lw=2.5, color="k", marker="o"), INTEGRATION: dict(lw=1.5, color="k", ls="--")}


def timed(call) -> tuple[float, object]:
    """(wall time, last result) of ``call()``: the median of REPEATS when it is fast."""
    w0 = time.perf_counter()
    out = call()
    first = time.perf_counter() - w0
    if first >= FAST_S:
        return first, out
    walls = []
    for _ in range(REPEATS):
        w0 = time.perf_counter()
        out = call()
        walls.append(time.perf_counter() - w0)
    return statistics.median(walls), out


def orelift_call(s: common.Setup):
    def call():
        r = simulate(s.case)
        assert r.status == "ok", r.status
        return r

    return call


def integration_time(call) -> float:
    """The median over REPEATS calls of orelift's integration alone (``Result.timing``), the
    part of ``simulate`` that does what a peer's call does: integrate and sample."""
    return statistics.median(call().timing["integrate_s"] for _ in range(REPEATS))


def solvers(s: common.Setup, only: set[str] | None) -> dict:
    """{name: () -> call} for the peers that import and take this case; a call returns a PeerRun."""
    out = {}

    def wanted(module: str) -> bool:
        return only is None or module in only

    from peers import cvode_peer, diffrax_peer, numbalsoda_peer

    if wanted("numbalsoda") and numbalsoda_peer.available() is None:
        if s.contact:
            out["numbalsoda DOP853 + events"] = lambda: lambda: numbalsoda_peer.dop853_collision(s)
        else:
            out["numbalsoda LSODA"] = lambda: lambda: numbalsoda_peer.lsoda_free(s)
            out["numbalsoda DOP853"] = lambda: lambda: numbalsoda_peer.dop853_free(s)
    if wanted("cvode") and cvode_peer.available() is None:
        for method in ("Adams", "BDF"):
            out[f"CVODE {method}"] = lambda method=method: lambda: cvode_peer.run(s, method)
    if wanted("diffrax") and diffrax_peer.available() is None:
        make = diffrax_peer.collision_solver if s.contact else diffrax_peer.free_solver
        for solver in diffrax_peer.SOLVERS:
            out[f"diffrax {solver}"] = lambda solver=solver: make(s, solver)[1]  # compiled per tolerance
    return out


def error_of(s: common.Setup, run, reference: dict) -> float:
    metrics = (
        run.metrics
        if hasattr(run, "metrics")
        else common.metrics_of(s.case, s.prep.t_out, run.states, run.contacts)
    )
    return common.metric_errors(metrics, reference)["max"]


def case_points(name: str, overrides: dict, contact: bool, tolerances, only) -> dict:
    base = common.setup(name, overrides, contact)
    reference = simulate(common.tightened(base.case))
    assert reference.status == "ok"
    points: dict[str, list] = {}
    for rtol in tolerances:
        settings = {"solver.rtol": rtol, "solver.atol": rtol / 100}
        if contact and rtol <= TIGHT_RTOL:
            settings["solver.contact_steps"] = TIGHT_CONTACT_STEPS
        case = common.with_settings(base.case, settings)
        s = common.Setup(name, case, prepare(case), contact)
        makers = {"orelift": lambda s=s: orelift_call(s)} | solvers(s, only)
        for solver, make in makers.items():
            print(f"[{name}] rtol {rtol:g}: {solver}", file=sys.stderr)
            try:
                call = make()
                if rtol == tolerances[0]:
                    call()  # compile (numba callbacks, the JAX solve compiles in make)
                wall, run = timed(call)
                point = {"rtol": rtol, "wall_s": wall, "error": error_of(s, run, reference.metrics)}
                if solver == "orelift":
                    points.setdefault(INTEGRATION, []).append(point | {"wall_s": integration_time(call)})
            except Exception as exc:
                point = {"rtol": rtol, "failed": f"{type(exc).__name__}: {exc}"[:300]}
            points.setdefault(solver, []).append(point)
    return {"points": points, "at_levels": at_levels(points)}


def at_levels(points: dict) -> list[dict]:
    """Per error level: each solver's least time to reach it, and the ratio to orelift's
    (``simulate`` whole; the peers' also to orelift's integration alone)."""
    rows = []
    for level in LEVELS:
        best = {}
        for solver, pts in points.items():
            walls = [p["wall_s"] for p in pts if "error" in p and p["error"] <= level]
            best[solver] = min(walls) if walls else None
        ore, alone = best.get("orelift"), best.get(INTEGRATION)
        peers = {k: v for k, v in best.items() if k not in ("orelift", INTEGRATION)}
        rows.append(
            {
                "level": level,
                "least_wall_s": best,
                "peer_over_orelift": {k: v / ore if v and ore else None for k, v in peers.items()},
                "peer_over_orelift_integration": {
                    k: v / alone if v and alone else None for k, v in peers.items()
                },
            }
        )
    return rows


def figure(out: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, (key, title) in zip(
        axes, (("a", "(a) no wall contact, 40 periods"), ("b", "(b) collision case"))
    ):
        for solver, pts in out[key]["points"].items():
            ok = [p for p in pts if "error" in p]
            style = STYLES.get(solver, dict(marker="."))
            ax.loglog([p["wall_s"] for p in ok], [max(p["error"], 1e-16) for p in ok], label=solver, **style)
        for level in LEVELS:
            ax.axhline(level, color="0.85", lw=0.6, zorder=0)
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel("largest error of the metrics (30)-(34)")
        ax.set_title(title)
        ax.legend(fontsize=7, loc="lower left" if key == "a" else "upper right")
    fig.suptitle(
        f"work-precision, rtol {TOLERANCES[0]:g} to {TOLERANCES[-1]:g} ({out['machine']['cpu']})", fontsize=9
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true")
    ap.add_argument("--figure", type=Path)
    ap.add_argument("--tolerances", type=float, nargs="+", default=list(TOLERANCES))
    ap.add_argument("--only", help="comma-separated peers: numbalsoda, cvode, diffrax")
    args = ap.parse_args()
    only = set(args.only.split(",")) if args.only else None
    out = {"machine": machine()}
    out["a"] = case_points("a", common.FREE, False, args.tolerances, only)
    out["b"] = case_points("b", common.COLLISION, True, args.tolerances, only)
    if args.figure:
        figure(out, args.figure)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    for key in ("a", "b"):
        print(f"case ({key}): least wall time [s] to reach each error level; peer / orelift")
        for row in out[key]["at_levels"]:
            cells = ", ".join(
                f"{k} {v:.2f}" if v is not None else f"{k} -" for k, v in row["peer_over_orelift"].items()
            )
            ore = row["least_wall_s"]["orelift"]
            print(f"  {row['level']:.0e}: orelift {ore if ore is None else f'{ore:.4f}'} s; {cells}")


if __name__ == "__main__":
    main()
