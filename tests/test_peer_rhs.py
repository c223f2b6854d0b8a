"""The right-hand sides of the peer-solver benchmark (``benchmarks/bench_peers.py``) equal
orelift's ``force_terms`` at random states, so that the benchmark compares solvers, not physics.

The numba peer (numbalsoda's C callback, scikit-sundae's callback) calls ``force_terms`` itself
through a float data buffer; it is tested through its numba function and through the C callback
by ctypes, with neither numbalsoda nor scikit-sundae installed. The JAX peer re-expresses the
physics and is tested where JAX is installed (skipped otherwise). States: seeded random positions
inside the pipe (near the axis, anywhere, and overlapping the wall), slips from creeping flow to
Re_p ~ 7e4, tangential springs from sticking through the Coulomb band to sliding; with the
contact flag off and on. Every block of dy/dt and every force term agrees to 1e-12 of its size:
exactly so for the numba peer (the same code); for the JAX peer at most states, and elsewhere
within 1e-12 plus four times what two ulps of the inputs XLA rounds differently (hypot, pow,
the fused phase of the motion) change in orelift's own result (``ulp_sensitivity``).
"""

import ctypes
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from orelift.config import load_case
from orelift.core.params import (
    N_STATE,
    N_TERMS,
    T_CONTACT,
    TERMS,
    pack,
    riser_motion,
)
from orelift.core.rhs import force_terms, overlap
from orelift.physics.contact import SLIP_BAND
from orelift.physics.flow import PROFILE_POWER_LAW, axial_profile
from orelift.physics.history import N_HS

sys.path.insert(0, str(Path(__file__).parents[1] / "benchmarks"))
from peers import numba_rhs

RTOL = 1e-12
N_FREE = 300
N_CONTACT = 300
CASES = {
    "paper": {},
    "collision, A/D = 0.5 off-axis": {"riser.motion.frequency": 1.5, "riser.motion.amplitude": 0.05},
    "figure of eight + harmonic": {
        "riser.motion.kind": "figure_eight",
        "riser.motion.amplitude_y": 0.03,
        "riser.motion.harmonics": [{"direction": "y", "amplitude": 0.01, "frequency": 2.7, "phase": 0.4}],
    },
}


def random_states(case, rng):
    """(times, states, in_contact) at random states; the contact ones overlap the wall."""
    p, _, _ = pack(case)
    R, d = p["radius"], p["dp"]
    free_r = R - d / 2
    n = N_FREE + N_CONTACT
    t = rng.uniform(0.0, 10.0, n)
    kind = rng.integers(0, 3, N_FREE)  # near the axis (inside the smoothing), anywhere, near the wall
    r = np.where(
        kind == 0,
        p["eps"] * R * rng.uniform(0, 1, N_FREE),
        np.where(
            kind == 1,
            free_r * np.sqrt(rng.uniform(0, 1, N_FREE)),
            free_r * (1 - 10 ** rng.uniform(-6, -2, N_FREE)),
        ),
    )
    delta = 10 ** rng.uniform(-10, -4.7, N_CONTACT)  # overlaps up to 20 um (impacts reach 6.5 um)
    r = np.concatenate([r, free_r + delta])
    theta = rng.uniform(0, 2 * np.pi, n)
    xc, yc, vcx, vcy, _, _ = riser_motion(case, t)
    y = np.zeros((n, N_STATE))
    y[:, 0] = xc + r * np.cos(theta)
    y[:, 1] = yc + r * np.sin(theta)
    y[:, 2] = rng.uniform(-5, 5, n)
    uz = np.array([axial_profile(PROFILE_POWER_LAW, p["u"], R, p["n"], p["eps"], ri)[0] for ri in r])
    direction = rng.normal(size=(n, 3))
    direction /= np.linalg.norm(direction, axis=1)[:, None]
    slip = 10 ** rng.uniform(-5.5, 0.7, n)[:, None] * direction  # Re_p from 0.05 to 7.5e4
    y[:, 3:6] = np.column_stack([vcx, vcy, uz]) + slip
    # a third of the contact states slide slowly along the wall (so that the spring can stick)
    slow = np.arange(N_FREE, n)[1::3]
    y[slow, 3:6] = (
        np.column_stack([vcx, vcy, np.zeros(n)])[slow]
        + 10 ** rng.uniform(-5, -1, len(slow))[:, None] * direction[slow]
    )
    # tangential spring: |xi| around the Coulomb limit mu F_n / k_t ~ 0.16 delta (E_eq/(6 G_eq) = 0.79)
    xi = rng.normal(size=(n, 3))
    xi /= np.linalg.norm(xi, axis=1)[:, None]
    scale = np.concatenate(
        [10 ** rng.uniform(-9, -5, N_FREE), delta * 0.16 * 10 ** rng.uniform(-1.5, 1.0, N_CONTACT)]
    )
    y[:, 6:9] = xi * scale[:, None]
    # a third of the contact states put the spring inside the last 5 % of the Coulomb limit
    band = np.arange(N_FREE, n)[::3]
    for i in band:
        y[i] = spring_in_band(case, t[i], y[i], rng.uniform(1 - SLIP_BAND, 1.0))
    contact_flag = np.concatenate([rng.uniform(size=N_FREE) < 0.3, np.ones(N_CONTACT, bool)])
    return t, y, contact_flag


