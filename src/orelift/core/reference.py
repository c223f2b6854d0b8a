"""Reference integration of the same equations with ``scipy.integrate.solve_ivp`` (RK45).

Slow and plain on purpose: free flight runs until the contact-start event, the contact runs with
``max_step`` = t_c/N (or the paper's fine step) until the contact-end event, and so on. It fills
the same arrays as ``orelift.core.integrator.integrate``, so every later stage is shared.
Used by the tests to cross-check the compiled core and by the benchmarks as the baseline.
"""

import numpy as np
from scipy.integrate import solve_ivp

from orelift.core import integrator as ig
from orelift.core import status
from orelift.core.params import (
    N_STATE,
    N_TERMS,
    S_SPIN,
)
from orelift.core.rhs import force_terms, overlap
from orelift.physics.history import N_HS


def integrate_reference(y0, t_end, p, o, motion, t_out, samples, events, counters, hist, y_final):
    """Same contract as the compiled ``integrate``: returns (status code, n_events, final time).
    The history force is not available here (its reference is the exact solutions)."""
    if o["history"]:
        raise NotImplementedError("the scipy backend has no history force; use the compiled backend")
    terms = np.zeros((N_TERMS, 3))
    no_hist, hs = np.zeros((0, 5)), np.zeros(N_HS)
    p = p.copy()  # the wet contact model sets the dashpot constant at each impact
    margin = o["contact_margin"] * p["dp"]
    fixed = bool(o["fixed_contact_step"])

    def rhs(in_contact):
        def f(t, y):
            dydt = np.empty_like(y)
            force_terms(t, y, p, o, motion, in_contact, terms, dydt, no_hist, hs)
            return dydt

        return f

    def gap(offset, direction):
        def g(t, y):
            return overlap(t, y, p, o, motion) + offset

        g.terminal = True
        g.direction = direction
        return g

    t, y = 0.0, np.array(y0, dtype=float)
    in_phase = False
    n_ev, i_out = 0, 0
    counters[:] = 0
    h_contact = o["h_free"]

    def start_record(ts, ys):
        nonlocal n_ev, h_contact
        h_contact = ig.open_record(events[n_ev], ts, ys, p, o, motion)
        events["impulse"][n_ev] = np.nan  # solve_ivp gives no stage forces
        n_ev += 1

    def end_record(te, ye):
        ig.close_record(events[n_ev - 1], te, ye, p, o, motion)

    if o["contact"] and overlap(t, y, p, o, motion) + margin >= 0.0:  # released on (or in) the wall
        in_phase = True
        if overlap(t, y, p, o, motion) >= 0.0:
            start_record(t, y)

    while t < t_end:
        if not in_phase:
            evs = [gap(margin, 1.0)] if o["contact"] else []
            max_step = o["h_free"]
        else:
            # paper mode: watch the start/end of the actual contact and leave at overlap = -margin
            evs = [gap(0.0, -1.0)] if margin == 0.0 else [gap(0.0, 1.0), gap(0.0, -1.0), gap(margin, -1.0)]
            if margin > 0.0:
                evs[0].terminal = evs[1].terminal = False
            max_step = o["h_contact_fixed"] if fixed else h_contact
        sol = solve_ivp(
            rhs(in_phase),
            (t, t_end),
            y,
            method="RK45",
            rtol=o["rtol"],
            atol=o["atol"],
            max_step=max_step,
            first_step=min(max_step, t_end - t),
            events=evs,
            dense_output=True,
        )
        counters[ig.C_RHS] += sol.nfev
        counters[ig.C_STEPS] += len(sol.t) - 1
        if in_phase:
            counters[ig.C_CONTACT_STEPS] += len(sol.t) - 1
        if sol.status == -1:
            y_final[:] = sol.y[:, -1]
            return status.STEP_SIZE_UNDERFLOW, n_ev, t
        t_seg = sol.t[-1]
        while i_out < len(t_out) and t_out[i_out] <= t_seg:
            state = sol.sol(t_out[i_out])
            samples[i_out, :] = 0.0
            samples[i_out, :N_STATE] = state[:N_STATE]
            samples[i_out, S_SPIN : S_SPIN + len(state) - N_STATE] = state[N_STATE:]
            i_out += 1

        if in_phase and margin > 0.0:
            for ts, ys in zip(sol.t_events[0], sol.y_events[0]):
                if n_ev >= len(events):
                    return status.EVENT_OVERFLOW, n_ev, ts
                start_record(ts, ys)
                ends = sol.t_events[1][sol.t_events[1] > ts]
                if len(ends):
                    end_record(ends[0], sol.sol(ends[0]))
        if in_phase and n_ev > 0:
            ev = events[n_ev - 1]
            d = np.array([overlap(ti, yi, p, o, motion) for ti, yi in zip(sol.t, sol.y.T)])
            inside = d > 0
            ev["steps"] += np.count_nonzero(inside)
            ev["max_overlap"] = max(ev["max_overlap"], d.max(initial=0.0))
            ev["h_max"] = max(ev["h_max"], np.diff(sol.t).max(initial=0.0))
            if d.max(initial=0.0) > o["max_overlap"] * p["dp"]:
                y_final[:] = sol.y[:, -1]
                return status.WALL_PENETRATION, n_ev, t_seg

        if sol.status != 1:  # reached t_end
            y_final[:] = sol.y[:, -1]
            return status.OK, n_ev, t_seg
        if not in_phase:
            t, y = sol.t_events[0][0], sol.y_events[0][0].copy()
            if margin == 0.0:
                if n_ev >= len(events):
                    return status.EVENT_OVERFLOW, n_ev, t
                start_record(t, y)
        elif margin == 0.0:
            t, y = sol.t_events[0][0], sol.y_events[0][0].copy()
            end_record(t, y)
        else:
            t, y = sol.t_events[2][0], sol.y_events[2][0].copy()
        y[6:9] = 0.0
        in_phase = not in_phase
    return status.OK, n_ev, t
