"""A lone particle's step run on past the macro step's end (orelift.core.integrator: ``advance``
with st.overrun, ``pending_state``, ``rewind``; docs/model.md §7.1): the steps are those of
one uninterrupted run, the state at each stop is that run's dense output there, and a step cut
back at a stop goes on as a step cut at a contact's start does."""

import numpy as np

from orelift.config import load_case
from orelift.core.integrator import C_STEPS, W_STATE, advance, pending_state, rewind
from orelift.swarm.simulate import simulate_swarm
from test_group_stepper import X0, Z0, _steppers

CASE = {"riser.motion.frequency": 1.5, "run.periods": 1}
T_END = 0.15  # free flight: the first wall contact comes at 0.18 s


def _stepper():
    s, p_all, o, motion, t_out = _steppers(load_case(None, CASE), [[X0, 0.0, Z0]])
    arrays = tuple(s[key][0] for key in ("samples", "events", "counters", "hist", "work", "k", "terms", "hs"))
    return s, (p_all[0], o, motion, t_out, *arrays, s["st"][0])


def _advance(args, t_stop, overrun):
    args[-1]["overrun"] = overrun
    advance(t_stop, *args)
    args[-1]["overrun"] = 0.0


def test_a_step_run_on_past_the_stops_is_the_uninterrupted_run():
    """Stopped at every output time (macro steps several times shorter than its steps), with
    each last step run on past the stop, the particle takes exactly the steps of one run to
    T_END (final state and samples bit for bit), where a step cut at every stop takes one at
    least per stop; its state at each stop (``pending_state``) is the uninterrupted run's sample
    there to 1e-9 (the same polynomial, summed in another order), and within 1e-5 of the state
    that the steps cut at every stop reach (two step sequences at rtol 1e-8)."""
    whole, args = _stepper()
    _advance(args, T_END, 0.0)
    steps = int(whole["counters"][0, C_STEPS])
    t_out = args[3]
    stops = t_out[(t_out > 0.0) & (t_out <= T_END)]
    assert whole["st"][0]["n_ev"] == 0 and steps < stops.size / 2

    cut, args_cut = _stepper()
    ran_on, args_on = _stepper()
    at_stop = np.empty(cut["work"].shape[2])
    for t_stop in stops:
        _advance(args_cut, t_stop, 0.0)
        _advance(args_on, t_stop, T_END if t_stop < T_END else 0.0)
        assert ran_on["st"][0]["t"] >= t_stop
        pending_state(t_stop, ran_on["work"][0], ran_on["k"][0], ran_on["st"][0], at_stop)
        row = np.searchsorted(t_out, t_stop)
        np.testing.assert_allclose(at_stop[:6], whole["samples"][0, row, :6], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(at_stop, cut["work"][0, W_STATE], rtol=1e-5, atol=1e-9)
    assert int(cut["counters"][0, C_STEPS]) >= stops.size
    assert int(ran_on["counters"][0, C_STEPS]) == steps
    np.testing.assert_array_equal(ran_on["work"][0, W_STATE], whole["work"][0, W_STATE])
    np.testing.assert_array_equal(ran_on["samples"][0], whole["samples"][0])


def test_a_step_cut_back_at_a_stop_goes_on_from_its_dense_output():
    """Cut back at a stop inside it (``rewind``), the pending step leaves the state at the stop
    (as ``pending_state`` gave it), the particle there (st.t), nothing pending, and the samples
    after the stop to be written again; the run goes on to T_END within 1e-8 of the
    uninterrupted one."""
    whole, args = _stepper()
    _advance(args, T_END, 0.0)
    s, args = _stepper()
    t_stop = 0.05
    _advance(args, t_stop, T_END)
    st = s["st"][0]
    assert st["t"] > t_stop and st["pend_h"] > 0.0
    expected = np.empty(s["work"].shape[2])
    pending_state(t_stop, s["work"][0], s["k"][0], st, expected)
    p, o, motion, t_out = args[:4]
    rewind(t_stop, p, o, motion, t_out, s["hist"][0], s["work"][0], s["k"][0], s["terms"][0], s["hs"][0], st,
           s["counters"][0])  # fmt: skip
    assert st["t"] == t_stop and st["pend_h"] == 0.0
    np.testing.assert_array_equal(s["work"][0, W_STATE], expected)
    assert t_out[st["i_out"] - 1] <= t_stop < t_out[st["i_out"]]
    _advance(args, T_END, 0.0)
    np.testing.assert_allclose(s["work"][0, W_STATE], whole["work"][0, W_STATE], rtol=0.0, atol=1e-8)


def test_lone_particles_of_a_swarm_take_the_steps_they_take_alone():
    """Two particles that never meet, with macro steps made several times shorter than their
    free-flight steps by a thin neighbour skin: together they take fewer than twice the
    free-flight steps each takes alone (a swarm of one, which runs as ``simulate``; 254 against
    83 + 89: a step that would reach the wall past a macro step's end is cut there, so the last
    step before each wall contact is taken in pieces); their steps cut at every macro step, they
    would take one each per macro step at least, more than ten times as many."""
    settings = {**CASE, "swarm.voidage_drag": "none", "swarm.buoyancy": "fluid", "swarm.length": 0.5}
    places = [[X0, 0.0, Z0], [-X0, 0.0, Z0 + 0.25]]
    case = load_case(None, {**settings, "swarm.count": 2, "swarm.skin": 0.05})
    res = simulate_swarm(case, places, np.zeros((2, 3)))
    one = load_case(None, {**settings, "swarm.count": 1})
    alone = sum(_free_flight_steps(simulate_swarm(one, [y], np.zeros((1, 3))).timing) for y in places)
    assert res.timing["pair_contacts"] == 0 and 2 * res.timing["macro_steps"] > 10 * alone
    assert _free_flight_steps(res.timing) < 2 * alone


def _free_flight_steps(timing):
    return timing["particle_steps"] - timing["contact_steps"]
