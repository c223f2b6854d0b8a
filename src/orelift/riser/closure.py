"""The section closure of the 1-D riser: the slip w(c, j_m) of the drift flux and the section's
pressure gradient -dp/dz(c, j_m) (docs/riser.md §1).

A closure is any object with ``c_max``, ``slip``, ``pressure_gradient``, ``kernel_law`` (what the
compiled scheme evaluates) and ``covers`` (the states it is valid for): ``RichardsonZaki`` (the
model's own terminal velocity and exponent) and ``TableClosure`` (a table over (c, j_m[, vibration
amplitude]), e.g. from the two-way coupled swarm section, linear between its nodes and never
extrapolated).

Drift flux (Wallis 1969, ch. 4): the solids' velocity v_s = j_m - eps w with eps = 1 - c, j_m the
mixture's volume flux and w = v_f - v_s the slip. Richardson & Zaki (1954): a suspension settles
in still fluid (j_m = 0) at v_s = -v_t eps^n, so eps w = v_t eps^n and the solids flux is
c j_m - v_t c eps^n, the batch-settling flux of Kynch (1952).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from orelift.config import ConfigError
from orelift.physics.voidage import richardson_zaki_exponent, terminal_velocity
from orelift.riser.scheme import LAW_RICHARDSON_ZAKI, LAW_TABLE

G = 9.81


def fluid_friction_gradient(j: float, rho_f: float, mu_f: float, diameter: float, roughness: float) -> float:
    """The fluid's wall friction f_D rho_f j|j| / (2 D) [Pa/m], Darcy's f_D from ``fluids``
    (Clamond's solution of Colebrook's equation; 64/Re when laminar) at Re = rho_f |j| D / mu_f."""
    from fluids.friction import friction_factor

    re = rho_f * abs(j) * diameter / mu_f
    if re < 1e-9:
        return 0.0
    return friction_factor(Re=re, eD=roughness / diameter) * rho_f * j * abs(j) / (2.0 * diameter)


@dataclass(frozen=True)
class RichardsonZaki:
    """Slip w = v_t eps^(n - 1) (Richardson & Zaki 1954) with the particle's terminal velocity
    v_t (``orelift.physics.voidage.terminal_velocity``, the model's drag law without wall factors)
    and n from Re_t (``richardson_zaki_exponent``, Rowe 1987); -dp/dz = the mixture's weight
    (rho_f + c (rho_p - rho_f)) g plus the fluid's wall friction (``fluid_friction_gradient``).

    Packed bed: the scheme holds a cell at c_max. A packed bed on the foot stays at rest while its
    flux c_max (j_m - v_t eps_max^n) is not positive, i.e. until the pump's flux exceeds
    ``fluidisation_flux`` = v_t (1 - c_max)^n, the minimum fluidisation flux that Richardson &
    Zaki's bed-expansion law gives at the packed voidage; above it the bed expands and is lifted.
    """

    terminal_velocity: float
    exponent: float
    c_max: float
    rho_p: float
    rho_f: float
    mu_f: float
    diameter: float
    roughness: float

    @classmethod
    def for_particle(cls, d, rho_p, rho_f, mu_f, drag_law, c_max, diameter, roughness, v_t=None, n=None):
        """The closure of a particle (d, rho_p) in a fluid (rho_f, mu_f); ``v_t`` and ``n``
        override the model's values."""
        if v_t is None:
            v_t = terminal_velocity(d, rho_p, rho_f, mu_f, G, drag_law)
        if n is None:
            n = richardson_zaki_exponent(rho_f * d * v_t / mu_f)
        return cls(v_t, n, c_max, rho_p, rho_f, mu_f, diameter, roughness)

    @property
    def fluidisation_flux(self) -> float:
        """The pump flux above which a packed bed expands and is lifted [m/s]."""
        return self.terminal_velocity * (1.0 - self.c_max) ** self.exponent

    def slip(self, c, j):
        """w(c) [m/s] (j_m does not enter)."""
        return self.terminal_velocity * (1.0 - np.asarray(c, dtype=float)) ** (self.exponent - 1.0)

    def pressure_gradient(self, c, j):
        """-dp/dz [Pa/m] of cells at c with the pump's flux j (a scalar)."""
        weight = (self.rho_f + np.asarray(c, dtype=float) * (self.rho_p - self.rho_f)) * G
        return weight + fluid_friction_gradient(j, self.rho_f, self.mu_f, self.diameter, self.roughness)

    def kernel_law(self) -> tuple[int, np.ndarray, float]:
        """(law, parameters, largest c it holds for) of ``orelift.riser.scheme``."""
        return LAW_RICHARDSON_ZAKI, np.array([self.terminal_velocity, self.exponent]), self.c_max

    def covers(self, c, j):
        """Every state in [0, c_max] with j_m >= 0."""
        return (np.asarray(c) >= 0) & (np.asarray(c) <= self.c_max) & (np.asarray(j) >= 0)

    def describe(self) -> dict:
        return {
            "kind": "richardson_zaki",
            "terminal_velocity_m_s": self.terminal_velocity,
            "exponent": self.exponent,
            "c_max": self.c_max,
            "fluidisation_flux_m_s": self.fluidisation_flux,
        }


@dataclass(frozen=True)
class TableClosure:
    """Slip and -dp/dz tabulated over concentration c (from 0) and pump flux j_m, bilinear between
    the nodes (the scheme interpolates the same way), undefined outside them: the spec is refused
    where the pump flux or the feed's state leaves the table, and a run whose state does stops
    with status ``closure_range`` (where and when)."""

    concentration: np.ndarray
    mixture_flux: np.ndarray
    slip_table: np.ndarray  # (c, j_m) [m/s]
    pressure_table: np.ndarray  # (c, j_m) [Pa/m]
    c_max: float
    source: str = ""
    vibration: float | None = None

    def __post_init__(self):
        c, j = np.asarray(self.concentration, float), np.asarray(self.mixture_flux, float)
        name = self.source or "closure table"
        if len(c) < 2 or c[0] != 0.0 or np.any(np.diff(c) <= 0):
            raise ConfigError(
                f"{name}: the concentration axis must start at 0 (the single particle's slip) and "
                f"increase strictly, with at least 2 nodes (has {c.tolist()})"
            )
        if len(j) < 2 or np.any(np.diff(j) <= 0):
            raise ConfigError(
                f"{name}: the mixture_flux axis must increase strictly, with at least 2 nodes (has {j.tolist()})"
            )
        for var, arr in (("slip", self.slip_table), ("pressure_gradient", self.pressure_table)):
            if np.shape(arr) != (len(c), len(j)) or not np.all(np.isfinite(arr)):
                raise ConfigError(f"{name}: '{var}' must be finite over (concentration, mixture_flux)")

    @classmethod
    def read(cls, path: str | Path, c_max: float, vibration: float | None = None) -> TableClosure:
        """A NetCDF table: variables ``slip`` [m/s] and ``pressure_gradient`` [Pa/m] over
        dimensions ``concentration`` and ``mixture_flux`` (and optionally ``vibration_amplitude``
        [m], read linearly at ``vibration``, which must then be given and inside it)."""
        ds = load_table(path)
        if "vibration_amplitude" in ds.dims:
            a = ds["vibration_amplitude"].values
            if vibration is None or not a.min() <= vibration <= a.max():
                raise ConfigError(
                    f"closure.vibration_amplitude = {vibration}: the table '{path}' is over vibration amplitudes "
                    f"{a.min():g} to {a.max():g} m; give one inside them"
                )
        elif vibration is not None:
            raise ConfigError(
                f"closure.vibration_amplitude = {vibration:g}: the table '{path}' has no vibration axis"
            )
        return cls.at(ds, c_max, f"closure.table '{path}'", vibration)

    @classmethod
    def at(cls, ds, c_max: float, source: str, vibration: float | None = None) -> TableClosure:
        """The closure of a loaded table (``load_table``), read at ``vibration`` if it has that axis."""
        if vibration is not None:
            ds = ds.interp(vibration_amplitude=vibration)
        order = ("concentration", "mixture_flux")
        return cls(
            ds["concentration"].values.astype(float),
            ds["mixture_flux"].values.astype(float),
            ds["slip"].transpose(*order).values.astype(float),
            ds["pressure_gradient"].transpose(*order).values.astype(float),
            c_max,
            source,
            vibration,
        )

    def _bilinear(self, table, c, j):
        c = np.asarray(c, dtype=float)
        cs, js = self.concentration, self.mixture_flux
        kc = np.clip(np.searchsorted(cs, c, side="right") - 1, 0, len(cs) - 2)
        kj = int(np.clip(np.searchsorted(js, j, side="right") - 1, 0, len(js) - 2))
        sc = (c - cs[kc]) / (cs[kc + 1] - cs[kc])
        sj = (j - js[kj]) / (js[kj + 1] - js[kj])
        lo = table[kc, kj] + sj * (table[kc, kj + 1] - table[kc, kj])
        hi = table[kc + 1, kj] + sj * (table[kc + 1, kj + 1] - table[kc + 1, kj])
        out = lo + sc * (hi - lo)
        return np.where(self.covers(c, j), out, np.nan)

    def slip(self, c, j):
        """w(c, j_m) [m/s], NaN outside the table."""
        return self._bilinear(self.slip_table, c, j)

    def pressure_gradient(self, c, j):
        """-dp/dz [Pa/m], NaN outside the table."""
        return self._bilinear(self.pressure_table, c, j)

    @property
    def c_top(self) -> float:
        return min(self.c_max, float(self.concentration[-1]))

    def kernel_law(self) -> tuple[int, np.ndarray, float]:
        """(law, [nc, nj, c..., j..., w (c-major)], largest c it holds for)."""
        c, j = self.concentration, self.mixture_flux
        packed = np.concatenate([[len(c), len(j)], c, j, self.slip_table.ravel()])
        return LAW_TABLE, packed, self.c_top

    def covers(self, c, j):
        """States inside the table (and at most c_max)."""
        c = np.asarray(c, dtype=float)
        j_in = self.mixture_flux[0] <= j <= self.mixture_flux[-1]
        return (c >= 0) & (c <= self.c_top + 1e-12) & j_in

    def describe(self) -> dict:
        return {
            "kind": "table",
            "source": self.source,
            "concentration_range": [0.0, float(self.concentration[-1])],
            "mixture_flux_range_m_s": [float(self.mixture_flux[0]), float(self.mixture_flux[-1])],
            "vibration_amplitude_m": self.vibration,
            "c_max": self.c_max,
        }


@dataclass(frozen=True)
class VibrationProfile:
    """A table closure read at each cell's own vibration amplitude (the riser's modal motion at
    that elevation, ``orelift.motion_table.modal_amplitude``), the amplitudes rounded to LEVELS
    equal steps over the table's vibration axis (at most 1/(2 LEVELS) of it off): one flux
    function per level used, each cell its level (``cell_level``, what the scheme reads)."""

    levels: tuple[TableClosure, ...]
    cell_level: np.ndarray  # (cells,) index into levels
    amplitude: np.ndarray  # (cells,) the cells' own amplitudes [m]
    source: str

    LEVELS = 64

    @classmethod
    def read(
        cls, path: str | Path, c_max: float, amplitude: np.ndarray, elevations: np.ndarray
    ) -> VibrationProfile:
        """The table at ``path`` (with a ``vibration_amplitude`` axis covering every cell's
        ``amplitude``; the cells at ``elevations``, for the message) read at each level used."""
        ds = load_table(path)
        source = f"closure.table '{path}'"
        if "vibration_amplitude" not in ds.dims:
            raise ConfigError(f"closure.vibration_shapes: the table '{path}' has no vibration axis")
        a = ds["vibration_amplitude"].values
        lo, hi = float(a.min()), float(a.max())
        outside = np.nonzero((amplitude < lo) | (amplitude > hi))[0]
        if len(outside):
            k = outside[0]
            raise ConfigError(
                f"closure.vibration_shapes: the riser vibrates with A = {amplitude[k]:.4g} m at z = "
                f"{elevations[k]:g} m, outside the table '{path}' (vibration amplitudes {lo:g} to {hi:g} m)"
            )
        steps = (
            np.rint((amplitude - lo) / (hi - lo) * cls.LEVELS).astype(np.int64)
            if hi > lo
            else np.zeros(len(amplitude), np.int64)
        )
        used, cell_level = np.unique(steps, return_inverse=True)
        levels = tuple(TableClosure.at(ds, c_max, source, lo + (hi - lo) * k / cls.LEVELS) for k in used)
        return cls(levels, cell_level.astype(np.int64), np.asarray(amplitude, dtype=float), source)

    @property
    def c_max(self) -> float:
        return self.levels[0].c_max

    @property
    def concentration(self) -> np.ndarray:
        return self.levels[0].concentration

    @property
    def mixture_flux(self) -> np.ndarray:
        return self.levels[0].mixture_flux

    def _per_cell(self, method: str, c, j):
        c = np.asarray(c, dtype=float)
        values = np.stack([getattr(level, method)(c, j) for level in self.levels])
        return np.take_along_axis(values, self.cell_level[None, :], axis=0)[0]

    def slip(self, c, j):
        """w of each cell at its level (c: one value per cell) [m/s], NaN outside the table."""
        return self._per_cell("slip", c, j)

    def pressure_gradient(self, c, j):
        """-dp/dz of each cell at its level [Pa/m], NaN outside the table."""
        return self._per_cell("pressure_gradient", c, j)

    def kernel_law(self) -> tuple[int, np.ndarray, float]:
        """(LAW_TABLE, one row of ``TableClosure.kernel_law``'s work per level, largest c)."""
        rows = [level.kernel_law() for level in self.levels]
        return LAW_TABLE, np.stack([w for _, w, _ in rows]), rows[0][2]

    def covers(self, c, j):
        return self.levels[0].covers(c, j)

    def describe(self) -> dict:
        return {
            **self.levels[0].describe(),
            "kind": "table_vibration_profile",
            "vibration_amplitude_m": {"min": float(self.amplitude.min()), "max": float(self.amplitude.max())},
            "vibration_levels": len(self.levels),
        }


def load_table(path: str | Path):
    """The closure table at ``path`` (``TableClosure.read``'s variables), loaded."""
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise ConfigError(f"closure.table '{p}' does not exist")
    try:
        ds = xr.load_dataset(p)
    except (OSError, ValueError) as exc:
        raise ConfigError(f"closure.table '{p}' is not a readable NetCDF file: {exc}") from None
    for var in ("slip", "pressure_gradient"):
        if var not in ds:
            raise ConfigError(f"closure.table '{p}': no variable '{var}' (has {list(ds.data_vars)})")
    return ds


def drift_flux(closure, c, j):
    """The solids flux c (j_m - eps w) [m/s] of ``closure`` (NumPy)."""
    c = np.asarray(c, dtype=float)
    return c * (j - (1.0 - c) * closure.slip(c, j))


def inflow_state(closure, q: float, j: float) -> float:
    """The lowest c in [0, c_top] whose flux f(c, j_m) equals the feed's q (the state a feed
    enters at), or NaN if the pump cannot carry it (f < q at every c)."""
    _, _, c_top = closure.kernel_law()
    if q <= 0.0:
        return 0.0
    cs = np.linspace(0.0, c_top, 4097)
    f = drift_flux(closure, cs, j) - q
    above = np.nonzero(f >= 0)[0]
    if not len(above):
        return math.nan
    k = above[0]
    lo, hi = cs[k - 1], cs[k]
    for _ in range(60):  # bisection on the first crossing
        mid = 0.5 * (lo + hi)
        if drift_flux(closure, mid, j) - q >= 0:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi)
