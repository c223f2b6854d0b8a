"""Load and wear on the riser wall from a run's wall contacts over the metric window
(docs/model.md §6.2).

One particle: every particle of the solids flow is taken to move as the simulated one (a dilute
flow: no particle-particle interaction). A solids mass flow Q_s carries N = Q_s/m_p particles a
second; each spends 1/v_pz,ave seconds in a metre of riser and hits the wall c = (collisions per
period) f times a second there, so the wall of one metre takes N c / v_pz,ave impacts a second.
A swarm: its section of length L is the flow, so the wall of one metre takes its window's
impacts / (window L) a second, at the solids flow the swarm carries. Each impact removes
E(U, alpha) m_p of wall (``orelift.physics.erosion``, U the impact speed relative to the wall,
alpha its angle to the surface, m_p the mass of the particle that hits); spread over the
circumference sector where it hits and divided by the wall density, that is a thinning rate.
"""

from __future__ import annotations

import math

import numpy as np

from orelift.physics.erosion import VALIDITY, dnv_erosion_ratio, finnie_erosion_ratio, oka_erosion_ratio

SECONDS_PER_YEAR = 365.25 * 24 * 3600


def erosion_ratio(case, speed, alpha, diameter):
    """E [kg of wall per kg of particles] of ``wear.model`` at impact speed [m/s] and angle to the
    surface [rad] of particles of ``diameter`` [m] (``orelift.physics.erosion``)."""
    w = case.wear
    if w.model == "oka2005":
        return oka_erosion_ratio(speed, alpha, diameter, w.wall_hardness, w.wall_density)
    if w.model == "finnie1960":
        return finnie_erosion_ratio(speed, alpha, w.flow_stress, w.wall_density)
    return dnv_erosion_ratio(speed, alpha, w.erosion_constant, w.velocity_exponent)


WEAR_NAMES = (
    "impacts_per_metre_per_second",
    "mean_impact_speed",
    "mean_impact_angle",
    "max_thinning_mm_per_year",
    "mean_thinning_mm_per_year",
)


def wall_wear(case, contacts, vpz_ave: float) -> dict:
    """The wear of a single-particle run (``wear_map``) at the solids flow ``wear.solids_flow``.
    ``contacts``: the contacts' columns over the window; ``vpz_ave``: the mean lifting velocity [m/s]."""
    m_p = case.particle.density * math.pi * case.particle.diameter**3 / 6
    particles_per_s = case.wear.solids_flow * 1000.0 / 3600.0 / m_p
    n = len(contacts["theta"])
    per_particle = n / case.run.averaging_periods * case.frequency  # impacts a second
    impacts = particles_per_s * per_particle / vpz_ave if vpz_ave > 0 else math.nan
    return wear_map(case, contacts, impacts, np.full(n, m_p), np.full(n, case.particle.diameter))


def swarm_wall_wear(case, contacts, masses, diameters) -> dict:
    """The wear of a swarm (``wear_map``): the wall contacts of its section over the window
    (``contacts``), each by a particle of mass ``masses`` [kg] and diameter ``diameters`` [m];
    its solids flow is the swarm's own."""
    window = case.run.averaging_periods * case.period
    return wear_map(case, contacts, len(contacts) / (window * case.swarm.length), masses, diameters)


def wear_map(case, contacts, impacts: float, masses, diameters) -> dict:
    """Impacts per metre of riser per second (``impacts``), the mean impact speed [m/s] and angle
    [degree], the thinning rate per circumference sector (``sector_theta`` its centre in
    degrees, from +x in the riser's frame; ``thinning_mm_per_year``), its largest and its mean
    over the circumference; each contact removes E m of wall, m its particle's mass.
    ``contacts``: their columns (a table or a dict of arrays)."""
    w = case.wear
    n_sec = w.sectors
    edges = np.linspace(-180.0, 180.0, n_sec + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    speed = np.hypot(
        np.asarray(contacts["impact_normal_speed"]), np.asarray(contacts["impact_tangential_speed"])
    )
    angle = np.asarray(contacts["impact_angle"])
    n = len(angle)
    eroded = erosion_ratio(case, speed, np.radians(angle), np.asarray(diameters)) * np.asarray(masses)
    sector = np.clip(np.searchsorted(edges, np.asarray(contacts["theta"]), side="right") - 1, 0, n_sec - 1)
    share = np.bincount(sector, weights=eroded, minlength=n_sec) / max(n, 1)  # kg per impact
    area = math.pi * case.riser.diameter / n_sec  # m2 of wall per sector and metre of riser
    thinning = impacts * share / (w.wall_density * area) * 1e3 * SECONDS_PER_YEAR if n else np.zeros(n_sec)
    return {
        "impacts_per_metre_per_second": impacts if n else 0.0,
        "mean_impact_speed": float(speed.mean()) if n else math.nan,
        "mean_impact_angle": float(angle.mean()) if n else math.nan,
        "max_thinning_mm_per_year": float(thinning.max()),
        "mean_thinning_mm_per_year": float(thinning.mean()),
        "model": w.model,
        "validity": VALIDITY[w.model],
        "sector_theta": centres,
        "thinning_mm_per_year": thinning,
    }
