"""Contact-mechanics benchmarks (docs/verification.md §2, after Chung & Ooi 2011) through the normal
``simulate`` path: a sphere hitting the plane wall in vacuum, and the riser collision case."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from orelift.config import load_case
from orelift.core.params import contact_constants, particle_mass
from orelift.physics import contact as hertz
from orelift.simulate import simulate, simulate_many
from orelift.validation import Check

VACUUM = {
    "forces.drag": False,
    "forces.lift": False,
    "forces.added_mass": False,
    "forces.pressure_gradient": False,
    "forces.gravity": False,
    "domain": "plane_wall",
    "riser.youngs_modulus": 1e30,
    "riser.poisson_ratio": 0.0,
    "contact.friction": 0.0,
}
ALUMINIUM = {
    "particle.diameter": 0.2,
    "particle.density": 2699.0,
    "particle.youngs_modulus": 70e9,
    "particle.poisson_ratio": 0.30,
}
ALUMINA = {
    "particle.diameter": 0.005,
    "particle.density": 4000.0,
    "particle.youngs_modulus": 380e9,
    "particle.poisson_ratio": 0.23,
}
TARGETS = (0.2, 0.4, 0.6, 0.8, 0.95)
VERLET = {"solver.impact_step": "verlet"}  # impacts by the multirate step (orelift.core.impact_step)


def impact_case(material: dict, speed: float, angle_deg: float = 0.0, **extra):
    """A single impact on the rigid plane wall at ``speed``, ``angle_deg`` from the normal; the
    output is sampled finely enough to resolve the contact (about 400 samples per Hertz time)."""
    d = material["particle.diameter"]
    probe = load_case(None, {**VACUUM, **material, "release.z": d})
    a = math.radians(angle_deg)
    vn = speed * math.cos(a)
    tc = hertz.hertz_contact_time(
        particle_mass(probe), contact_constants(probe)["r_eq"], contact_constants(probe)["e_eq"], vn
    )
    gap = 0.5 * tc * vn  # reach the wall half a contact time after release
    return load_case(
        None,
        {
            **VACUUM,
            **material,
            "release.z": d / 2 + gap,
            "release.vz": -vn,
            "release.vx": speed * math.sin(a),
            "run.duration": 3.0 * tc,
            "run.output_step": tc / 400,
            **extra,
        },
    )


def elastic(name: str, material: dict, speed: float, **solver) -> list[Check]:
    """Elastic Hertz impact: maximum overlap, force and contact time within 1 % of theory,
    rebound speed equal to the impact speed (``solver``: extra settings, as ``VERLET``)."""
    case = impact_case(
        material, speed, **{"contact.restitution": 1.0, "contact.tangential_restitution": 1.0, **solver}
    )
    r = simulate(case)
    ev = r.events.iloc[0]
    m, cc = particle_mass(case), contact_constants(case)
    dmax = hertz.hertz_max_overlap(m, cc["r_eq"], cc["e_eq"], speed)
    fn = r.series["force"].sel(term="contact", component="z").to_numpy()
    return [
        Check(name, f"v = {speed} m/s", "max overlap", dmax, float(ev["max_overlap"]), 0.01, "rel", "m"),
        Check(
            name,
            f"v = {speed} m/s",
            "max normal force",
            cc["kn"] * dmax**1.5,
            float(fn.max()),
            0.01,
            "rel",
            "N",
        ),
        Check(
            name,
            f"v = {speed} m/s",
            "contact time",
            hertz.hertz_contact_time(m, cc["r_eq"], cc["e_eq"], speed),
            float(ev["duration"]),
            0.01,
            "rel",
            "s",
        ),
        Check(
            name,
            f"v = {speed} m/s",
            "rebound / impact speed",
            1.0,
            float(ev["rebound_normal_speed"] / ev["impact_normal_speed"]),
            0.002,
        ),
    ]


def restitution(speeds=(0.1, 3.9, 10.0), name: str = "restitution", **solver) -> list[Check]:
    """Rebound/impact = e +- 0.002 for every target e, both dashpot modes, at every speed."""
    specs = [(e, mode, v) for e in TARGETS for mode in ("clipped", "attractive") for v in speeds]
    cases = []
    for e, mode, v in specs:
        extra: dict[str, Any] = {"contact.restitution": e, "contact.normal_force": mode, **solver}
        cases.append(impact_case(ALUMINA, v, **extra))
    checks = []
    for (e, mode, v), r in zip(specs, simulate_many(cases)):
        ev = r.events.iloc[0]
        checks.append(
            Check(
                name,
                f"{mode}, e = {e}, v = {v} m/s",
                "rebound / impact speed",
                e,
                float(ev["rebound_normal_speed"] / ev["impact_normal_speed"]),
                0.002,
            )
        )
    return checks


def energy(angles=range(0, 90, 5), name: str = "energy", **solver) -> list[Check]:
    """Oblique frictional impacts (e_n = 0.8, e_t = 0.7, mu = 0.3) up to 85 degrees: the kinetic
    energy after the contact never exceeds the energy before (expected: ratio <= 1)."""
    extra = {
        "contact.restitution": 0.8,
        "contact.tangential_restitution": 0.7,
        "contact.friction": 0.3,
        **solver,
    }
    cases = [impact_case(ALUMINA, 3.9, a, **extra) for a in angles]
    checks = []
    for a, r in zip(angles, simulate_many(cases)):
        ev = r.events.iloc[0]
        ratio = (ev["rebound_normal_speed"] ** 2 + ev["rebound_tangential_speed"] ** 2) / (
            ev["impact_normal_speed"] ** 2 + ev["impact_tangential_speed"] ** 2
        )
        checks.append(
            Check(
                name,
                f"oblique {a} deg, mu = 0.3",
                "KE after / KE before (at most 1)",
                1.0,
                float(ratio),
                1e-9,
                "at_most",
            )
        )
    return checks


def riser_step_convergence():
    """Riser collision case f D/U = 0.15, A/D = 1.0: contact time and maximum overlap change by
    less than 1 % when the contact step is halved (t_c/100 -> t_c/200)."""
    base = {"riser.motion.frequency": 1.5}
    coarse, fine = simulate_many(
        [load_case(None, base), load_case(None, {**base, "solver.contact_steps": 200})]
    )
    checks = []
    for col, unit in (("duration", "s"), ("max_overlap", "m")):
        a, b = coarse.events[col].iloc[-10:].mean(), fine.events[col].iloc[-10:].mean()
        checks.append(
            Check(
                "riser_contact",
                "f D/U = 0.15, A/D = 1.0, step t_c/200 vs t_c/100",
                f"mean {col} of the last 10 contacts",
                float(b),
                float(a),
                0.01,
                "rel",
                unit,
            )
        )
    steps = coarse.events["steps"].iloc[-10:].mean()
    checks.append(
        Check(
            "riser_contact",
            "f D/U = 0.15, A/D = 1.0",
            "steps per contact (at least 50)",
            50.0,
            float(steps),
            0.0,
            "at_least",
        )
    )
    return checks


def multirate(contact_steps: int = 100) -> list[Check]:
    """The impact checks again with impacts by the multirate step (``VERLET``) at t_c/contact_steps:
    Hertz overlap, force and contact time, restitution in both dashpot modes, no energy gained."""
    extra = {**VERLET, "solver.contact_steps": contact_steps}
    checks = elastic("hertz_alumina_verlet", ALUMINA, 3.9, **extra)
    return checks + restitution(name="restitution_verlet", **extra) + energy(name="energy_verlet", **extra)


def run_all() -> tuple[list[Check], dict]:
    """Every contact check, and the data behind the figures."""
    checks = elastic("hertz_aluminium", ALUMINIUM, 0.2) + elastic("hertz_alumina", ALUMINA, 3.9)
    checks += restitution() + energy() + multirate()
    checks += riser_step_convergence()
    loops = {}
    for label, extra in (
        ("elastic", {"contact.restitution": 1.0}),
        ("e = 0.5 clipped", {"contact.restitution": 0.5}),
        ("e = 0.5 attractive", {"contact.restitution": 0.5, "contact.normal_force": "attractive"}),
    ):
        r = simulate(impact_case(ALUMINA, 3.9, **extra))
        ds = r.series
        z = ds["particle_position"].sel(component="z").to_numpy()
        loops[label] = (
            np.maximum(0.5 * r.case.particle.diameter - z, 0.0),
            ds["force"].sel(term="contact", component="z").to_numpy(),
        )
    return checks, {"loops": loops}
