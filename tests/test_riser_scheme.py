"""The riser's finite-volume scheme against exact solutions of the drift-flux law (issue #28,
acceptance 2): Riemann problems (a shock at the Rankine-Hugoniot speed, a rarefaction fanning at
the characteristic speeds, non-convex compound waves against Osher's solution), a small bump at
the kinematic-wave speed f'(c), first- and second-order convergence on a smooth case."""

import numpy as np
import pytest

from orelift.riser import scheme as S

VT, N_RZ = 0.6834784979374665, 2.356003542058419  # the paper's particle: v_t, n (test_riser.py)
C_MAX = 0.58


def flux(c, j, vt=VT, n=N_RZ):
    return c * (j - vt * (1.0 - c) ** n)


def dflux(c, j, vt=VT, n=N_RZ):
    return j - vt * (1.0 - c) ** (n - 1.0) * (1.0 - (n + 1.0) * c)


def march(c0, dz, t_end, j, vt=VT, n=N_RZ, order=2, limiter=S.LIMITER_MINMOD, cfl=0.45, samples=2):
    """The scheme with the Richardson-Zaki law from c0 to t_end under a constant pump flux and the
    foot fed at the flux of c0[0] (the lower state is kept); the states at ``samples`` times."""
    t_out = np.linspace(0.0, t_end, samples)
    res = S.solve(
        np.array(c0, dtype=float),
        dz,
        t_out,
        np.array([0.0]),
        np.array([j]),
        np.array([0.0]),
        np.array([flux(c0[0], j, vt, n)]),
        S.LAW_RICHARDSON_ZAKI,
        np.array([[vt, n]]),
        np.zeros(len(c0), dtype=np.int64),
        C_MAX,
        C_MAX,
        order,
        limiter,
        cfl,
        100,
    )
    assert res[0] == S.STATUS_OK and res[1] == samples
    return t_out, res[2]


def crossing(z, c, level):
    """Where c first crosses ``level`` (linear between cell centres)."""
    k = int(np.nonzero(np.diff(np.sign(c - level)))[0][0])
    return z[k] + (level - c[k]) / (c[k + 1] - c[k]) * (z[k + 1] - z[k])


def osher(cl, cr, xi, j, vt, n):
    """Exact entropy solution of the Riemann problem at z/t = xi (Osher 1984): argmin over
    [cl, cr] of f(c) - xi c when cl < cr, argmax over [cr, cl] when cl > cr."""
    u = np.linspace(min(cl, cr), max(cl, cr), 200_001)
    g = flux(u, j, vt, n)[None, :] - np.asarray(xi)[:, None] * u[None, :]
    return u[np.argmin(g, axis=1)] if cl < cr else u[np.argmax(g, axis=1)]


def test_shock_travels_at_the_rankine_hugoniot_speed():
    """A dense layer under a dilute one (the front of a slug): c = 0.30 below, 0.05 above, j_m = 2
    m/s; the front's speed over 40-100 s against [f]/[c]."""
    dz, z0, j = 0.5, 100.0, 2.0
    z = (np.arange(800) + 0.5) * dz
    cl, cr = 0.30, 0.05
    t, out = march(np.where(z < z0, cl, cr), dz, 100.0, j, samples=6)
    s_exact = (flux(cl, j) - flux(cr, j)) / (cl - cr)
    pos = [crossing(z, c, 0.5 * (cl + cr)) for c in out[2:]]
    s = np.polyfit(t[2:], pos, 1)[0]
    assert abs(s / s_exact - 1) < 0.01
    assert abs(s / s_exact - 1) < 2e-3  # measured: 2e-5
    assert dflux(cl, j) > s > dflux(cr, j)  # a Lax shock


def test_rarefaction_fans_at_the_characteristic_speeds():
    """Dilute below, dense above: the states between spread at z/t = f'(c); the quartile levels at
    the exact fan's positions (within 1 % of their travel) and the profile within 1.5 % of the jump
    inside it (measured 1.0 %: the smeared start shifts the fan by about a cell)."""
    dz, z0, j, T = 0.25, 50.0, 2.0, 60.0
    z = (np.arange(1600) + 0.5) * dz
    cl, cr = 0.05, 0.35
    _, out = march(np.where(z < z0, cl, cr), dz, T, j)
    c = out[-1]
    for frac in (0.25, 0.5, 0.75):
        level = cl + frac * (cr - cl)
        exact = z0 + dflux(level, j) * T
        assert abs(crossing(z, c, level) - exact) < 0.01 * (exact - z0)
    lo, hi = z0 + dflux(cl, j) * T, z0 + dflux(cr, j) * T
    inside = (z > lo + 0.1 * (hi - lo)) & (z < hi - 0.1 * (hi - lo))
    exact = osher(cl, cr, (z[inside] - z0) / T, j, VT, N_RZ)
    assert np.abs(c[inside] - exact).max() < 0.015 * (cr - cl)


