"""Basset history force (paper eq. 1, C_H of eq. 11) with an O(N), bounded-memory quadrature.

F_H(t) = C_H (d^2/4) sqrt(pi rho_f mu_f) [ I(t) + w(0)/sqrt(t) ],  I(t) = int_0^t w'(tau)/sqrt(t - tau) dtau,
w = u - v the slip (MODEL.md 2: the impulsive initial-slip term is included).

Production method. The integral is split at the last accepted time t_n:
- the committed past, int_0^{t_n}, uses the kernel written as a sum of exponentials,
  1/sqrt(s) = (2/sqrt(pi)) int exp(-s e^{2y}) e^y dy ~ sum_j a_j exp(-r_j s) (trapezoidal rule in y,
  relative error ~exp(-pi^2/(2 dy)) over [s_min, s_max]); each mode z_j is advanced exactly over an
  accepted step with w' from the cubic Hermite interpolant of (w, w') at its ends, so the cost per
  step is O(modes) and the memory is fixed (the tail of van Hinsberg et al. 2011, without a window:
  the modes resolve the kernel down to s_min, far below any step);
- the current step, int_{t_n}^t, uses the exact kernel on the quadratic through w_n, w'_n and the
  stage value w(t): 2 w'_n sqrt(H) + (8/3)(w(t) - w_n - w'_n H)/sqrt(H), H = t - t_n.
Committing happens only on accepted steps. Local error O(h^{5/2}) in I, so the solution converges
with order >= 2.

Reference. :func:`daitche_weights` gives exact quadrature weights for the 1/sqrt kernel on uniform
steps with piecewise-polynomial interpolation of degree 1-3 (Daitche 2013), the accuracy reference.
"""

from __future__ import annotations

import math

import numpy as np

from orelift._jit import kernel

HIST_MODES_DY = 0.3  # trapezoidal step in y = ln p: kernel error ~exp(-pi^2/(2*0.3)) ~ 1e-7

# scalar history state hs: committed time, committed slip, its rate, initial slip (the run starts at t = 0)
HS_T = 0
HS_W = 1  # 3 entries
HS_G = 4  # 3 entries
HS_W0 = 7  # 3 entries
N_HS = 10
# mode table H (M x 5): rate r_j [1/s], weight a_j, and the mode value z_j (3 components)
H_RATE, H_WEIGHT, H_Z = 0, 1, 2


def exponential_modes(s_min: float, s_max: float, dy: float = HIST_MODES_DY) -> np.ndarray:
    """Mode table (M x 5) with rates and weights so that sum_j a_j exp(-r_j s) ~ 1/sqrt(s) on
    [s_min, s_max] (modes zeroed)."""
    lo = math.log(1.0 / math.sqrt(s_max)) - 3.5
    hi = math.log(1.0 / math.sqrt(s_min)) + 3.0
    y = np.arange(lo, hi + dy, dy)
    p = np.exp(y)
    table = np.zeros((len(y) + 1, 5))
    table[1:, H_RATE] = p * p
    table[1:, H_WEIGHT] = 2.0 / math.sqrt(math.pi) * dy * p
    # the trapezoidal nodes below the first one, sum_{k>=1} dy p_k exp(-s p_k^2) with
    # p_k = p_0 e^{-k dy}, folded into one mode with the same weight and mean p^2 (s p_0^2 << 1)
    q = math.exp(-dy)
    weight = dy * p[0] * q / (1.0 - q)
    table[0, H_RATE] = p[0] ** 2 * (q ** 3 / (1.0 - q ** 3)) / (q / (1.0 - q))
    table[0, H_WEIGHT] = 2.0 / math.sqrt(math.pi) * weight
    return table


@kernel
def kernel_sum(table, s):
    """sum_j a_j exp(-r_j s), the approximation of 1/sqrt(s)."""
    acc = 0.0
    for j in range(table.shape[0]):
        acc += table[j, H_WEIGHT] * math.exp(-table[j, H_RATE] * s)
    return acc


@kernel
def _moments(lam):
    """E_k = int_0^1 exp(-lam (1 - x)) x^k dx for k = 0, 1, 2 (series for small lam)."""
    if lam < 0.5:
        e0 = e1 = e2 = 0.0
        term0, term1, term2 = 1.0, 0.5, 1.0 / 3.0  # k!/(m+k+1)! (-lam)^m at m = 0
        for m in range(40):
            e0 += term0
            e1 += term1
            e2 += term2
            term0 *= -lam / (m + 2)
            term1 *= -lam / (m + 3)
            term2 *= -lam / (m + 4)
            if abs(term0) < 1e-18:
                break
        return e0, e1, e2
    em = math.exp(-lam) if lam < 50.0 else 0.0
    e0 = (1.0 - em) / lam
    e1 = (1.0 - e0) / lam
    e2 = (1.0 - 2.0 * e1) / lam
    return e0, e1, e2


