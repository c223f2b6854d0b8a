"""A stepper's state saved and put back (``orelift.core.integrator``): everything that a call of
``advance`` changes and the next one reads, so that a stepper put back goes on exactly as it
would have from where it was saved (the swarm redoes macro steps so, ``orelift.swarm.rollback``).

Saved: the stepper's record (``STEPPER``), the state, the first stage and the contact load at the step
start, the held force terms, the history state and modes, the counters, the open wall contact
record (those before it are closed for good), the dashpot constant p.cn (the one parameter
a step changes: the wet contact model sets it per impact), and a pending step (one run past its
stop: its start's state and stages, ``orelift.core.integrator.rewind``).
"""

from orelift._jit import kernel
from orelift.core.borrowed import record_words
from orelift.core.integrator import STEPPER, W_LOAD, W_PEND_K0, W_PEND_Y, W_STATE, WALL_RECORD

# the records' 8-byte fields (``orelift.core.borrowed.record_words``)
STEPPER_WORDS, WALL_RECORD_WORDS = STEPPER.itemsize // 8, WALL_RECORD.itemsize // 8


@kernel
def snapshot_width(work, terms, hs, hist, counters):
    """Entries of a snapshot of the stepper with these arrays (one particle's)."""
    return (
        11 * work.shape[1]
        + terms.size
        + hs.shape[0]
        + hist.size
        + STEPPER_WORDS
        + counters.shape[0]
        + WALL_RECORD_WORDS
        + 1
    )


@kernel(inline="always")
def _swap(row, at, arr, save):
    """Copy the 1-d ``arr`` into ``row[at:]`` (``save``) or back; returns the next free entry."""
    for c in range(arr.shape[0]):
        if save:
            row[at + c] = arr[c]
        else:
            arr[c] = row[at + c]
    return at + arr.shape[0]


@kernel(inline="always")
def exchange(row, save, p, work, k, terms, hs, hist, st, counters, events):
    """Save the stepper into ``row`` (``save``), or put it back from there; returns the entries
    used (``snapshot_width``)."""
    at = _swap(row, 0, record_words(st), save)  # first: a restore reads st.n_ev below
    at = _swap(row, at, work[W_STATE], save)
    at = _swap(row, at, work[W_LOAD], save)
    at = _swap(row, at, k[0], save)
    at = _swap(row, at, terms.reshape(-1), save)
    at = _swap(row, at, hs, save)
    at = _swap(row, at, hist.reshape(-1), save)
    for c in range(counters.shape[0]):
        if save:
            row[at + c] = counters[c]
        else:
            counters[c] = int(row[at + c])
    at += counters.shape[0]
    if st.touching != 0:
        _swap(row, at, record_words(events[st.n_ev - 1]), save)
    at += WALL_RECORD_WORDS
    if save:
        row[at] = p.cn
    else:
        p.cn = row[at]
    at += 1
    if st.pend_h != 0.0:  # a pending step: its start and its stages (the last row 0 is k[0] above)
        at = _swap(row, at, work[W_PEND_Y], save)
        at = _swap(row, at, work[W_PEND_K0], save)
        for s in range(1, k.shape[0]):
            at = _swap(row, at, k[s], save)
    return at
