"""orelift's right-hand side as a C callback (numbalsoda) and as a numba function (scikit-sundae).

Everything the callback needs travels in one float64 buffer, ``data``, whose layout is given by
the ``D_*`` offsets: the bytes of the particle and options records ``p`` and ``o`` and the motion
of ``orelift.core.params.pack`` (the callback reads the records in place, ``record_at``), the
contact flag, counters, and scratch space for the force terms and the (unused, history-off)
history state. The callback calls orelift's compiled
``force_terms`` itself, so a peer integrates exactly the equations of the compiled core.

Views made with ``numba.carray`` on the C pointers carry no reference count, so a call costs the
right-hand side and nothing else.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types
from numba.extending import intrinsic

from orelift.core.params import (
    DOMAIN_RISER,
    N_SINUSOIDS,
    N_STATE,
    N_TERMS,
    OPTIONS,
    OPTIONS_TYPE,
    PARAMS,
    PARAMS_TYPE,
)
from orelift.core.rhs import force_terms, overlap
from orelift.physics.history import N_HS

# layout of the data buffer
D_P = 0
D_M = D_P + PARAMS.itemsize // 8  # the motion array (sinusoids)
D_O = D_M + N_SINUSOIDS
D_FLAG = D_O + OPTIONS.itemsize // 8  # 1.0 while in contact (the contact force acts where the overlap is > 0)
D_NFEV = D_FLAG + 1  # right-hand-side evaluations, counted by the callback
D_STEPS = D_NFEV + 1  # accepted steps seen by the event callback (numbalsoda's DOP853 driver)
D_TMAX = D_STEPS + 1  # latest time the event callback has seen
D_EPS_END = D_TMAX + 1  # the contact phase ends at overlap = -D_EPS_END (see ``events``)
D_TERMS = D_EPS_END + 1
D_HS = D_TERMS + 3 * N_TERMS
D_SIZE = D_HS + N_HS

# the C signature numbalsoda calls: f(t, y*, dydt*, data*); its event functions have the same one
RHS_SIG = types.void(
    types.double, types.CPointer(types.double), types.CPointer(types.double), types.CPointer(types.double)
)

_NO_HISTORY = np.zeros((0, 5))


@intrinsic
def record_at(typingctx, words, record_type):
    """The record of numba type ``record_type`` whose bytes are the float64 ``words`` (a view:
    it lives as long as the buffer)."""
    record = record_type.instance_type

    def codegen(context, builder, signature, args):
        data = context.make_array(signature.args[0])(context, builder, args[0]).data
        return builder.bitcast(data, context.get_value_type(record))

    return record(words, record_type), codegen


@nb.njit(inline="always")
def _records(data):
    """(p, o) read in place from the data buffer."""
    return record_at(data[D_P:D_M], PARAMS_TYPE), record_at(data[D_O:D_FLAG], OPTIONS_TYPE)


# The compiled functions below are not cached on disk: numba would not notice a change in the
# orelift kernels they call, and would run a stale copy.


def make_data(
    p: np.ndarray, o: np.ndarray, motion: np.ndarray, in_contact: bool = False, eps_end: float = 0.0
) -> np.ndarray:
    """The data buffer for packed parameters ``p``, options ``o`` and a sinusoidal ``motion``
    (history force off)."""
    if o["history"]:
        raise NotImplementedError("the peer right-hand side has no history force (forces.history = false)")
    if o["domain"] != DOMAIN_RISER:
        raise NotImplementedError("the peer benchmark is the riser domain")
    data = np.zeros(D_SIZE)
    data[D_P:D_M] = np.array([p]).view(np.float64)
    data[D_M:D_O] = motion
    data[D_O:D_FLAG] = np.array([o]).view(np.float64)
    data[D_FLAG] = 1.0 if in_contact else 0.0
    data[D_EPS_END] = eps_end
    data[D_TMAX] = -np.inf
    return data


@nb.njit(error_model="numpy")
def rhs(t, y, dydt, data):
    """dy/dt = f(t, y) by ``orelift.core.rhs.force_terms``; counts the call in data[D_NFEV]."""
    terms = data[D_TERMS:D_HS].reshape((N_TERMS, 3))
    data[D_NFEV] += 1.0
    p, o = _records(data)
    force_terms(
        t,
        y,
        p,
        o,
        data[D_M:D_O],
        data[D_FLAG] != 0.0,
        terms,
        dydt,
        _NO_HISTORY,
        data[D_HS:D_SIZE],
    )


@nb.njit(error_model="numpy")
def rhs_terms(t, y, data, terms, dydt):
    """Force terms (N_TERMS x 3, N) and dy/dt, as ``force_terms`` fills them (for tests)."""
    p, o = _records(data)
    force_terms(
        t,
        y,
        p,
        o,
        data[D_M:D_O],
        data[D_FLAG] != 0.0,
        terms,
        dydt,
        _NO_HISTORY,
        data[D_HS:D_SIZE],
    )


@nb.njit(error_model="numpy")
def events(t, y, g, data):
    """The contact event: g[0] = overlap (upward crossing: contact start) in free flight; in
    contact g[0] = -(overlap + eps_end) (upward crossing: contact end). The end is put eps_end
    outside the wall so that a solver whose root finder lands a little inside it at the start does
    not end the contact at once; the physics is unchanged, since the contact force acts only
    where the overlap is positive. Counts accepted steps of a solver that calls it once per step
    at increasing times (numbalsoda's DOP853 driver; its root finder calls it at earlier times)."""
    if t > data[D_TMAX]:
        data[D_TMAX] = t
        data[D_STEPS] += 1.0
    p, o = _records(data)
    d = overlap(t, y, p, o, data[D_M:D_O])
    g[0] = -(d + data[D_EPS_END]) if data[D_FLAG] != 0.0 else d


@nb.cfunc(RHS_SIG, error_model="numpy")
def rhs_cfunc(t, y_ptr, dydt_ptr, data_ptr):
    rhs(t, nb.carray(y_ptr, (N_STATE,)), nb.carray(dydt_ptr, (N_STATE,)), nb.carray(data_ptr, (D_SIZE,)))


@nb.cfunc(RHS_SIG, error_model="numpy")
def events_cfunc(t, y_ptr, g_ptr, data_ptr):
    events(t, nb.carray(y_ptr, (N_STATE,)), nb.carray(g_ptr, (1,)), nb.carray(data_ptr, (D_SIZE,)))


@nb.njit(error_model="numpy")
def rhs_userdata(t, y, dydt, userdata):
    """``rhs`` with the data buffer wrapped in a 1-tuple: scikit-sundae tests its userdata for
    truth, which an array refuses."""
    rhs(t, y, dydt, userdata[0])


@nb.njit(error_model="numpy")
def events_userdata(t, y, g, userdata):
    events(t, y, g, userdata[0])