@kernel
def history_integral(table, hs, t, wx, wy, wz):
    """I(t) (3 components) for the slip (wx, wy, wz) at time t >= t_n: decayed committed modes
    plus the exact local part."""
    big_h = t - hs[HS_T]
    ix = iy = iz = 0.0
    for j in range(table.shape[0]):
        x = table[j, H_RATE] * big_h
        if x > 50.0:  # rates increase along the table: the remaining modes have decayed away
            break
        f = table[j, H_WEIGHT] * math.exp(-x)
        ix += f * table[j, H_Z]
        iy += f * table[j, H_Z + 1]
        iz += f * table[j, H_Z + 2]
    if big_h > 0.0:
        root = math.sqrt(big_h)
        gx, gy, gz = hs[HS_G], hs[HS_G + 1], hs[HS_G + 2]
        ix += 2.0 * gx * root + (8.0 / 3.0) * (wx - hs[HS_W] - gx * big_h) / root
        iy += 2.0 * gy * root + (8.0 / 3.0) * (wy - hs[HS_W + 1] - gy * big_h) / root
        iz += 2.0 * gz * root + (8.0 / 3.0) * (wz - hs[HS_W + 2] - gz * big_h) / root
    return ix, iy, iz


@kernel
def commit(table, hs, t_new, w_new, g_new):
    """Advance the modes over the accepted step [t_n, t_new] with the cubic Hermite slip through
    (w_n, g_n) and (w_new, g_new), and make t_new the committed time."""
    h = t_new - hs[HS_T]
    if h <= 0.0:
        return
    # w'(s) = g_n + 2 c2 s + 3 c3 s^2 per component
    b0 = np.empty(3)
    b1 = np.empty(3)
    b2 = np.empty(3)
    for i in range(3):
        wn, gn, g1 = hs[HS_W + i], hs[HS_G + i], g_new[i]
        slope = (w_new[i] - wn) / h
        b0[i] = h * gn
        b1[i] = 2.0 * (3.0 * slope - 2.0 * gn - g1) * h  # h * 2 c2 h
        b2[i] = 3.0 * (gn + g1 - 2.0 * slope) * h  # h * 3 c3 h^2
        hs[HS_W + i] = w_new[i]
        hs[HS_G + i] = g_new[i]
    for j in range(table.shape[0]):
        lam = table[j, H_RATE] * h
        e0, e1, e2 = _moments(lam)
        decay = math.exp(-lam) if lam < 50.0 else 0.0
        for i in range(3):
            table[j, H_Z + i] = decay * table[j, H_Z + i] + b0[i] * e0 + b1[i] * e1 + b2[i] * e2
    hs[HS_T] = t_new


@kernel
def michaelides_roig(re_p, slip, slip_rate, d):
    """C_H = 6.00 - 3.16 [1 - exp(-0.14 Re_p St^0.82)]^2.5 (eq. 11), St = |w|^2/(d |dw/dt|) the
    acceleration number (MODEL.md 2.1); C_H = 6 when the slip does not change (St -> infinity is
    the quasi-steady limit 2.84 only for Re_p > 0)."""
    if slip_rate <= 0.0:
        return 6.0 - 3.16 if re_p > 0.0 else 6.0
    st = slip * slip / (d * slip_rate)
    return 6.0 - 3.16 * (1.0 - math.exp(-0.14 * re_p * st ** 0.82)) ** 2.5


def daitche_weights(n: int, order: int) -> np.ndarray:
    """Weights c_k (k = 0..n) with int_0^{t_n} w'(tau)/sqrt(t_n - tau) dtau ~ h^(-1/2) sum_k c_k w_k
    on a uniform grid t_k = k h, exact for w piecewise polynomial of degree ``order`` (1-3): on each
    interval w is the Lagrange interpolant through ``order + 1`` neighbouring nodes (Daitche 2013's
    construction), integrated exactly against the kernel."""
    if order not in (1, 2, 3):
        raise ValueError(f"order = {order}: must be 1, 2 or 3")
    if n < order:
        raise ValueError(f"n = {n}: at least {order} steps are needed for order {order}")
    c = np.zeros(n + 1)
    for k in range(n):  # interval [k, k+1] in units of h, kernel 1/sqrt(n - x)
        first = min(max(k - (order - 1) // 2, 0), n - order)
        nodes = np.arange(first, first + order + 1)
        for i, xi in enumerate(nodes):
            others = np.delete(nodes, i)
            poly = np.poly1d(np.poly(others)) / np.prod(xi - others)  # Lagrange basis L_i
            dpoly = poly.deriv()
            c[xi] += _kernel_moment(dpoly, k, n)
    return c


def _kernel_moment(poly, a, n):
    """int_a^{a+1} poly(x)/sqrt(n - x) dx exactly, by substituting s = n - x."""
    p_s = _compose(poly, n)  # P(s) = poly(n - s), integrated against s^(-1/2) on [n-a-1, n-a]
    lo, hi = n - a - 1.0, n - a
    total = 0.0
    for power, coef in enumerate(p_s[::-1]):
        total += coef * (hi ** (power + 0.5) - lo ** (power + 0.5)) / (power + 0.5)
    return total


def _compose(poly, n):
    """Coefficients (highest first) of s -> poly(n - s)."""
    out = np.poly1d([0.0])
    shift = np.poly1d([-1.0, float(n)])
    for coef in poly.coeffs:
        out = out * shift + coef
    return out.coeffs
