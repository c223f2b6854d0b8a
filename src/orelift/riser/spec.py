"""The inputs of a 1-D riser run: typed, validated, TOML in (``orelift riser SPEC.toml``).

Every quantity is SI except the solids feed, in t/h. The defaults are the paper's pipe (D = 0.1 m),
particle (d = 15 mm, 2000 kg/m^3) and fluid (``orelift.config``) in a 2 km riser; the pump's flux,
2 m/s (about three terminal velocities, so that the solids rise at about 1.4 m/s), and the feed,
4 t/h (about 5 % solids by volume), are this model's choices.
"""

from __future__ import annotations

import functools
import math
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from orelift.config import ConfigError, dotted_keys, relative_to, unknown_key
from orelift.config import Fluid as _CaseFluid
from orelift.config import Particle as _CaseParticle
from orelift.config import Riser as _CaseRiser

Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
PACKING_BOUND = 0.74  # the densest packing of equal spheres (Kepler; Hales 2005)


def _default(model, name):
    return model.model_fields[name].default


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_assignment=True)


class Pipe(_Section):
    """The vertical riser."""

    length: Positive = Field(2000.0, description="riser length L [m]")
    diameter: Positive = Field(_default(_CaseRiser, "diameter"), description="inner diameter D [m]")
    roughness: NonNegative = Field(4.5e-5, description="wall roughness (commercial steel) [m]")


class Particle(_Section):
    """The ore particles (one size)."""

    diameter: Positive = Field(_default(_CaseParticle, "diameter"), description="d [m]")
    density: Positive = Field(_default(_CaseParticle, "density"), description="rho_p [kg/m^3]")


class Fluid(_Section):
    """The carrier liquid."""

    density: Positive = Field(_default(_CaseFluid, "density"), description="rho_f [kg/m^3]")
    viscosity: Positive = Field(_default(_CaseFluid, "viscosity"), description="mu_f [Pa s]")


class Pump(_Section):
    """The mixture's volume flux j_m(t), uniform along the riser: a constant or a table."""

    flux: Annotated[float, Field(allow_inf_nan=False)] | None = Field(
        None, description="constant j_m [m/s] (default 2.0 when no file is given)"
    )
    file: str | None = Field(
        None,
        description="table of j_m(t): CSV columns t [s], flux [m/s] (or NetCDF over time); linear between rows",
    )


class Feed(_Section):
    """The solids fed at the riser's foot: a constant or a table."""

    rate: Annotated[float, Field(allow_inf_nan=False)] | None = Field(
        None, description="constant solids feed [t/h] (default 4.0 when no file is given)"
    )
    file: str | None = Field(
        None,
        description="table of the feed: CSV columns t [s], rate [t/h] (or NetCDF over time); linear between rows",
    )


class Closure(_Section):
    """The slip and pressure-gradient closure of the section."""

    kind: Literal["richardson_zaki", "table"] = Field(
        "richardson_zaki",
        description="'richardson_zaki': w = v_t eps^(n-1) from the model's drag law; 'table': slip and "
        "-dp/dz tabulated over (concentration, mixture_flux[, vibration_amplitude]) in closure.table",
    )
    c_max: float = Field(0.58, description="packing limit, 0 < c_max < 0.74 [-]")
    drag_law: Literal["paper", "clift_gauvin", "stokes"] = Field(
        "paper", description="drag law of the terminal velocity (richardson_zaki; as forces.drag_law)"
    )
    terminal_velocity: Positive | None = Field(
        None, description="v_t overriding the drag law's (richardson_zaki) [m/s]"
    )
    exponent: Positive | None = Field(
        None, description="Richardson-Zaki n overriding the one of Re_t (richardson_zaki) [-]"
    )
    table: str | None = Field(None, description="NetCDF closure table (kind 'table')")
    vibration_amplitude: NonNegative | None = Field(
        None, description="vibration amplitude at which a table with that axis is read [m]"
    )
    vibration_shapes: str | None = Field(
        None,
        description="the riser's mode shapes (as riser.motion.shapes of a modal motion, z from the foot [m]): "
        "a table with a vibration axis is read in each cell at the amplitude there",
    )
    vibration_histories: str | None = Field(
        None, description="the modes' time histories (as riser.motion.file of a modal motion)"
    )

    @model_validator(mode="after")
    def _packing(self):
        if not 0.0 < self.c_max < PACKING_BOUND:
            raise ValueError(
                f"closure.c_max = {self.c_max:g} must lie in (0, {PACKING_BOUND}) (0.74: the densest packing of spheres)"
            )
        return self


class Initial(_Section):
    """The solids in the riser at t = 0."""

    concentration: Literal["steady"] | Annotated[float, Field(ge=0, allow_inf_nan=False)] = Field(
        "steady",
        description="'steady': uniform at the state the feed enters at, t = 0 (steady operation); or a "
        "uniform concentration [-]",
    )


class Grid(_Section):
    """The finite-volume discretisation."""

    cell_size: Positive = Field(1.0, description="dz [m] (the riser length is rounded to whole cells)")
    order: Literal[1, 2] = Field(2, description="1: Godunov; 2: MUSCL reconstruction with SSP-RK2")
    limiter: Literal["minmod", "van_leer"] = Field("minmod", description="slope limiter (order 2)")
    cfl: Annotated[float, Field(gt=0, le=0.5)] = Field(0.45, description="Courant number (at most 0.5) [-]")


class Run(_Section):
    """Length of the run and output sampling."""

    duration: Positive = Field(3600.0, description="simulated time [s]")
    output_interval: Positive = Field(10.0, description="sampling interval of c(z, t) and the series [s]")
    max_events: Annotated[int, Field(ge=1)] = Field(100_000, description="packing events kept [-]")


