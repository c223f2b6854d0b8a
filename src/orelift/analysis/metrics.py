"""Metrics (30)-(34) of the paper, collision statistics, and the periodic-state check.

All metrics are taken over the last N riser periods. Per-period extremes come from the output
samples (uniform in time, plus the states at each contact start and end, where the lateral
velocity jumps); the time of the lateral-velocity maximum is refined by a parabola through the
three samples around it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# the scalar metrics compute_metrics returns (it adds the list "collision_phases")
METRIC_NAMES = (
    "xr_am_over_D",
    "phase",
    "vpxre_am_over_U",
    "vpz_ave_over_U",
    "vpz_am_over_U",
    "collisions_per_period",
)


@dataclass
class Series:
    """What the metrics need, as plain arrays over output time."""

    t: np.ndarray
    x_rel: np.ndarray  # x_p - x_c [m]
    vx_rel: np.ndarray  # v_px - u_cx [m/s]
    vx: np.ndarray  # v_px [m/s]
    vz: np.ndarray  # v_pz [m/s]


def _peak_time(t: np.ndarray, v: np.ndarray) -> float:
    """Time of the maximum of v, refined by the vertex of the parabola through its neighbours."""
    i = int(np.argmax(v))
    if i == 0 or i == len(v) - 1:
        return float(t[i])
    t0, t1, t2 = t[i - 1], t[i], t[i + 1]
    v0, v1, v2 = v[i - 1], v[i], v[i + 1]
    den = (t0 - t1) * (t0 - t2) * (t1 - t2)
    a = (t2 * (v1 - v0) + t1 * (v0 - v2) + t0 * (v2 - v1)) / den
    b = (t2 * t2 * (v0 - v1) + t1 * t1 * (v2 - v0) + t0 * t0 * (v1 - v2)) / den
    if a >= 0.0:
        return float(t1)
    return float(min(max(-b / (2 * a), t0), t2))


def _wrap(x: float) -> float:
    """Into [-0.5, 0.5)."""
    return (x + 0.5) % 1.0 - 0.5


def _bounds(t: np.ndarray, t_start: float, period: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    """Sample index ranges [lo, hi) of n periods from t_start, each period's ends included (``t``
    sorted)."""
    j = np.arange(n)
    lo = np.searchsorted(t, t_start + j * period - 1e-12 * period, "left")
    hi = np.searchsorted(t, t_start + (j + 1) * period + 1e-12 * period, "right")
    return lo, hi


def _ptp(x: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Peak-to-peak of x over each range [lo, hi) in one pass (the ranges overlap at their ends:
    every other row of a reduceat over the interleaved bounds)."""
    x = np.append(x, 0.0)  # hi may be len(x): reduceat's indices must lie inside
    idx = np.column_stack([lo, hi]).ravel()
    return np.maximum.reduceat(x, idx)[::2] - np.minimum.reduceat(x, idx)[::2]


def per_period(s: Series, t_start: float, period: float, n: int, phase0: float) -> dict[str, np.ndarray]:
    """Per-period values over n periods from t_start: peak-to-peak of x_rel, vx_rel, vz; mean vz;
    the phase lag of the lateral-velocity maximum behind the riser velocity maximum."""
    omega = 2 * math.pi / period
    lo, hi = _bounds(s.t, t_start, period, n)
    areas = np.diff(s.t) * (s.vz[1:] + s.vz[:-1]) / 2.0  # the trapezoids between samples
    out = {
        "x_pp": _ptp(s.x_rel, lo, hi),
        "vxre_pp": _ptp(s.vx_rel, lo, hi),
        "vz_pp": _ptp(s.vz, lo, hi),
        "vz_mean": np.array([areas[a : b - 1].sum() for a, b in zip(lo, hi)]) / (s.t[hi - 1] - s.t[lo]),
        "phase": np.empty(n),
    }
    # the riser velocity 2 pi f A cos(omega t + phi0) peaks at t_f; search +- T/2 around it
    k = np.ceil((omega * (t_start + np.arange(n) * period) + phase0) / (2 * math.pi) - 1e-12)
    t_f = (2 * math.pi * k - phase0) / omega
    w_lo = np.searchsorted(s.t, t_f - period / 2, "left")
    w_hi = np.searchsorted(s.t, t_f + period / 2, "right")
    for j in range(n):
        w = slice(w_lo[j], w_hi[j])
        out["phase"][j] = _wrap((_peak_time(s.t[w], s.vx[w]) - t_f[j]) / period)
    return out


