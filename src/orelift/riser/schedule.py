"""Time tables of the pump's mixture flux and the solids feed: a constant or a table read once.

As ``riser.motion.file`` tables are (``orelift.motion_table``): CSV with a header row of column
names and ``#`` comment lines allowed, or NetCDF with the variable over dimension ``time``; the
time axis finite and strictly increasing, the values finite, and every rule a table breaks is a
``ConfigError`` naming the file, the column and the rule. Between its rows a table is linear in
time (a spline would overshoot a stop into a negative flux); a table must cover the run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from orelift.errors import ConfigError
from orelift.motion_table import MotionTableError, read_columns


def _columns(path: Path) -> dict[str, np.ndarray]:
    """The table's columns (``orelift.motion_table.read_columns``), its time axis as ``t``."""
    try:
        cols = read_columns(path, "time", "table")
    except MotionTableError as exc:
        raise ConfigError(str(exc)) from None
    if "time" in cols and "t" not in cols:
        cols["t"] = cols.pop("time")
    return cols


def read_schedule(path: str | Path, column: str, unit: str, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """(t, value) of column ``column`` [``unit``] of a table over time: t strictly increasing from
    at most 0 to at least ``duration``, values finite and not negative."""
    p = Path(path)
    cols = _columns(p)
    for name in ("t", column):
        if name not in cols:
            raise ConfigError(
                f"table '{p}': no column '{name}' (has {list(cols)}; expected t [s], {column} [{unit}])"
            )
    t, v = cols["t"], cols[column]
    for name, x in (("t", t), (column, v)):
        if not np.all(np.isfinite(x)):
            row = int(np.argmin(np.isfinite(x))) + 1
            raise ConfigError(f"table '{p}', column '{name}': NaN or infinite value in data row {row}")
    bad = np.nonzero(np.diff(t) <= 0)[0]
    if len(bad):
        raise ConfigError(
            f"table '{p}', column 't' must increase strictly: data row {bad[0] + 2} ({t[bad[0] + 1]:g}) "
            f"follows {t[bad[0]]:g}"
        )
    if np.any(v < 0):
        row = int(np.argmax(v < 0)) + 1
        raise ConfigError(
            f"table '{p}', column '{column}' = {v[row - 1]:g} {unit} in data row {row}: must be >= 0 "
            "(a reversed flow is not modelled)"
        )
    if t[0] > 0.0 or t[-1] < duration * (1 - 1e-12):
        raise ConfigError(
            f"table '{p}' covers t = {t[0]:g} to {t[-1]:g} s but the run needs 0 to {duration:g} s "
            "(extend the table or shorten run.duration)"
        )
    return t.copy(), v.copy()