class RiserSpec(_Section):
    """A 1-D transient riser run (``orelift.riser.simulate_riser``)."""

    pipe: Pipe = Field(default_factory=Pipe)
    particle: Particle = Field(default_factory=Particle)
    fluid: Fluid = Field(default_factory=Fluid)
    pump: Pump = Field(default_factory=Pump)
    feed: Feed = Field(default_factory=Feed)
    closure: Closure = Field(default_factory=Closure)
    initial: Initial = Field(default_factory=Initial)
    grid: Grid = Field(default_factory=Grid)
    run: Run = Field(default_factory=Run)

    @model_validator(mode="after")
    def _rules(self):
        for section, key, default, unit in (("pump", "flux", 2.0, "m/s"), ("feed", "rate", 4.0, "t/h")):
            obj = getattr(self, section)
            value = getattr(obj, key)
            if value is not None and obj.file is not None:
                raise ValueError(f"{section}.{key} and {section}.file: give one of them")
            if value is None and obj.file is None:
                object.__setattr__(obj, key, default)
            elif value is not None and value < 0:
                raise ValueError(
                    f"{section}.{key} = {value:g} {unit}: must be >= 0 (a reversed flow is not modelled)"
                )
        c = self.closure
        if c.kind == "table" and c.table is None:
            raise ValueError("closure.table is required for closure.kind = 'table'")
        if (c.vibration_shapes is None) != (c.vibration_histories is None):
            raise ValueError("closure.vibration_shapes and closure.vibration_histories: give both or neither")
        if c.vibration_shapes is not None and c.vibration_amplitude is not None:
            raise ValueError(
                "closure.vibration_amplitude and closure.vibration_shapes: give one of them (one amplitude "
                "for the whole riser, or the modal motion's at each elevation)"
            )
        if c.kind == "richardson_zaki":
            for key in ("table", "vibration_amplitude", "vibration_shapes"):
                if getattr(c, key) is not None:
                    raise ValueError(f"closure.{key} is read only by closure.kind = 'table'")
        if c.kind == "table":
            for key in ("terminal_velocity", "exponent"):
                if getattr(c, key) is not None:
                    raise ValueError(f"closure.{key} is read only by closure.kind = 'richardson_zaki'")
        if isinstance(self.initial.concentration, float) and self.initial.concentration > c.c_max:
            raise ValueError(
                f"initial.concentration = {self.initial.concentration:g} must not exceed closure.c_max = {c.c_max:g}"
            )
        if self.cells < 3:
            raise ValueError(
                f"grid.cell_size = {self.grid.cell_size:g} m gives {self.cells} cells over pipe.length = "
                f"{self.pipe.length:g} m; at least 3 are needed"
            )
        if self.run.output_interval > self.run.duration:
            raise ValueError(
                f"run.output_interval = {self.run.output_interval:g} s must not exceed run.duration = {self.run.duration:g} s"
            )
        return self

    @property
    def cells(self) -> int:
        return max(1, round(self.pipe.length / self.grid.cell_size))

    @property
    def area(self) -> float:
        return math.pi / 4.0 * self.pipe.diameter**2


SPEC_FILE_KEYS = (
    ("pump", "file"),
    ("feed", "file"),
    ("closure", "table"),
    ("closure", "vibration_shapes"),
    ("closure", "vibration_histories"),
)


@functools.cache
def spec_keys() -> tuple[str, ...]:
    """Every settable dotted key of a riser spec, e.g. ``pump.flux``."""
    return tuple(dotted_keys(RiserSpec))


def _format_error(exc: ValidationError) -> str:
    lines = []
    for e in exc.errors():
        key = ".".join(str(p) for p in e["loc"] if not str(p).startswith(("float", "literal", "constrained")))
        if e["type"] == "extra_forbidden":
            lines.append(unknown_key(key, spec_keys()))
        elif not key or e["type"] == "value_error":
            lines.append(e["msg"].removeprefix("Value error, "))
        else:
            lines.append(f"{key} = {e['input']!r}: {e['msg']}")
    return "invalid riser spec: " + "; ".join(dict.fromkeys(lines))


def make_spec(data: dict[str, Any] | None = None) -> RiserSpec:
    """Validate a nested dict into a ``RiserSpec``, raising ``ConfigError`` on bad input."""
    try:
        return RiserSpec.model_validate(data or {})
    except ValidationError as exc:
        raise ConfigError(_format_error(exc)) from None


def load_spec(path: str | Path | None = None, overrides: dict[str, Any] | None = None) -> RiserSpec:
    """Read a TOML riser spec (the built-in defaults when ``path`` is None) and apply dotted
    overrides (``{"pump.flux": 2.5}``; setting ``pump.flux`` or ``feed.rate`` replaces a table the
    spec names); files it names are taken from its folder."""
    data: dict[str, Any] = {}
    if path is not None:
        p = Path(path)
        try:
            data = tomllib.loads(p.read_text())
        except FileNotFoundError:
            raise ConfigError(f"riser spec '{p}' does not exist") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"riser spec '{p}' is not valid TOML: {exc}") from None
        for section, key in SPEC_FILE_KEYS:
            sec = data.get(section, {})
            if isinstance(sec, dict) and isinstance(sec.get(key), str):
                sec[key] = relative_to(sec[key], p.parent)
    known = set(spec_keys())
    for key, value in (overrides or {}).items():
        if key not in known:
            raise ConfigError(unknown_key(key, known))
        node = data
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
        if leaf == "flux" and parents == ["pump"]:
            data["pump"].pop("file", None)
        if leaf == "rate" and parents == ["feed"]:
            data["feed"].pop("file", None)
    return make_spec(data)