def normal(case, t, y):
    xc, yc, *_ = riser_motion(case, t)
    dx, dy = y[0] - xc, y[1] - yc
    r = math.hypot(dx, dy)
    return np.array([-dx / r, -dy / r, 0.0])


def spring_in_band(case, t, y, q):
    """y with its tangential spring set to q times the Coulomb limit mu F_n / k_t (F_n from orelift
    with the spring at zero)."""
    p, _, _ = pack(case)
    y = y.copy()
    y[6:9] = 0.0
    terms, _ = reference(case, t, y, True)
    n = normal(case, t, y)
    fn = terms[T_CONTACT] @ n
    xc, yc, *_ = riser_motion(case, t)
    delta = math.hypot(y[0] - xc, y[1] - yc) - (p["radius"] - p["dp"] / 2)
    kt = p["kt0"] * math.sqrt(delta)
    tangent = np.cross(n, [0.0, 0.0, 1.0]) * math.cos(t) + np.array([0.0, 0.0, 1.0]) * math.sin(t)
    y[6:9] = tangent * q * p["mu_c"] * abs(fn) / kt
    return y


def reference(case, t, y, in_contact, p=None):
    """orelift's force terms and dy/dt (``p``: packed parameters other than the case's)."""
    p0, o, motion = pack(case)
    p = p0 if p is None else p
    terms = np.zeros((N_TERMS, 3))
    dydt = np.zeros(N_STATE)
    force_terms(t, y, p, o, motion, bool(in_contact), terms, dydt, np.zeros((0, 5)), np.zeros(N_HS))
    return terms, dydt


def assert_same(got_terms, got_dydt, ref_terms, ref_dydt, label, slack=None):
    """Every block of dy/dt (velocity, acceleration, spring rate) and every force term within
    RTOL of its largest component (plus ``slack``, per block, where given); a zero block must be
    zero."""
    blocks = (
        ("dx/dt", got_dydt[:3], ref_dydt[:3]),
        ("dv/dt", got_dydt[3:6], ref_dydt[3:6]),
        ("dxi/dt", got_dydt[6:9], ref_dydt[6:9]),
        *((f"term {TERMS[k]}", got_terms[k], ref_terms[k]) for k in range(N_TERMS)),
    )
    for j, (name, a, b) in enumerate(blocks):
        err = np.max(np.abs(np.asarray(a) - b))
        allowed = RTOL * np.max(np.abs(b)) + (0.0 if slack is None else slack[j])
        assert err <= allowed, f"{label}: {name} {np.asarray(a)} against {b}"


