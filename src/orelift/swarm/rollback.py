"""The particles' stepper state saved at a macro step's start and put back (docs/model.md §7.1):
a group whose macro step must be redone (a contact with another group found at its end, or a
full contact record) restarts from exactly where it began, so the redone step is the step it
would have been.

Saved per particle: its stepper (``orelift.core.snapshot``), its count of pair contact records
and those records from the first one still open on.
"""

import numpy as np

from orelift._jit import kernel
from orelift.core.borrowed import borrowed
from orelift.core.snapshot import exchange
from orelift.core.snapshot import snapshot_width as stepper_width


@kernel
def snapshot_width(swarm):
    """Entries of one particle's saved row (the pair records are kept apart)."""
    s = swarm
    return stepper_width(s.work[0], s.terms[0], s.hs[0], s.hist[0], s.counters[0]) + 1


@kernel(inline="always")
def _exchange(i, row, save, swarm):
    """Particle i's stepper (``orelift.core.snapshot``) and its count of pair records into
    ``row`` (``save``) or back."""
    s = swarm
    at = exchange(
        row,
        save,
        borrowed(s.p_all)[i],
        borrowed(s.work)[i],
        borrowed(s.k)[i],
        borrowed(s.terms)[i],
        borrowed(s.hs)[i],
        borrowed(s.hist)[i],
        borrowed(s.st)[i],
        borrowed(s.counters)[i],
        borrowed(s.events)[i],
    )
    if save:
        row[at] = s.n_pair_events[i]
    else:
        s.n_pair_events[i] = int(row[at])


@kernel
def pair_rows_first(open_from, n_pair_events):
    """Where each particle's saved pair records begin in the shared buffer (one more entry: the total)."""
    n = open_from.shape[0]
    first = np.zeros(n + 1, dtype=np.int64)
    for i in range(n):
        first[i + 1] = first[i] + n_pair_events[i] - open_from[i]
    return first


@kernel(inline="always")
def save(i, row, pair_rows, pair_first, swarm):
    """Keep particle i's stepper state in ``row`` and its pair records from ``open_from[i]`` on
    in ``pair_rows[pair_first[i]:pair_first[i + 1]]`` (``swarm``: ``orelift.swarm.state.Swarm``)."""
    _exchange(i, row, True, swarm)
    for r in range(pair_first[i + 1] - pair_first[i]):
        pair_rows[pair_first[i] + r] = swarm.pair_events[i, swarm.open_from[i] + r]


@kernel(inline="always")
def restore(i, row, pair_rows, pair_first, swarm):
    """Put particle i back as ``save`` kept it; the samples it wrote since are cleared."""
    i_out = swarm.st[i].i_out
    _exchange(i, row, False, swarm)
    swarm.samples[i, swarm.st[i].i_out : i_out] = np.nan
    for r in range(pair_first[i + 1] - pair_first[i]):
        swarm.pair_events[i, swarm.open_from[i] + r] = pair_rows[pair_first[i] + r]
