"""The cell-list neighbour search finds exactly the pairs that brute force finds: random
polydisperse configurations in the pipe, across the periodic ends, on short sections too; a list
found with a larger skin gives the same pairs, in the same order, until the particles have
drifted apart by the difference."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from orelift.swarm.neighbours import brute_force_pairs, largest_drift, neighbour_pairs, pairs_within

R = 0.05  # pipe radius


@st.composite
def configurations(draw):
    n = draw(st.integers(0, 80))
    seed = draw(st.integers(0, 2**32 - 1))
    r_max = draw(st.floats(0.001, 0.012))
    skin = draw(st.floats(0.0, 0.004))
    cutoff = 2 * r_max + skin
    length = draw(st.floats(2.05 * cutoff, 0.6))
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.2, 1.0, n) * r_max
    rho = (R - radii) * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * np.pi, n)
    z = rng.uniform(0, length, n)
    crowd = rng.uniform(size=n) < 0.3  # some next to the periodic ends
    z[crowd] = np.where(rng.uniform(size=crowd.sum()) < 0.5, 0.0, length) + rng.normal(0, r_max, crowd.sum())
    return np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z]), radii, length, skin


@settings(max_examples=300, deadline=None)
@given(configurations())
def test_cell_lists_find_exactly_the_brute_force_pairs(config):
    pos, radii, length, skin = config
    got = neighbour_pairs(pos, radii, R, length, skin)
    expected = brute_force_pairs(pos, radii, length, skin)
    assert {tuple(p) for p in got} == {tuple(p) for p in expected}
    assert len(got) == len(expected)  # no pair twice


def test_a_pair_across_the_periodic_end_is_found_once():
    pos = np.array([[0.0, 0.0, 0.001], [0.0, 0.0, 0.299], [0.02, 0.0, 0.15]])
    radii = np.full(3, 0.0015)
    got = neighbour_pairs(pos, radii, R, 0.3, 0.0)
    assert got.tolist() == [[0, 1]]  # 2 mm apart through the end, 3 mm of touching reach


@settings(max_examples=200, deadline=None)
@given(configurations(), st.floats(0.0, 0.003), st.integers(0, 2**32 - 1))
def test_a_neighbour_list_holds_every_pair_until_the_particles_drift_apart(config, margin, seed):
    """Listed with ``skin + margin``, then moved all alike (across the periodic end too) and each
    by its own drift: while twice the largest drift stays under the margin, the list's pairs
    within ``skin`` are exactly the cell search's, in its order."""
    pos, radii, length, skin = config
    if 2 * (2 * radii.max(initial=0) + skin + margin) >= length:
        return  # the section too short for the listing skin
    listed = neighbour_pairs(pos, radii, R, length, skin + margin)
    rng = np.random.default_rng(seed)
    drift = rng.normal(0, 1, pos.shape) * rng.uniform(0, 0.5 * margin / 3, (len(pos), 1))
    moved = pos + drift + rng.uniform(-length, length, 3) * [0.0, 0.0, 1.0]
    moved[:, 2] -= length * np.floor(moved[:, 2] / length)
    if len(pos) == 0 or 2 * largest_drift(moved, pos, length) >= margin:
        return
    np.testing.assert_array_equal(
        pairs_within(listed, moved, radii, length, skin), neighbour_pairs(moved, radii, R, length, skin)
    )


def test_the_drift_is_measured_from_the_common_motion():
    pos = np.array([[0.0, 0.0, 0.05], [0.01, 0.0, 0.25], [0.0, 0.02, 0.28]])
    shifted = pos + [0.001, 0.0, 0.1]
    shifted[:, 2] -= 0.3 * np.floor(shifted[:, 2] / 0.3)  # the last two across the periodic end
    assert largest_drift(shifted, pos, 0.3) < 1e-15
    shifted[0, 0] += 0.003  # one moves 3 mm: 2 mm from the mean of the three, the others 1 mm
    assert largest_drift(shifted, pos, 0.3) == pytest.approx(0.002, abs=1e-15)
