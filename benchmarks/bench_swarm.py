"""Cost of the swarm against the single particle, measured in one run on all cores.

    python benchmarks/bench_swarm.py [--counts 1 50 200 500 2000] [--periods 10]
        [--impact-step dormand_prince] [--contact-steps 100] [--json]

The paper's particle (d = 0.015 m, beta = 2) in a 1 m periodic section of the riser (D = 0.1 m),
f D/U = 0.15, A/D = 1, for ``--periods`` periods; above 500 particles the section grows to keep
500 per metre (11 % solids: 2000 particles in 1 m would be 45 %, beyond random placement). The
fluid forces are held through the contact steps (``solver.contact_fluid_forces = "held"``;
``--every-stage`` evaluates them at every stage). Each run steps its impacts as its case does by
default, a swarm by the multirate step at t_c/30, one particle by Dormand-Prince at t_c/100;
``--impact-step`` and ``--contact-steps`` set solver.impact_step and solver.contact_steps (t_c/N)
for every run, the single particle's too. Per count: integration wall time
(``SwarmResult.timing["integrate_s"]``, warm: the kernel is compiled by a first small run),
particle-steps (every accepted step of every particle, in its own stepper or its group's),
particle-steps per second and per core, wall and pair contacts resolved (and those redone for a
contact between groups), and the cost per particle and period relative to the single-particle
core (``orelift.simulate``, the median of three runs just before the row and three just after:
the box drifts within a run), also against the single particle stepping its impacts as the
swarm does, and the
free-flight steps (those outside a wall or pair contact) per particle and period relative to the single
particle's: where the swarm's cost beyond its contacts is. With 50,
500 and 2000 among the counts, 50 and 200 particles also run at 11 % (0.1 and 0.4 m sections):
the growth from 50 to 2000 at a fixed solids fraction. The anchor beside the steps per core: a
LAMMPS granular chute flow runs about 2e7 particle-steps/s/core with simple Hooke contacts and no
fluid (LAMMPS benchmarks page, "chute"). With 500 among the counts, the two-way coupled section
(``flow.control = "flux"``, j_m the velocity mode's bulk velocity) runs at N = 500 too, by turns
with the velocity mode (``--flux-repeats`` pairs), and its cost is given against it.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics

import numba

from orelift.config import load_case
from orelift.core.params import bulk_velocity
from orelift.simulate import simulate
from orelift.swarm.simulate import simulate_swarm

LAMMPS_CHUTE = 2e7  # particle-steps / s / core
BASE = {"riser.motion.frequency": 1.5, "riser.motion.amplitude": 0.1, "swarm.length": 1.0}


SETTINGS: dict = {}  # the solver settings of every run (``--impact-step``, ``--contact-steps``)
SINGLES: dict = {}  # the single-particle cases timed beside every row: its defaults, stepped as the swarm
SINGLE_REPEATS = 3  # runs of each just before a row and just after


def single_runs() -> dict[str, list[float]]:
    """SINGLE_REPEATS timed runs of each case in SINGLES."""
    return {
        name: [simulate(c).timing["integrate_s"] for _ in range(SINGLE_REPEATS)]
        for name, c in SINGLES.items()
    }


def run(
    count: int, periods: float, fluid: str, length: float | None = None, flux: float | None = None
) -> dict:
    flow = {} if flux is None else {"flow.control": "flux", "flow.flux": flux}
    case = load_case(
        None,
        {
            **BASE,
            **SETTINGS,
            "swarm.count": count,
            "run.periods": periods,
            "swarm.length": length or max(1.0, count / 500),
            "solver.contact_fluid_forces": fluid,
            **flow,
        },
    )
    before = single_runs()
    res = simulate_swarm(case)
    after = single_runs()
    single, alike = (statistics.median(before[k] + after[k]) / periods for k in ("lone", "alike"))
    t = res.timing
    cores = numba.get_num_threads()
    cost = t["integrate_s"] / count / periods
    return {
        "particles": count,
        "status": res.status,
        "solids_fraction": res.metrics["solids_fraction"] if res.metrics else None,
        "wall_s": t["integrate_s"],
        "particle_steps": t["particle_steps"],
        "contact_steps": t["contact_steps"],
        "rhs_evaluations": t["rhs_evaluations"],
        "free_flight_steps_per_particle_period": (t["particle_steps"] - t["contact_steps"]) / count / periods,
        "particle_steps_per_s": t["particle_steps"] / t["integrate_s"],
        "particle_steps_per_s_per_core": t["particle_steps"] / t["integrate_s"] / cores,
        "section_length_m": case.swarm.length,
        "steps_in_groups_share": t["particle_steps_in_groups"] / t["particle_steps"],
        "wall_contacts": t["wall_contacts"],
        "pair_contacts": t["pair_contacts"],
        "macro_steps": t["macro_steps"],
        "largest_group": t["largest_group"],
        "missed_contacts": t["missed_contacts"],
        "redone_contacts": t["redone_contacts"],
        "cost_per_particle_period_s": cost,
        "single_particle_core_s_per_period": single,
        "single_particle_stepped_alike_s_per_period": alike,
        "cost_relative_to_single": cost / single,
        "cost_relative_to_single_stepped_alike": cost / alike,
        "transport_velocity_over_U": res.metrics["transport_velocity_over_U"] if res.metrics else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--counts", type=int, nargs="+", default=[1, 50, 200, 500, 2000])
    ap.add_argument("--periods", type=float, default=10.0)
    ap.add_argument(
        "--every-stage", action="store_true", help="fluid forces at every stage of a contact step"
    )
    ap.add_argument(
        "--flux-repeats", type=int, default=1, help="pairs of N = 500 runs, velocity and flux mode (0: none)"
    )
    ap.add_argument(
        "--impact-step",
        choices=["dormand_prince", "verlet"],
        help="solver.impact_step (default: each case's)",
    )
    ap.add_argument("--contact-steps", type=int, help="solver.contact_steps, t_c/N (default: each case's)")
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    fluid = "every_stage" if args.every_stage else "held"
    for key, value in (
        ("solver.impact_step", args.impact_step),
        ("solver.contact_steps", args.contact_steps),
    ):
        if value is not None:
            SETTINGS[key] = value
    lone = load_case(None, {**BASE, **SETTINGS, "run.periods": args.periods})
    swarm_case = load_case(None, {**BASE, **SETTINGS, "swarm.count": 2})
    stepping = {
        "solver.impact_step": swarm_case.impact_step,
        "solver.contact_steps": swarm_case.contact_steps,
    }
    alike = load_case(None, {**BASE, **SETTINGS, **stepping, "run.periods": args.periods})  # as the swarm
    SINGLES.update(lone=lone, alike=alike)
    lone_timing = simulate(lone).timing  # warm
    simulate(alike)
    run(2, 1.0, fluid)  # compile (or load) the kernels
    lone_free = (lone_timing["steps"] - lone_timing["contact_steps"]) / args.periods
    rows = [run(n, args.periods, fluid) for n in sorted(set([1] + args.counts))]
    by_n = {r["particles"]: r for r in rows}
    fixed = []  # at the 11 % of N = 500 and 2000: 50 and 200 particles in 0.1 and 0.4 m
    if 50 in by_n and 500 in by_n and 2000 in by_n:
        fixed = [run(n, args.periods, fluid, n / 500) for n in (50, 200)] + [by_n[500], by_n[2000]]
    flux_mode = None
    # the two-way coupled section against the prescribed profile, by turns
    if 500 in by_n and args.flux_repeats > 0:
        j_m = bulk_velocity(lone)
        velocity_s, flux_s = [by_n[500]["wall_s"]], []
        for k in range(args.flux_repeats):
            if k:
                velocity_s.append(run(500, args.periods, fluid)["wall_s"])
            flux_row = run(500, args.periods, fluid, flux=j_m)
            flux_s.append(flux_row["wall_s"])
        flux_mode = {
            "mixture_flux": j_m,
            "velocity_s": velocity_s,
            "flux_s": flux_s,
            "ratio": statistics.median(flux_s) / statistics.median(velocity_s),
            "particle_steps_ratio": flux_row["particle_steps"] / by_n[500]["particle_steps"],
        }
    single = statistics.median(r["single_particle_core_s_per_period"] for r in rows)
    single_alike = statistics.median(r["single_particle_stepped_alike_s_per_period"] for r in rows)
    for r in rows + fixed:
        r["free_flight_steps_relative_to_single"] = r["free_flight_steps_per_particle_period"] / lone_free
    growth = None
    if fixed:  # T(2000)/T(50) against N log N's 40 ln 2000 / ln 50
        growth = {
            "time_ratio_2000_over_50": by_n[2000]["wall_s"] / by_n[50]["wall_s"],
            "time_ratio_2000_over_50_at_11_percent": by_n[2000]["wall_s"] / fixed[0]["wall_s"],
            "n_log_n_ratio": 40 * math.log(2000) / math.log(50),
        }
    report = {
        "machine_cores": numba.get_num_threads(),
        "periods": args.periods,
        "contact_fluid_forces": fluid,
        "impact_step": {"swarm": swarm_case.impact_step, "single": lone.impact_step},
        "contact_steps": {"swarm": swarm_case.contact_steps, "single": lone.contact_steps},
        "single_particle_core_s_per_period": single,  # the median over the rows
        "single_particle_stepped_alike_s_per_period": single_alike,
        "single_particle_free_flight_steps_per_period": lone_free,
        "rows": rows,
        "growth": growth,
        "rows_at_11_percent": fixed,
        "flux_mode_at_500": flux_mode,
        "lammps_chute_particle_steps_per_s_per_core": LAMMPS_CHUTE,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return
    print(
        f"single-particle core: {1e3 * single:.2f} ms per period, impacts by {lone.impact_step} at "
        f"t_c/{lone.contact_steps} ({1e3 * single_alike:.2f} ms stepped as the swarm, by "
        f"{swarm_case.impact_step} at t_c/{swarm_case.contact_steps}); fluid forces in contact steps: {fluid}"
    )
    print(
        f"{'N':>6} {'phi':>6} {'wall s':>8} {'steps/s/core':>13} {'in groups':>9} {'wall c.':>8} {'pair c.':>8} "
        f"{'cost/single':>11} {'alike':>6} {'free/single':>11}"
    )
    for r in rows:
        print(
            f"{r['particles']:>6} {r['solids_fraction'] or 0:>6.3f} {r['wall_s']:>8.2f} "
            f"{r['particle_steps_per_s_per_core']:>13.3g} {r['steps_in_groups_share']:>9.2f} {r['wall_contacts']:>8} "
            f"{r['pair_contacts']:>8} {r['cost_relative_to_single']:>11.2f} "
            f"{r['cost_relative_to_single_stepped_alike']:>6.1f} "
            f"{r['free_flight_steps_relative_to_single']:>11.1f}"
        )
    if growth:
        print(
            f"T(2000)/T(50) = {growth['time_ratio_2000_over_50']:.1f}, at 11 % solids "
            f"{growth['time_ratio_2000_over_50_at_11_percent']:.1f} (N log N: {growth['n_log_n_ratio']:.1f})"
        )
    if flux_mode:
        print(
            f"N = 500, flow.control = 'flux' (j_m = {flux_mode['mixture_flux']:.4g} m/s): "
            f"{flux_mode['ratio']:.3f} x the velocity mode's wall time "
            f"(particle-steps {flux_mode['particle_steps_ratio']:.3f} x)"
        )
    print(
        f"anchor: LAMMPS granular chute ~{LAMMPS_CHUTE:.0e} particle-steps/s/core (Hooke contacts, no fluid)"
    )


if __name__ == "__main__":
    main()
