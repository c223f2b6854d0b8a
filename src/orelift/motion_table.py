"""Riser motion from analysis data: tabulated axis offsets and modal vibration (docs/model.md §1.1).

A table is read once (CSV with a header row of column names, ``#`` comment lines allowed; or
NetCDF), checked, and turned into C2 cubic splines (``scipy.interpolate.CubicSpline``: periodic
when the record is, else not-a-knot), packed as the spline record that the compiled
``orelift.physics.flow.tabulated_axis`` / ``modal_axis`` evaluate with exact derivatives. Every
rule a table breaks is a ``MotionTableError`` naming the file, the column and the rule.
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from orelift.physics.flow import H_KNOTS, H_PERIOD, H_PERIODIC, H_T0, MODAL_ROWS, SHAPE_ROW, SPLINE_ROWS

MIN_SAMPLES = 4  # a cubic spline with a free end condition needs four points


class MotionTableError(ValueError):
    """A motion table that breaks a rule (the message names the file, the column and the rule)."""


@dataclass(frozen=True)
class MotionRecord:
    """A motion table packed for the kernel, with what the rest of the package needs to know."""

    array: np.ndarray  # the spline record (rank 2 tabulated, rank 3 modal)
    digest: str  # sha256 of the file(s)
    t_range: tuple[float, float]
    period: float | None  # the record's period when periodic
    dominant_frequency: float  # the spectral peak of the axis motion [Hz]
    amplitude: float  # half the peak-to-peak axis offset (largest over elevation for a modal one) [m]
    z_range: tuple[float, float] | None = None  # elevations the mode shapes cover (modal)


def read_columns(path: Path, dim: str, what: str = "motion table") -> dict[str, np.ndarray]:
    """The columns of a CSV file (a header row of names, ``#`` comment lines), or the variables
    along dimension ``dim`` of a NetCDF file; a ``MotionTableError`` naming the ``what`` and the
    rule it breaks."""
    if path.is_dir():
        raise MotionTableError(f"{what} '{path}' is a folder; name a CSV or NetCDF file")
    if not path.is_file():
        raise MotionTableError(f"{what} '{path}' does not exist")
    if path.suffix.lower() in (".nc", ".nc4", ".netcdf"):
        import xarray as xr

        try:
            with xr.open_dataset(path) as ds:
                if dim not in ds.dims:
                    raise MotionTableError(
                        f"{what} '{path}': no dimension '{dim}' (has {sorted(map(str, ds.dims))})"
                    )
                cols = {dim: np.asarray(ds[dim].values, dtype=float)}
                cols.update(
                    {
                        str(k): np.asarray(v.values, dtype=float)
                        for k, v in ds.data_vars.items()
                        if v.dims == (dim,)
                    }
                )
                return cols
        except (OSError, ValueError) as exc:
            if isinstance(exc, MotionTableError):
                raise
            raise MotionTableError(f"{what} '{path}' is not a readable NetCDF file: {exc}") from None
    try:
        text = path.read_text()
    except UnicodeDecodeError:
        raise MotionTableError(
            f"{what} '{path}' is not a text CSV file (and not NetCDF by its suffix: .nc, .nc4, .netcdf)"
        ) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise MotionTableError(f"{what} '{path}' is empty")
    names = [n.strip() for n in lines[0].split(",")]
    rows = []
    for i, ln in enumerate(lines[1:], start=2):
        cells = ln.split(",")
        if len(cells) != len(names):
            raise MotionTableError(
                f"{what} '{path}': data row {i - 1} has {len(cells)} values for {len(names)} columns"
            )
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise MotionTableError(
                f"{what} '{path}': data row {i - 1} is not numbers: {ln.strip()!r}"
            ) from None
    data = np.array(rows, dtype=float).reshape(len(rows), len(names))
    return {n: data[:, j] for j, n in enumerate(names)}


def _require(cols: dict, path: Path, name: str, allowed: str) -> np.ndarray:
    if name not in cols:
        raise MotionTableError(
            f"motion table '{path}': no column '{name}' (has {list(cols)}; expected {allowed})"
        )
    return cols[name]


def _check_axis(path: Path, name: str, v: np.ndarray) -> None:
    """The sample axis (time or elevation): enough samples, finite, strictly increasing."""
    if len(v) < MIN_SAMPLES:
        raise MotionTableError(
            f"motion table '{path}', column '{name}': {len(v)} samples, at least {MIN_SAMPLES} needed"
        )
    if not np.all(np.isfinite(v)):
        raise MotionTableError(
            f"motion table '{path}', column '{name}': NaN or infinite values (row {int(np.argmin(np.isfinite(v))) + 1})"
        )
    bad = np.nonzero(np.diff(v) <= 0)[0]
    if len(bad):
        raise MotionTableError(
            f"motion table '{path}', column '{name}' must increase strictly: "
            f"row {bad[0] + 2} ({v[bad[0] + 1]:g}) follows {v[bad[0]]:g}"
        )


def _check_values(path: Path, name: str, v: np.ndarray, periodic: bool) -> np.ndarray:
    if not np.all(np.isfinite(v)):
        raise MotionTableError(
            f"motion table '{path}', column '{name}': NaN or infinite values (row {int(np.argmin(np.isfinite(v))) + 1})"
        )
    if periodic:
        span = max(np.ptp(v), 1e-300)
        if abs(v[-1] - v[0]) > 1e-9 * span:
            raise MotionTableError(
                f"motion table '{path}', column '{name}': a periodic record must end where it "
                f"starts (last sample {v[-1]:g}, first {v[0]:g}; repeat the first row at t0 + period)"
            )
        v = v.copy()
        v[-1] = v[0]
    return v


def _coefficients(t: np.ndarray, v: np.ndarray, periodic: bool) -> np.ndarray:
    """(4, n - 1) cubic coefficients on each interval, highest power first."""
    return CubicSpline(t, v, bc_type="periodic" if periodic else "not-a-knot").c


def _record(t: np.ndarray, x: np.ndarray, y: np.ndarray, periodic: bool, width: int, rows: int) -> np.ndarray:
    rec = np.zeros((rows, width))
    n = len(t)
    rec[H_KNOTS, 0], rec[H_PERIODIC, 0], rec[H_T0, 0], rec[H_PERIOD, 0] = (
        n,
        float(periodic),
        t[0],
        t[-1] - t[0],
    )
    rec[0, 1 : n + 1] = t
    rec[1:5, 1:n] = _coefficients(t, x, periodic)
    rec[5:9, 1:n] = _coefficients(t, y, periodic)
    return rec


def dominant_frequency(t: np.ndarray, x: np.ndarray, y: np.ndarray) -> float:
    """Frequency of the largest peak of the axis motion's power spectrum (x and y together) [Hz]:
    resampled on a uniform grid, mean removed, Hann window, refined by a parabola through the log
    power of the peak bin and its neighbours (a bias below 1e-3 of a bin, 1/(t_end - t0))."""
    n = max(len(t), 64)
    tu = np.linspace(t[0], t[-1], n)
    window = np.hanning(n)
    power = np.zeros(n // 2 + 1)
    for v in (x, y):
        vu = np.interp(tu, t, v)
        power += np.abs(np.fft.rfft((vu - vu.mean()) * window)) ** 2
    df = 1.0 / ((tu[1] - tu[0]) * n)
    k = int(np.argmax(power[1:])) + 1
    if power[k] == 0.0:
        return math.nan
    shift = 0.0
    if k < len(power) - 1:
        a, b, c = np.log(power[k - 1 : k + 2] + 1e-300)
        if a - 2 * b + c < 0:
            shift = 0.5 * (a - c) / (a - 2 * b + c)
    return (k + shift) * df


def _digest(*paths: Path) -> str:
    h = hashlib.sha256()
    for p in paths:
        h.update(p.read_bytes())
    return h.hexdigest()


def _history_columns(cols: dict, path: Path, mode: str) -> tuple[np.ndarray, np.ndarray]:
    """The time history (q_x, q_y) of one mode: column ``mode`` (x only) or ``mode_x``/``mode_y``."""
    zero = np.zeros_like(cols["t"])
    if mode in cols:
        return cols[mode], zero
    if f"{mode}_x" in cols or f"{mode}_y" in cols:
        return cols.get(f"{mode}_x", zero), cols.get(f"{mode}_y", zero)
    raise MotionTableError(
        f"motion table '{path}': no column '{mode}' (or '{mode}_x', '{mode}_y') for the mode "
        f"of that name in the shapes table (has {list(cols)})"
    )


@functools.lru_cache(maxsize=32)
def _tabulated(path: str, periodic: bool, _stamp) -> MotionRecord:
    p = Path(path)
    cols = read_columns(p, "time")
    if "time" in cols and "t" not in cols:
        cols["t"] = cols.pop("time")
    allowed = "t, x and optionally y [s, m]"
    t = _require(cols, p, "t", allowed)
    _check_axis(p, "t", t)
    x = _check_values(p, "x", _require(cols, p, "x", allowed), periodic)
    y = _check_values(p, "y", cols["y"], periodic) if "y" in cols else np.zeros_like(t)
    extra = sorted(set(cols) - {"t", "x", "y"})
    if extra:
        raise MotionTableError(f"motion table '{p}': unexpected columns {extra} (expected {allowed})")
    return MotionRecord(
        array=_record(t, x, y, periodic, len(t) + 1, SPLINE_ROWS),
        digest=_digest(p),
        t_range=(float(t[0]), float(t[-1])),
        period=float(t[-1] - t[0]) if periodic else None,
        dominant_frequency=dominant_frequency(t, x, y),
        amplitude=0.5 * float(max(np.ptp(x), np.ptp(y))),
    )


def _modal_columns(ps: Path, ph: Path, periodic: bool):
    """(z, t, [(mode, phi, q_x, q_y), ...]) of a modal motion's shapes and histories, checked."""
    sc = read_columns(ps, "elevation")
    if "elevation" in sc and "z" not in sc:
        sc["z"] = sc.pop("elevation")
    z = _require(sc, ps, "z", "z and one column per mode shape [m, -]")
    _check_axis(ps, "z", z)
    names = [k for k in sc if k != "z"]
    if not names:
        raise MotionTableError(f"motion table '{ps}': no mode shape columns beside 'z'")
    hc = read_columns(ph, "time")
    if "time" in hc and "t" not in hc:
        hc["t"] = hc.pop("time")
    t = _require(hc, ph, "t", "t, then per mode <name> or <name>_x/<name>_y [s, m]")
    _check_axis(ph, "t", t)
    modes = []
    for mode in names:
        phi = _check_values(ps, mode, sc[mode], False)
        qx, qy = _history_columns(hc, ph, mode)
        name = mode if mode in hc else f"{mode}_x"
        modes.append(
            (mode, phi, _check_values(ph, name, qx, periodic), _check_values(ph, f"{mode}_y", qy, periodic))
        )
    return z, t, modes


def _offsets(phis: list[np.ndarray], modes: list) -> tuple[np.ndarray, np.ndarray]:
    """The axis offsets x, y (elevation, time) of the modes' shapes ``phis`` at some elevations."""
    x = sum(
        (np.outer(phi, qx) for phi, (_, _, qx, _) in zip(phis, modes)),
        np.zeros((len(phis[0]), len(modes[0][2]))),
    )
    y = sum((np.outer(phi, qy) for phi, (_, _, _, qy) in zip(phis, modes)), np.zeros_like(x))
    return x, y


@functools.lru_cache(maxsize=32)
def _modal(shapes: str, histories: str, periodic: bool, _stamp) -> MotionRecord:
    ps, ph = Path(shapes), Path(histories)
    z, t, modes = _modal_columns(ps, ph, periodic)
    width = max(len(t), len(z)) + 1
    rec = np.zeros((len(modes), MODAL_ROWS, width))
    for k, (_, phi, qx, qy) in enumerate(modes):
        rec[k, :SPLINE_ROWS] = _record(t, qx, qy, periodic, width, SPLINE_ROWS)
        rec[k, SHAPE_ROW, 0] = len(z)
        rec[k, SHAPE_ROW, 1 : len(z) + 1] = z
        rec[k, SHAPE_ROW + 1 : SHAPE_ROW + 5, 1 : len(z)] = _coefficients(z, phi, False)
    x, y = _offsets([phi for _, phi, _, _ in modes], modes)  # (elevation, time) at the table's samples
    antinode = int(np.argmax(np.ptp(x, axis=1) + np.ptp(y, axis=1)))
    return MotionRecord(
        array=rec,
        digest=_digest(ps, ph),
        t_range=(float(t[0]), float(t[-1])),
        period=float(t[-1] - t[0]) if periodic else None,
        dominant_frequency=dominant_frequency(t, x[antinode], y[antinode]),
        amplitude=0.5 * float(max(np.ptp(x, axis=1).max(), np.ptp(y, axis=1).max())),
        z_range=(float(z[0]), float(z[-1])),
    )


def modal_amplitude(shapes: str | Path, histories: str | Path, elevations: np.ndarray) -> np.ndarray:
    """Half the peak-to-peak axis offset (the larger of x and y, over the histories' samples) of the
    modal motion at ``elevations``, the shapes read between their nodes as the kernel reads them
    (not-a-knot cubic splines); a ``MotionTableError`` when an elevation lies outside the shapes."""
    ps, ph = Path(shapes), Path(histories)
    z, _, modes = _modal_columns(ps, ph, False)
    elevations = np.asarray(elevations, dtype=float)
    if elevations.min() < z[0] or elevations.max() > z[-1]:
        raise MotionTableError(
            f"motion table '{ps}': the mode shapes cover z = {z[0]:g} to {z[-1]:g} m, not the "
            f"elevations {elevations.min():g} to {elevations.max():g} m asked for"
        )
    x, y = _offsets([CubicSpline(z, phi)(elevations) for _, phi, _, _ in modes], modes)
    return 0.5 * np.maximum(np.ptp(x, axis=1), np.ptp(y, axis=1))


def _stamp(*paths: Path):
    """What identifies a file's version for the cache: its size and modification time."""
    return tuple((p.stat().st_size, p.stat().st_mtime_ns) if p.is_file() else None for p in paths)


def tabulated_record(path: str | Path, periodic: bool) -> MotionRecord:
    """The record of a table of the axis offset x_c(t)[, y_c(t)] (columns t, x[, y], SI)."""
    p = Path(path).resolve()
    return _tabulated(str(p), periodic, _stamp(p))


def modal_record(shapes: str | Path, histories: str | Path, periodic: bool) -> MotionRecord:
    """The record of a modal motion x_c(z, t) = sum_k phi_k(z) q_k(t): mode shapes (columns z
    and one per mode) and their time histories (columns t, then <mode> or <mode>_x/<mode>_y)."""
    ps, ph = Path(shapes).resolve(), Path(histories).resolve()
    return _modal(str(ps), str(ph), periodic, _stamp(ps, ph))