@pytest.mark.parametrize(
    "cl, cr, j",
    [
        (0.5, 0.05, 1.0),  # f rising but not convex: a shock with a rarefaction attached
        (0.05, 0.5, 1.0),
        (0.05, 0.45, 0.2),  # j_m < v_t: f falls, then rises (Godunov's min over the interval)
        (0.45, 0.05, 0.2),
    ],
)
def test_non_convex_riemann_problems_converge_to_osher(cl, cr, j):
    """With n = 4.65 (the Stokes regime) the flux has an inflection at c = 2/(n + 1) = 0.354:
    Godunov's min/max flux converges to the exact entropy solution in L1: within 2 % of the jump
    times the window on the finest grid, falling at least 2.5-fold from dz = 1 to 0.25 m (a wave
    sonic on one side, a contact of the flux's chord, converges more slowly than a shock)."""
    vt, n, z0, T = 0.5, 4.65, 100.0, 40.0
    errors = []
    for dz in (1.0, 0.5, 0.25):
        z = (np.arange(int(200 / dz)) + 0.5) * dz
        _, out = march(np.where(z < z0, cl, cr), dz, T, j, vt, n)
        window = np.abs(z - z0) < 40.0
        exact = osher(cl, cr, (z[window] - z0) / T, j, vt, n)
        errors.append(np.sum(np.abs(out[-1][window] - exact)) * dz)
    assert errors[-1] < 0.02 * abs(cr - cl) * 80.0
    assert errors[0] / errors[-1] > 2.5


def test_small_bump_travels_at_the_kinematic_wave_speed():
    """A bump of 1e-3 on c = 0.10 moves at d(c v_s)/dc of the background (Kynch 1952)."""
    dz, j, T = 0.5, 2.0, 60.0
    z = (np.arange(600) + 0.5) * dz
    cb = 0.10
    t, out = march(cb + 1e-3 * np.exp(-(((z - 60.0) / 8.0) ** 2)), dz, T, j)
    centroid = [np.sum(z * (c - cb)) / np.sum(c - cb) for c in out]
    speed = (centroid[1] - centroid[0]) / T
    assert abs(speed / dflux(cb, j) - 1) < 0.01
    assert abs(speed / dflux(cb, j) - 1) < 2e-3  # measured: 6e-4


def _exact_smooth(z, t, j, c0):
    """The smooth solution by characteristics, c(z, t) = c0(xi) with xi + f'(c0(xi)) t = z."""
    xi = z - dflux(c0(z), j) * t
    for _ in range(50):  # Newton on g(xi) = xi + f'(c0(xi)) t - z
        h = 1e-6
        g = xi + dflux(c0(xi), j) * t - z
        dg = 1 + (dflux(c0(xi + h), j) - dflux(c0(xi - h), j)) / (2 * h) * t
        xi -= g / dg
    return c0(xi)


def _cell_averages(fn, edges):
    """Gauss-Legendre (5 points) cell averages."""
    x, w = np.polynomial.legendre.leggauss(5)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * (edges[1:] - edges[:-1])
    return sum(wk * fn(mid + xk * half) for xk, wk in zip(x, w)) / 2.0


@pytest.mark.parametrize(
    "order, limiter, lo, hi",
    [(1, S.LIMITER_MINMOD, 0.85, 1.15), (2, S.LIMITER_MINMOD, 1.7, 2.3), (2, S.LIMITER_VAN_LEER, 1.7, 2.3)],
)
def test_convergence_order_on_a_smooth_wave(order, limiter, lo, hi):
    """A smooth wave (c from 0.10 to 0.16 and back) before it steepens into shocks, against the
    exact solution by characteristics: the L1 error's order between dz = 0.5 and 0.25 m (minmod
    and van Leer clip the crest: about 1.8)."""
    j, L = 2.0, 300.0
    c0 = lambda x: 0.10 + 0.06 * np.exp(-(((x - 80.0) / 25.0) ** 2))
    T = 40.0  # the wave would break at about 125 s
    errors = []
    for dz in (2.0, 1.0, 0.5, 0.25):
        edges = np.arange(0.0, L + dz / 2, dz)
        _, out = march(_cell_averages(c0, edges), dz, T, j, order=order, limiter=limiter)
        exact = _cell_averages(lambda x: _exact_smooth(x, T, j, c0), edges)
        errors.append(np.sum(np.abs(out[-1] - exact)) * dz)
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert lo < orders[-1] < hi, orders


def test_godunov_flux_is_the_exact_min_max():
    """Godunov's flux equals min/max of f over the interval (sampled) for states on both sides of
    the minimum of a flux that falls (settling) and then rises (lifting)."""
    vt, n, j = 0.5, 4.65, 0.2
    work, ext, fext, dirs, chords = (
        np.array([vt, n]),
        np.zeros(8),
        np.zeros(8),
        np.zeros(9),
        np.zeros(S.N_SCAN),
    )
    m = S.prepare(S.LAW_RICHARDSON_ZAKI, work, j, C_MAX, ext, fext, dirs, chords)
    assert m == 1 and 0.05 < ext[0] < 0.2 and dirs[0] < 0 < dirs[1]
    rng = np.random.default_rng(1)
    for ul, ur in rng.uniform(0, C_MAX, (200, 2)):
        u = np.linspace(min(ul, ur), max(ul, ur), 20001)
        f = flux(u, j, vt, n)
        expected = f.min() if ul <= ur else f.max()
        got = S.godunov(ul, ur, j, S.LAW_RICHARDSON_ZAKI, work, ext, fext, dirs, m)
        assert got == pytest.approx(expected, abs=1e-9)
