"""The contact record that a wall contact (``orelift.core.integrator``) and a contact of two
particles (``orelift.swarm.cluster``) share: a numba structured record, opened where the contact
starts, stepped on every accepted step taken inside it, closed where it ends. The wall and the
pair records add their own fields after these (``WALL_RECORD``, ``PAIR_RECORD``); every field is
float64, so that a table of records is also a float table (``as_rows``).
"""

import numpy as np

from orelift._jit import kernel
from orelift.core.borrowed import record_words

RECORD_FIELDS = [
    ("t_start", np.float64),  # contact start
    ("t_end", np.float64),  # contact end (NaN while open)
    ("vn_in", np.float64),  # normal approach speed
    ("vt_in", np.float64),  # tangential speed at the start
    ("vn_out", np.float64),  # normal separation speed at the end
    ("vt_out", np.float64),  # tangential speed at the end
    ("max_overlap", np.float64),  # the largest overlap at step ends
    ("t_hertz", np.float64),  # the Hertz contact time at the approach speed
    ("steps", np.float64),  # accepted steps taken inside the contact
    # the largest step taken in the impact (its first SUSTAINED_CONTACT Hertz times), the
    # evidence that the impact was resolved
    ("h_max", np.float64),
    ("impulse", np.float64, (3,)),  # impulse of the contact force over the contact [N s]
]


def as_rows(records: np.ndarray) -> np.ndarray:
    """A table of records (the last axis) as float rows of their fields in order, a view."""
    return records.view(np.float64).reshape(*records.shape, -1)


def as_records(rows: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """Float rows (``as_rows``) as a table of records of ``dtype``, a view."""
    return np.ascontiguousarray(rows).view(dtype).reshape(rows.shape[:-1])


# a contact older than this many Hertz times t_c is sustained (resting or sliding): the impact is
# over, and the step is left to the error control instead of t_c/N
SUSTAINED_CONTACT = 4.0


@kernel(inline="always")
def record_open(ev, t, vn, vt, t_hertz):
    """Start the record ``ev`` at time t with normal approach speed vn, tangential speed vt and
    the Hertz contact time at that speed; the fields of its kind NaN until set."""
    record_words(ev)[:] = np.nan
    ev.t_start = t
    ev.vn_in = vn
    ev.vt_in = vt
    ev.t_hertz = t_hertz
    ev.max_overlap = 0.0
    ev.steps = 0.0
    ev.h_max = 0.0
    ev.impulse[:] = 0.0


@kernel(inline="always")
def in_impact(ev, t):
    """Whether a step from t inside the contact ``ev`` is still in its impact (stepped at t_c/N)."""
    return t - ev.t_start <= SUSTAINED_CONTACT * ev.t_hertz


@kernel(inline="always")
def record_step(ev, h, overlap_end, impulse, impact):
    """An accepted step of length h taken inside the contact: the overlap at its end, the
    impulse (3 entries) the contact force gave over it, and in the impact the largest step."""
    ev.steps += 1.0
    if impact:
        ev.h_max = max(ev.h_max, h)
    ev.max_overlap = max(ev.max_overlap, overlap_end)
    for i in range(3):
        ev.impulse[i] += impulse[i]


@kernel(inline="always")
def record_close(ev, t, vn, vt):
    """End the record at time t, where the normal speed towards the contact is vn (the rebound
    speed -vn) and the tangential speed vt."""
    ev.t_end = t
    ev.vn_out = -vn
    ev.vt_out = vt