def settled_drift(values: dict[str, np.ndarray], diameter: float, velocity: float) -> float:
    """Largest change between the first and second half of the window of the per-period metrics,
    in units of D (x) or U (velocities)."""
    scale = {"x_pp": diameter, "vxre_pp": velocity, "vz_pp": velocity, "vz_mean": velocity}
    drift = 0.0
    for key, sc in scale.items():
        v = values[key]
        h = len(v) // 2
        if h == 0:
            continue
        drift = max(drift, abs(v[h:].mean() - v[:h].mean()) / sc)
    return drift


def collision_phases(starts: np.ndarray, t_start: float, period: float, n: int, phase0: float) -> list[float]:
    """Mean phase (fraction of the riser period, 0 at riser phase 0) of the j-th collision of each
    period; empty when there are none. When periods hold different counts, the last period's."""
    omega = 2 * math.pi / period
    per = [starts[(starts >= t_start + j * period) & (starts < t_start + (j + 1) * period)] for j in range(n)]
    phases = [np.mod((omega * ts + phase0) / (2 * math.pi), 1.0) for ts in per]
    counts = {len(ph) for ph in phases}
    if counts == {0}:
        return []
    if len(counts) > 1:
        return [float(x) for x in np.sort(phases[-1])]
    # circular mean of the j-th collision across periods
    arr = np.sort(np.array(phases), axis=1)
    ang = 2 * math.pi * arr
    mean = np.arctan2(np.sin(ang).mean(axis=0), np.cos(ang).mean(axis=0)) / (2 * math.pi)
    return [float(x) for x in np.mod(mean, 1.0)]


def _from(s: Series, t0: float) -> Series:
    """The samples of ``s`` from t0 on (the window's per-period values reach half a period
    before it at most), so that the work does not grow with the transient."""
    i = int(np.searchsorted(s.t, t0))
    return Series(t=s.t[i:], x_rel=s.x_rel[i:], vx_rel=s.vx_rel[i:], vx=s.vx[i:], vz=s.vz[i:])


def compute_metrics(
    s: Series,
    contact_starts: np.ndarray,
    t_end: float,
    period: float,
    n_periods: int,
    phase0: float,
    diameter: float,
    velocity: float,
) -> tuple[dict, float]:
    """Metrics (30)-(34) over the last n_periods before t_end (normalised as in the paper), and
    the drift of the per-period values (for the periodic-state check). In still fluid (``velocity``
    U = 0) the metrics over U are NaN (undefined) and the drift's velocity scale is
    ``velocity_scale``'s."""
    t_start = t_end - n_periods * period
    pp = per_period(_from(s, t_start - period), t_start, period, n_periods, phase0)
    n_col = int(np.sum((contact_starts >= t_start) & (contact_starts < t_end)))
    u = velocity if velocity > 0 else math.nan
    metrics = {
        "xr_am_over_D": float(pp["x_pp"].mean() / diameter),
        "phase": float(pp["phase"].mean()),
        "vpxre_am_over_U": float(pp["vxre_pp"].mean() / u),
        "vpz_ave_over_U": float(pp["vz_mean"].mean() / u),
        "vpz_am_over_U": float(pp["vz_pp"].mean() / u),
        "collisions_per_period": n_col / n_periods,
        "collision_phases": collision_phases(contact_starts, t_start, period, n_periods, phase0),
    }
    scale = velocity_scale(velocity, float(pp["vz_mean"].mean()), diameter, period)
    return metrics, settled_drift(pp, diameter, scale)


def velocity_scale(velocity: float, vz_mean: float, diameter: float, period: float) -> float:
    """The velocity the periodic-state and regime checks compare in: U, or in still fluid
    (U = 0) the settling speed |mean v_z|, at least D/T."""
    return velocity if velocity > 0 else max(abs(vz_mean), diameter / period)


def transient_periods(s: Series, period: float, total_periods: int, diameter: float, tol: float) -> int:
    """Number of initial periods after which the per-period peak-to-peak of x_rel stays within
    tol*D of its final value: the detected length of the transient."""
    pp = _ptp(s.x_rel, *_bounds(s.t, 0.0, period, total_periods))
    final = pp[-1]
    bad = np.nonzero(np.abs(pp - final) > tol * diameter)[0]
    return int(bad[-1] + 1) if len(bad) else 0
