"""Neighbour search for particle-particle contacts: cell lists over the riser's cross-section and
a section of length L that is periodic in z (a particle near the top sees those near the bottom),
O(N) per call (Allen & Tildesley, Computer Simulation of Liquids, 2nd ed., §5.3).

A pair is a neighbour when the gap between the two surfaces, with the z distance taken to the
nearest periodic image, is at most ``skin``. A list found with a larger skin holds every pair
within ``skin`` until the particles have drifted apart by the difference (a Verlet list, ibid.
§5.3.1): ``pairs_within`` reads them from it, ``largest_drift`` says when it must be found anew.
"""

import math

import numpy as np

from orelift._jit import kernel


@kernel
def image_dz(dz, length):
    """The z separation to the nearest periodic image."""
    return dz - length * math.floor(dz / length + 0.5)


@kernel
def _cell_layout(half_width, length, cutoff):
    """Cells per side across the section and along z, each at least ``cutoff`` wide."""
    n_xy = max(1, int(2.0 * half_width / cutoff))
    n_z = max(1, int(length / cutoff))
    return n_xy, n_z


@kernel
def _cell_of(x, y, z, half_width, length, n_xy, n_z):
    ix = min(n_xy - 1, max(0, int((x + half_width) / (2.0 * half_width) * n_xy)))
    iy = min(n_xy - 1, max(0, int((y + half_width) / (2.0 * half_width) * n_xy)))
    iz = int((z - length * math.floor(z / length)) / length * n_z) % n_z
    return ix, iy, iz


@kernel(inline="always")
def _in_reach(pos, radii, i, j, length, skin):
    """Whether the surfaces of i and j are at most ``skin`` apart."""
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    dz = image_dz(pos[j, 2] - pos[i, 2], length)
    reach = radii[i] + radii[j] + skin
    return dx * dx + dy * dy + dz * dz <= reach * reach


@kernel
def neighbour_pairs(pos, radii, half_width, length, skin):
    """Pairs (i, j), i < j, whose surfaces are at most ``skin`` apart (z periodic with period
    ``length``), as an (M, 2) array sorted by i then j. ``pos`` (N, 3) holds the centres relative
    to the riser axis, inside the square |x|, |y| <= ``half_width`` (the pipe radius); the section
    needs length > 2 (2 max(radii) + skin) for the nearest image to be the only one in reach."""
    n = pos.shape[0]
    if n < 2:
        return np.zeros((0, 2), dtype=np.int64)
    cutoff = 2.0 * radii.max() + skin
    n_xy, n_z = _cell_layout(half_width, length, cutoff)
    head = -np.ones(n_xy * n_xy * n_z, dtype=np.int64)
    nxt = -np.ones(n, dtype=np.int64)
    cell = np.empty((n, 3), dtype=np.int64)
    for i in range(n):
        ix, iy, iz = _cell_of(pos[i, 0], pos[i, 1], pos[i, 2], half_width, length, n_xy, n_z)
        cell[i, 0], cell[i, 1], cell[i, 2] = ix, iy, iz
        c = (iz * n_xy + iy) * n_xy + ix
        nxt[i] = head[c]
        head[c] = i
    # the distinct z cells within reach: three, or all of them when there are fewer
    reach_z = np.array([-1, 0, 1]) if n_z >= 3 else np.arange(n_z)
    found = np.zeros((0, 2), dtype=np.int64)
    for sweep in range(2):  # count, then fill
        m = 0
        for i in range(n):
            for oz in reach_z:
                jz = (cell[i, 2] + oz) % n_z if n_z >= 3 else oz
                for jy in range(max(0, cell[i, 1] - 1), min(n_xy, cell[i, 1] + 2)):
                    for jx in range(max(0, cell[i, 0] - 1), min(n_xy, cell[i, 0] + 2)):
                        j = head[(jz * n_xy + jy) * n_xy + jx]
                        while j >= 0:
                            if j > i:
                                if _in_reach(pos, radii, i, j, length, skin):
                                    if sweep == 1:
                                        found[m, 0] = i
                                        found[m, 1] = j
                                    m += 1
                            j = nxt[j]
        if sweep == 0:
            found = np.empty((m, 2), dtype=np.int64)
    order = np.argsort(found[:, 0] * n + found[:, 1])
    return found[order]


@kernel
def pairs_within(pairs, pos, radii, length, skin):
    """Those of ``pairs`` whose surfaces are at most ``skin`` apart, as ``neighbour_pairs`` finds
    them (and in its order, where ``pairs`` came from it)."""
    keep = np.empty(pairs.shape[0], dtype=np.bool_)
    for q in range(pairs.shape[0]):
        keep[q] = _in_reach(pos, radii, pairs[q, 0], pairs[q, 1], length, skin)
    return pairs[keep]


@kernel
def largest_drift(pos, listed_pos, length):
    """The largest displacement of a particle from ``listed_pos`` to ``pos`` less the particles'
    mean displacement (z to the nearest image): no pair's separation has changed by more than
    twice it."""
    n = pos.shape[0]
    d = np.empty((n, 3))
    mean = np.zeros(3)
    for i in range(n):
        d[i, 0] = pos[i, 0] - listed_pos[i, 0]
        d[i, 1] = pos[i, 1] - listed_pos[i, 1]
        d[i, 2] = image_dz(pos[i, 2] - listed_pos[i, 2], length)
        for c in range(3):
            mean[c] += d[i, c] / n
    largest = 0.0
    for i in range(n):
        largest = max(
            largest, math.sqrt((d[i, 0] - mean[0]) ** 2 + (d[i, 1] - mean[1]) ** 2 + (d[i, 2] - mean[2]) ** 2)
        )
    return largest


def brute_force_pairs(pos: np.ndarray, radii: np.ndarray, length: float, skin: float) -> np.ndarray:
    """The same pairs by testing all N(N-1)/2 of them (the reference of the tests)."""
    i, j = np.triu_indices(len(pos), k=1)
    d = pos[j] - pos[i]
    d[:, 2] -= length * np.floor(d[:, 2] / length + 0.5)
    keep = np.einsum("ij,ij->i", d, d) <= (radii[i] + radii[j] + skin) ** 2
    return np.column_stack([i[keep], j[keep]]).astype(np.int64)