def ulp_sensitivity(case, t, y, flag, ref_terms, ref_dydt):
    """How much orelift's own blocks (as in ``assert_same``) move under two-ulp changes of the
    inputs whose last bits XLA and the C library round differently, the largest of ten one-sided
    changes: the overlap (the pipe radius moved by two of its ulps: ``hypot``), each velocity
    component (two ulps of the largest: ``pow`` in u_z, sums of sinusoids in u_c), and the phase of
    the riser motion (t moved by two ulps of the largest phase 2 pi f t: XLA fuses w t + phi into
    one multiply-add). The overlap is r - (R - d/2), a small difference of radii, so one ulp of r
    (7e-18 m) is a relative change of 7e-18 m / overlap in it; the slip u - v amplifies one ulp of
    u by |u|/|u - v|."""
    p, o, motion = pack(case)
    mot = case.riser.motion
    top = max(
        [mot.frequency, 2 * mot.frequency if mot.kind == "figure_eight" else 0.0]
        + [h.frequency for h in mot.harmonics]
    )
    dt = 2 * np.spacing(2 * np.pi * top * t + 10.0) / (2 * np.pi * top)
    worst = np.zeros(3 + N_TERMS)
    for i in ("R", "t", 3, 4, 5):
        for sign in (-1.0, 1.0):
            y2, p2, t2 = y.copy(), p.copy(), t
            if i == "R":
                p2["radius"] += 2 * sign * np.spacing(p["radius"])
            elif i == "t":
                t2 = t + sign * dt
            else:
                y2[i] += 2 * sign * np.spacing(np.abs(y[3:6]).max())
            terms, dydt = reference(case, t2, y2, flag, p2)
            diff = [np.abs(dydt[a : a + 3] - ref_dydt[a : a + 3]).max() for a in (0, 3, 6)]
            diff += list(np.abs(terms - ref_terms).max(axis=1))
            worst = np.maximum(worst, diff)
    return worst


def coverage(case, t, y, flags, ref_terms):
    """Which branches of the physics the states reached."""
    p, _, _ = pack(case)
    rho, mu, d = p["rho_f"], p["mu_f"], p["dp"]
    seen = {
        "Re_p <= 1": 0,
        "1 < Re_p < 100": 0,
        "Re_p >= 100": 0,
        "Re_p <= 40 (lift)": 0,
        "inside the axis smoothing": 0,
        "contact sticking": 0,
        "contact in the Coulomb band": 0,
        "contact sliding": 0,
        "contact force clipped to zero": 0,
    }
    for ti, yi, fl, terms in zip(t, y, flags, ref_terms):
        xc, yc, vcx, vcy, _, _ = riser_motion(case, ti)
        r = math.hypot(yi[0] - xc, yi[1] - yc)
        uz = axial_profile(PROFILE_POWER_LAW, p["u"], p["radius"], p["n"], p["eps"], r)[0]
        re = rho * d / mu * np.linalg.norm([vcx - yi[3], vcy - yi[4], uz - yi[5]])
        seen["Re_p <= 1"] += re <= 1
        seen["1 < Re_p < 100"] += 1 < re < 100
        seen["Re_p >= 100"] += re >= 100
        seen["Re_p <= 40 (lift)"] += re <= 40
        seen["inside the axis smoothing"] += r < p["eps"] * p["radius"]
        delta = r - (p["radius"] - d / 2)
        if not (fl and delta > 0):
            continue
        n = normal(case, ti, yi)
        f = terms[T_CONTACT]
        fn = f @ n
        if fn <= 0.0:
            seen["contact force clipped to zero"] += 1
            continue
        xi = yi[6:9] - (yi[6:9] @ n) * n
        q = p["kt0"] * math.sqrt(delta) * np.linalg.norm(xi) / (p["mu_c"] * fn)
        ft = np.linalg.norm(f - fn * n)
        seen["contact sliding"] += ft >= (1 - 1e-9) * p["mu_c"] * fn
        seen["contact sticking"] += ft < (1 - 1e-9) * p["mu_c"] * fn
        seen["contact in the Coulomb band"] += 1 - SLIP_BAND < q < 1
    return seen


@pytest.fixture(scope="module", params=list(CASES), ids=list(CASES))
def sample(request):
    case = load_case(None, CASES[request.param])
    rng = np.random.default_rng(list(CASES).index(request.param) + 18)
    t, y, flags = random_states(case, rng)
    refs = [reference(case, ti, yi, fl) for ti, yi, fl in zip(t, y, flags)]
    return case, t, y, flags, refs


def test_states_reach_every_branch(sample):
    case, t, y, flags, refs = sample
    seen = coverage(case, t, y, flags, [r[0] for r in refs])
    assert all(v >= 3 for v in seen.values()), seen


