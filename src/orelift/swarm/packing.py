"""Initial positions of a swarm: random, non-overlapping, inside the pipe, in a section of length
L periodic in z, by random sequential addition (largest particles first), reproducible from the
random generator given. Random sequential addition of equal spheres jams near 38 % solids
(Widom 1966; Talbot et al. 2000); in a pipe of a few diameters the walls lower that further.
"""

from __future__ import annotations

import math

import numpy as np


def random_packing(
    radii: np.ndarray,
    pipe_radius: float,
    length: float,
    rng: np.random.Generator,
    tries_per_particle: int = 20_000,
    draw_z=None,
) -> np.ndarray:
    """Centres (N, 3), relative to the riser axis, z in [0, length), of spheres of ``radii`` that
    neither overlap each other (across the periodic ends too) nor cross the wall; ``draw_z(rng)``
    draws a trial's z (uniform by default). Raises ValueError naming the particle and the solids
    fraction when one cannot be placed."""
    radii = np.asarray(radii, dtype=float)
    n = len(radii)
    if n and radii.max() >= pipe_radius:
        raise ValueError(
            f"a particle of radius {radii.max():g} m does not fit in a pipe of radius {pipe_radius:g} m"
        )
    order = np.argsort(-radii, kind="stable")
    pos = np.empty((n, 3))
    placed = np.empty((0, 3))
    placed_r = np.empty(0)
    fraction = float((4 / 3 * np.pi * radii**3).sum() / (np.pi * pipe_radius**2 * length))
    for count, i in enumerate(order):
        r = radii[i]
        for _ in range(tries_per_particle):
            rho = (pipe_radius - r) * math.sqrt(rng.uniform())
            phi = rng.uniform(0.0, 2.0 * math.pi)
            z = rng.uniform(0.0, length) if draw_z is None else draw_z(rng)
            trial = np.array([rho * math.cos(phi), rho * math.sin(phi), z])
            d = placed - trial
            d[:, 2] -= length * np.floor(d[:, 2] / length + 0.5)
            if not np.any(np.einsum("ij,ij->i", d, d) < (placed_r + r) ** 2):
                break
        else:
            raise ValueError(
                f"particle {count + 1} of {n} (radius {r:g} m) found no free place after "
                f"{tries_per_particle} tries: {100 * fraction:.1f} % solids by volume is too dense "
                "for random placement in this pipe"
            )
        pos[i] = trial
        placed = np.vstack([placed, trial])
        placed_r = np.append(placed_r, r)
    return pos
