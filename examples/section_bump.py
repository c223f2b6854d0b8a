"""Cross-scale check of the 1-D riser (docs/riser.md §4.3): a concentration wave in a long two-way
coupled section travels at the 1-D model's kinematic wave speed.

A periodic section of length L of the paper's pipe and particle (flux mode, j_m = 2 m/s, still
riser) starts with the in-situ concentration c(z) = c0 (1 + a sin(2 pi z / L)), the particles at
rest, placed by random sequential addition with z drawn from that profile. The bump's position is
the phase of the particles' first Fourier mode, phi = arg sum_k exp(2 pi i z_k / L) (a sine of the
profile gives phi = pi/2 + 2 pi s / L for a shift s); its speed is the slope of a straight line
through the unwrapped phase after the start-up. The 1-D model carries a small bump at the
kinematic wave speed f'(c0), f = c (j_m - (1 - c) w(c, j_m)) the drift flux (Wallis 1969, ch. 4;
Kynch 1952), w the slip of the closure: the swarm's own table (``orelift closure-table`` of
examples/section_closure.toml, read at A = 0) and, for contrast, Richardson-Zaki.

    python examples/section_bump.py [--out section-bump] [--closure-table closure.nc]
        [--length 4] [--concentration 0.075] [--bump 0.18] [--duration 2] [--skip 0.5]

Writes bump.json and section_bump.png into --out and prints the speeds.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from orelift.config import load_case
from orelift.riser import load_spec
from orelift.riser.closure import drift_flux
from orelift.riser.simulate import closure_of
from orelift.swarm.packing import random_packing
from orelift.swarm.simulate import simulate_swarm

FLUX = 2.0  # j_m [m/s]


def bump_positions(n: int, radius: float, pipe_radius: float, length: float, bump: float, rng) -> np.ndarray:
    """Centres (n, 3) of equal spheres (``random_packing``) with z distributed as
    1 + bump sin(2 pi z / L), drawn by the inverse CDF."""
    zs = np.linspace(0.0, length, 4097)
    k = 2.0 * math.pi / length
    cdf = (zs - bump / k * (np.cos(k * zs) - 1.0)) / length
    return random_packing(
        np.full(n, radius), pipe_radius, length, rng, draw_z=lambda r: float(np.interp(r.uniform(), cdf, zs))
    )


def bump_phase(z: np.ndarray, length: float) -> np.ndarray:
    """The unwrapped phase of the first Fourier mode of the particles' elevations (particle, time)."""
    return np.unwrap(np.angle(np.exp(2j * math.pi * z / length).sum(axis=0)))


def wave_speed(closure, c0: float, j: float, dc: float = 1e-4) -> float:
    """f'(c0) of the drift flux (central difference) [m/s]."""
    return float((drift_flux(closure, c0 + dc, j) - drift_flux(closure, c0 - dc, j)) / (2.0 * dc))


def closures(table: str | None) -> dict:
    """The 1-D model's closures at j_m: Richardson-Zaki, and the swarm's table when given."""
    out = {"richardson_zaki": closure_of(load_spec(None, {}))}
    if table:
        keys = {"closure.kind": "table", "closure.table": table}
        try:
            out["swarm_table"] = closure_of(load_spec(None, {**keys, "closure.vibration_amplitude": 0.0}))
        except ValueError:  # a table without the vibration axis
            out["swarm_table"] = closure_of(load_spec(None, keys))
    return out


def main(
    out: Path,
    length: float = 4.0,
    concentration: float = 0.075,
    bump: float = 0.18,
    duration: float = 2.0,
    skip: float = 0.5,
    table: str | None = None,
    seed: int = 1,
) -> dict:
    out.mkdir(parents=True, exist_ok=True)
    probe = load_case(None, {"swarm.length": length})
    radius, pipe_radius = probe.particle.diameter / 2.0, probe.riser.diameter / 2.0
    n = round(concentration * math.pi * pipe_radius**2 * length / (4.0 / 3.0 * math.pi * radius**3))
    c0 = n * 4.0 / 3.0 * math.pi * radius**3 / (math.pi * pipe_radius**2 * length)  # in situ, exactly
    case = load_case(
        None,
        {
            "riser.motion.amplitude": 0.0,
            "riser.motion.frequency": 1.0 / duration,  # the run is one (still) period
            "run.periods": 1,
            "flow.control": "flux",
            "flow.flux": FLUX,
            "swarm.count": n,
            "swarm.length": length,
            "swarm.samples_per_period": max(20, round(40 * duration)),
        },
    )
    positions = bump_positions(n, radius, pipe_radius, length, bump, np.random.default_rng(seed))
    t0 = time.perf_counter()
    res = simulate_swarm(case, positions)
    wall = time.perf_counter() - t0
    if not res.ok:
        raise RuntimeError(f"the section run ended with status {res.status}")
    ds = res.dataset
    t = ds["time"].to_numpy()
    z = ds["z"].to_numpy()
    phase = bump_phase(z, length)
    late = t >= skip
    k = 2.0 * math.pi / length
    speed = float(np.polyfit(t[late], phase[late], 1)[0] / k)
    particles = float(np.polyfit(t[late], z[:, late].mean(axis=0), 1)[0])
    predicted = {name: wave_speed(cl, c0, FLUX) for name, cl in closures(table).items()}
    summary = {
        "particles": n,
        "length_m": length,
        "in_situ_concentration": c0,
        "bump": bump,
        "mixture_flux_m_s": FLUX,
        "wall_s": wall,
        "bump_speed_m_s": speed,
        "mean_solids_velocity_m_s": particles,
        "kinematic_wave_speed_m_s": predicted,
        "relative_difference": {name: speed / v - 1.0 for name, v in predicted.items()},
    }
    (out / "bump.json").write_text(json.dumps(summary, indent=2) + "\n")
    fig, ax = plt.subplots(figsize=(6, 3.5))
    shift = (phase - phase[0]) / k
    ax.plot(t, shift, label="bump (first Fourier mode)")
    ax.plot(t, z.mean(axis=0) - z[:, 0].mean(), "--", label="mean particle")
    for name, v in predicted.items():
        ax.plot(t[late], shift[late][0] + v * (t[late] - t[late][0]), ":", label=f"f'(c0), {name}")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("displacement [m]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "section_bump.png", dpi=120)
    plt.close(fig)
    return summary


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, default=Path("section-bump"))
    ap.add_argument("--closure-table", default=None)
    ap.add_argument("--length", type=float, default=4.0)
    ap.add_argument("--concentration", type=float, default=0.075)
    ap.add_argument("--bump", type=float, default=0.18)
    ap.add_argument("--duration", type=float, default=2.0)
    ap.add_argument("--skip", type=float, default=0.5)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    print(
        json.dumps(
            main(a.out, a.length, a.concentration, a.bump, a.duration, a.skip, a.closure_table, a.seed),
            indent=2,
        )
    )
