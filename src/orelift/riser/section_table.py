"""Closure (b) of the 1-D riser from the two-way coupled section (docs/riser.md §1): a sweep of
flux-mode swarm sections over the in-situ concentration and the pump's flux (and optionally the
riser's vibration amplitude) made into the table of slip and -dp/dz that ``TableClosure`` reads.

Each section gives, over its averaging window, the slip u_f - v_s = (j_m - v_s)/eps (the riser's
w) and -dp/dz at its in-situ concentration (the swarm's own, which a whole number of particles
sets a little off the nominal ``swarm.concentration``). The table's first row, c = 0, is no
section's: there the pressure gradient is the water's weight and friction, and the slip is the
lowest row's carried to eps = 1 along the hindered-settling law the model's drag gives,
w(0) = w(c_1) (1 - c_1)^(1 - n) with Richardson & Zaki's n at the particle's Re_t — the one
extrapolation in the table, stated in its attributes.
"""

from __future__ import annotations

import json

import numpy as np
import xarray as xr

from orelift.config import ConfigError, load_case
from orelift.riser.closure import G, RichardsonZaki, fluid_friction_gradient

CONCENTRATION, FLUX, VIBRATION = "swarm.concentration", "flow.flux", "riser.motion.amplitude"


def section_table(sweep: xr.Dataset, name: str = "the sweep") -> xr.Dataset:
    """The closure table (``slip``, ``pressure_gradient`` over ``concentration``, ``mixture_flux``
    and, if the sweep has it as an axis, ``vibration_amplitude``) of a finished sweep store of
    flux-mode sections whose axes are ``swarm.concentration`` and ``flow.flux`` (a full product)."""
    if "spec_json" not in sweep.attrs:
        raise ConfigError(f"{name}: not a sweep store (orelift sweep writes one)")
    spec = json.loads(sweep.attrs["spec_json"])
    axes = list(spec["axes"])
    for axis in (CONCENTRATION, FLUX):
        if axis not in axes:
            raise ConfigError(f"{name}: a closure table needs '{axis}' as a sweep axis (has {axes})")
    extra = [a for a in axes if a not in (CONCENTRATION, FLUX, VIBRATION)]
    if extra:
        raise ConfigError(f"{name}: axes {extra} are not a closure table's (concentration, flux, vibration)")
    base = load_case(None, spec["base"])
    if base.flow.control != "flux":
        raise ConfigError(f"{name}: the sections must prescribe the mixture flux (flow.control = 'flux')")
    status = sweep["status"].values
    if not np.all(status == "ok"):
        bad = int(np.argmax(status != "ok"))
        raise ConfigError(f"{name}: case {bad} ended '{status[bad]}': every section must end 'ok'")
    nominal = np.unique(sweep[CONCENTRATION].values)
    fluxes = np.unique(sweep[FLUX].values)
    amplitudes = np.unique(sweep[VIBRATION].values) if VIBRATION in axes else np.array([np.nan])
    shape = (len(nominal) + 1, len(fluxes), len(amplitudes))
    slip, gradient, fraction = np.full(shape, np.nan), np.full(shape, np.nan), np.full(shape, np.nan)
    for k in range(sweep.sizes["case"]):
        row = sweep.isel(case=k)
        i = 1 + int(np.searchsorted(nominal, row[CONCENTRATION].item()))
        j = int(np.searchsorted(fluxes, row[FLUX].item()))
        a = int(np.searchsorted(amplitudes, row[VIBRATION].item())) if VIBRATION in axes else 0
        slip[i, j, a] = row["slip_velocity"].item()
        gradient[i, j, a] = row["pressure_gradient"].item()
        fraction[i, j, a] = row["solids_fraction"].item()
    if np.isnan(slip[1:]).any():
        raise ConfigError(
            f"{name}: the sweep must hold every (concentration, flux) pair (combine = 'product')"
        )
    c = np.concatenate([[0.0], fraction[1:].mean(axis=(1, 2))])
    if np.ptp(fraction[1:], axis=(1, 2)).max() > 1e-12:
        raise ConfigError(f"{name}: a row's sections differ in their in-situ concentration (swarm.length)")
    p, f = base.particle, base.fluid
    law = RichardsonZaki.for_particle(
        p.diameter, p.density, f.density, f.viscosity, base.forces.drag_law, 0.58, base.riser.diameter, 0.0
    )
    slip[0] = slip[1] * (1.0 - c[1]) ** (1.0 - law.exponent)
    for j, flux in enumerate(fluxes):
        friction = fluid_friction_gradient(
            flux, f.density, f.viscosity, base.riser.diameter, base.riser.roughness
        )
        gradient[0, j] = f.density * G + friction
    dims: tuple[str, ...] = ("concentration", "mixture_flux", "vibration_amplitude")
    coords = {"concentration": c, "mixture_flux": fluxes.astype(float)}
    if VIBRATION in axes:
        coords["vibration_amplitude"] = amplitudes.astype(float)
    else:
        dims, slip, gradient = dims[:2], slip[..., 0], gradient[..., 0]
    return xr.Dataset(
        {
            "slip": (dims, slip, {"units": "m/s", "long_name": "slip u_f - v_s = (j_m - v_s) / (1 - c)"}),
            "pressure_gradient": (dims, gradient, {"units": "Pa/m", "long_name": "-dp/dz"}),
        },
        coords=coords,
        attrs={
            "source": name,
            "c0_row": "not simulated: the water's weight and friction; the slip of the lowest row "
            f"carried to c = 0 along Richardson-Zaki, n = {law.exponent:.4g}",
        },
    )
