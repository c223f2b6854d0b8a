"""One stepper for one particle and for a group (orelift.core.stepper): a wall contact taken
inside a group, with a partner beside it that never touches it, is the contact its own stepper
takes alone, bit for bit (docs/model.md §7.1)."""

import math

import numpy as np
import pytest

from orelift.config import load_case
from orelift.core.contact_record import as_rows
from orelift.core.dopri import N_STAGES
from orelift.core.integrator import (
    C_STEPS,
    N_COUNTERS,
    N_WORK,
    STEPPER,
    WALL_RECORD,
    advance,
    start,
)
from orelift.core.params import N_SAMPLE, N_TERMS, S_HISTORY
from orelift.physics.history import N_HS
from orelift.simulate import history_table, output_times
from orelift.swarm.cluster import PAIR_RECORD, advance_cluster
from orelift.swarm.pair import pair_material
from orelift.swarm.simulate import prepare_particles
from orelift.swarm.state import Swarm
from test_swarm import DORMAND_PRINCE, head_on

X0, Z0, LENGTH = 0.02, 0.1, 0.5


def _steppers(case, positions):
    """Every particle's own stepper at t = 0, as the swarm's driver starts them (the suspension's
    drag and buoyancy off: two particles are not a suspension)."""
    case = case.model_copy(deep=True)
    case.swarm.__dict__.update(count=len(positions), voidage_drag="none")
    _, p_all, o, motion, y0 = prepare_particles(case, positions, np.zeros((len(positions), 3)))
    t_out, _ = output_times(case)
    n, ns = y0.shape
    s = {
        "samples": np.full((n, len(t_out), N_SAMPLE), np.nan),
        "events": np.empty((n, 20), dtype=WALL_RECORD),
        "counters": np.zeros((n, N_COUNTERS), dtype=np.int64),
        "work": np.zeros((n, N_WORK, ns)),
        "k": np.zeros((n, N_STAGES, ns)),
        "terms": np.zeros((n, N_TERMS, 3)),
        "hs": np.zeros((n, N_HS)),
        "st": np.zeros(n, dtype=STEPPER),
        "hist": np.tile(history_table(case), (n, 1, 1)),
    }
    for i in range(n):
        start(y0[i], p_all[i], o, motion, t_out, *(s[key][i] for key in ("samples", "events", "counters")),
              *(s[key][i] for key in ("hist", "work", "k", "terms", "hs", "st")))  # fmt: skip
    return s, p_all, o, motion, t_out


@pytest.mark.parametrize("history", [False, True])
def test_a_wall_contact_in_a_group_is_the_contact_taken_alone(history):
    """The particle hits the wall in a group with a partner 0.5 mm above it moving with it (the
    pair never touches; the partner's state differs only in z, whose larger scale keeps its error
    below the particle's, so the group steps as the particle alone would): rebound, impulse,
    largest step in the impact, overlap, samples (with the history force) and the state after
    are those of the particle's own stepper, bit for bit."""
    settings = {"riser.motion.frequency": 1.5, "run.periods": 1, "forces.history": history, **DORMAND_PRINCE}
    case = load_case(None, settings)  # the stepping named: one particle's and a swarm's defaults differ
    d = case.particle.diameter
    t_end = 0.25  # past the first wall contact (at 0.18 s)
    alone, p_all, o, motion, t_out = _steppers(case, [[X0, 0.0, Z0]])
    advance(t_end, p_all[0], o, motion, t_out, *(alone[key][0] for key in ("samples", "events", "counters")),
            *(alone[key][0] for key in ("hist", "work", "k", "terms", "hs", "st")))  # fmt: skip
    group, p_all, o, motion, t_out = _steppers(case, [[X0, 0.0, Z0], [X0, 0.0, Z0 + d + 5e-4]])
    pt, ct = case.particle, case.contact
    material = pair_material(
        pt.youngs_modulus,
        pt.poisson_ratio,
        ct.restitution,
        ct.tangential_restitution,
        ct.friction,
        ct.normal_force == "clipped",
    )
    swarm = Swarm(
        radii=np.full(2, 0.5 * d),
        p_all=p_all,
        work=group["work"],
        k=group["k"],
        terms=group["terms"],
        hs=group["hs"],
        hist=group["hist"],
        st=group["st"],
        counters=group["counters"],
        events=group["events"],
        samples=group["samples"],
        pair_events=np.full((2, 4), np.nan, dtype=PAIR_RECORD),
        n_pair_events=np.zeros(2, dtype=np.int64),
        open_from=np.zeros(2, dtype=np.int64),
        o=np.array([o]),  # the options record, held once (state.Swarm)
        motion=motion,
        t_out=t_out,
        material=material,
        length=LENGTH,
    )
    code = advance_cluster(
        0.0, t_end, np.array([0, 1]), np.array([[0, 1]]), swarm, np.zeros(2, dtype=np.int64), True, 0.0
    )
    assert code == 0 and group["st"][0]["t"] == alone["st"][0]["t"] == t_end
    n_ev = int(alone["st"][0]["n_ev"])
    assert n_ev == 1 and int(group["st"][0]["n_ev"]) == 1 and int(group["st"][1]["n_ev"]) == 1
    got, ref = group["events"][0, 0], alone["events"][0, 0]
    for field in ("vn_out", "max_overlap", "h_max", "steps"):
        assert got[field] == ref[field]
    assert ref["h_max"] > 0.0 and ref["steps"] > 50
    np.testing.assert_array_equal(got["impulse"], ref["impulse"])
    np.testing.assert_array_equal(as_rows(group["events"][0, :1]), as_rows(alone["events"][0, :1]))
    np.testing.assert_array_equal(group["work"][0, 0], alone["work"][0, 0])
    np.testing.assert_array_equal(group["samples"][0], alone["samples"][0])
    assert group["counters"][0, C_STEPS] == alone["counters"][0, C_STEPS]
    history_term = group["samples"][0, :, S_HISTORY : S_HISTORY + 3]
    assert (np.abs(history_term[np.isfinite(history_term)]).max() > 0.0) == history


@pytest.mark.parametrize("speed", [0.1, 2.0])
def test_a_pair_contact_records_its_impulse_and_largest_step(speed):
    """Two spheres meeting head on without fluid forces: the pair record's impulse (the stage
    quadrature the wall records use) is the first sphere's momentum change, and its largest step in
    the impact is the group's t_c/N."""
    case, res = head_on(speed, 0.76, "clipped")
    (row,) = res.pair_contacts.itertuples()
    mass = case.particle.density * math.pi / 6 * case.particle.diameter**3
    vz = res.dataset["vz"].to_numpy()[0]
    assert row.impulse_z == pytest.approx(mass * (vz[-1] - vz[0]), rel=1e-9)
    assert row.impulse_x == row.impulse_y == 0.0
    assert row.max_step == pytest.approx(row.hertz_time / case.contact_steps, rel=1e-12)