def test_numba_peer_is_force_terms(sample):
    case, t, y, flags, refs = sample
    p, o, motion = pack(case)
    for ti, yi, fl, (ref_terms, ref_dydt) in zip(t, y, flags, refs):
        data = numba_rhs.make_data(p, o, motion, in_contact=fl)
        terms = np.zeros((N_TERMS, 3))
        dydt = np.zeros(N_STATE)
        numba_rhs.rhs_terms(ti, yi, data, terms, dydt)
        assert_same(terms, dydt, ref_terms, ref_dydt, f"numba, t = {ti}, contact flag {fl}")
        dydt2 = np.full(N_STATE, np.nan)
        numba_rhs.rhs(ti, yi, dydt2, data)
        assert_same(terms, dydt2, ref_terms, ref_dydt, f"numba rhs, t = {ti}")
        assert data[numba_rhs.D_NFEV] == 1


def test_c_callback_is_force_terms(sample):
    """The cfunc numbalsoda calls, called through its C address."""
    case, t, y, flags, refs = sample
    p, o, motion = pack(case)
    ptr = ctypes.POINTER(ctypes.c_double)
    for ti, yi, fl, (ref_terms, ref_dydt) in list(zip(t, y, flags, refs))[::7]:
        data = numba_rhs.make_data(p, o, motion, in_contact=fl)
        yc = np.ascontiguousarray(yi)
        dydt = np.full(N_STATE, np.nan)
        numba_rhs.rhs_cfunc.ctypes(
            ti, yc.ctypes.data_as(ptr), dydt.ctypes.data_as(ptr), data.ctypes.data_as(ptr)
        )
        assert_same(ref_terms, dydt, ref_terms, ref_dydt, f"cfunc, t = {ti}")
        g = np.full(1, np.nan)
        numba_rhs.events_cfunc.ctypes(
            ti, yc.ctypes.data_as(ptr), g.ctypes.data_as(ptr), data.ctypes.data_as(ptr)
        )
        gap = overlap(ti, yi, p, o, motion)
        assert g[0] == (-gap if fl else gap)


def test_history_force_is_refused(case):
    p, o, motion = pack(case(**{"forces.history": True}))
    with pytest.raises(NotImplementedError, match="history"):
        numba_rhs.make_data(p, o, motion)


def test_jax_peer_is_force_terms(sample):
    pytest.importorskip("jax")
    import jax

    from peers import jax_rhs

    case, t, y, flags, refs = sample
    p, o, motion = pack(case)
    jax_rhs.check_options(o)
    pj = jax_rhs.vector(p, motion)
    waves = jax_rhs.motion_waves(pj)
    fn = jax.jit(
        jax.vmap(lambda ti, yi, pi, fi: jax_rhs.force_terms(ti, yi, pi, fi, waves), in_axes=(0, 0, None, 0))
    )
    terms, dydt = (np.asarray(a) for a in fn(t, y, pj, flags))
    strict = 0
    for i, (ref_terms, ref_dydt) in enumerate(refs):
        # XLA's hypot and pow, and its fused phase w t + phi, differ from the C code by an ulp,
        # which the overlap (a small difference of radii) and the slip (u - v) amplify: each
        # state may differ by, besides 1e-12, four times what two ulps of those inputs do to
        # orelift's own result there (``ulp_sensitivity``)
        slack = 4.0 * ulp_sensitivity(case, t[i], y[i], flags[i], ref_terms, ref_dydt)
        assert_same(
            terms[i], dydt[i], ref_terms, ref_dydt, f"jax, t = {t[i]}, contact flag {flags[i]}", slack
        )
        try:
            assert_same(terms[i], dydt[i], ref_terms, ref_dydt, "")
            strict += 1
        except AssertionError:
            pass
    assert strict >= len(refs) // 2, strict  # most states agree to 1e-12 alone
    # the event function: the overlap, to two ulps of the radius (hypot's rounding)
    gaps = np.asarray(jax.vmap(lambda ti, yi: jax_rhs.overlap(ti, yi, pj, waves))(t, y))
    np.testing.assert_allclose(
        gaps,
        [overlap(ti, yi, p, o, motion) for ti, yi in zip(t, y)],
        rtol=0,
        atol=2 * np.spacing(p["radius"]),
    )


def test_jax_peer_refuses_other_options(case):
    pytest.importorskip("jax")
    from peers import jax_rhs

    with pytest.raises(NotImplementedError, match="paper's model"):
        jax_rhs.check_options(pack(case(**{"forces.drag_law": "clift_gauvin"}))[1])
