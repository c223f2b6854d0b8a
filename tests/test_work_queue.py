"""The work queue of the swarm's groups (``orelift.swarm.work_queue``)."""

import numba
import numpy as np
from numba import prange

from orelift.swarm.work_queue import take_next


@numba.njit(parallel=True)
def _take_all(n_work, lanes, taken_by, counter):
    for _ in prange(lanes):
        while True:
            r = take_next(counter)
            if r >= n_work:
                break
            taken_by[r] += 1


def test_every_piece_of_work_is_taken_exactly_once():
    """However many threads race for it, each index is handed out once, and the counter ends one
    past the work for each lane that found it empty."""
    taken_by = np.zeros(100_000, dtype=np.int64)
    lanes = 2 * numba.get_num_threads()
    counter = np.zeros(1, dtype=np.int64)
    _take_all(taken_by.shape[0], lanes, taken_by, counter)
    assert counter[0] == taken_by.shape[0] + lanes
    assert (taken_by == 1).all()
