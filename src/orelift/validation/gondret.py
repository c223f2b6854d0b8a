"""Gondret, Lance & Petit (2002), St = 152: a steel sphere bouncing on glass in silicone oil RV10
(VERIFY.md section 3, the paper's Fig. 5), through ``simulate`` in the plane-wall domain.

Modelling choices, the same for every bounce and stated in the output:
- steel d = 3 mm, rho_p = 7800, E = 200 GPa, nu = 0.30; glass wall E = 63 GPa, nu = 0.22;
- oil rho_f = 935, mu_f = 0.01 Pa s; standard drag (Clift-Gauvin, no wall correction: the point
  particle does not see the wall through the drag), added mass 1/2, history force with the
  Michaelides-Roig C_H (Re_p ~ 160 is far from the creeping-flow Basset limit);
- the sphere starts at the first data sample with the data's velocity and has been falling
  steadily before (``release.slip_history = "steady"``: no impulsive history term);
- dry restitution 0.97 (steel on glass) reduced at each impact by the lubrication film,
  e_wet = 0.97 exp(-35/St), St = rho_p d v_impact/(9 mu_f) (Legendre et al. 2005).
The data-derived rebound velocity is the largest central-difference velocity after each impact
(2 ms sampling: it lags the true rebound by up to 2 ms of deceleration); it is compared with the
simulated speed at contact end. The same extraction applied to the simulation sampled on the
data's times is reported beside it.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from orelift.config import load_case
from orelift.simulate import simulate
from orelift.validation import Check

RADIUS = 0.0015
MODEL = {
    "domain": "plane_wall", "particle.diameter": 2 * RADIUS, "particle.density": 7800.0,
    "particle.youngs_modulus": 200e9, "particle.poisson_ratio": 0.30, "riser.youngs_modulus": 63e9,
    "riser.poisson_ratio": 0.22, "fluid.density": 935.0, "fluid.viscosity": 0.01,
    "forces.drag_law": "clift_gauvin", "forces.history": True, "forces.history_coefficient": "michaelides_roig",
    "release.slip_history": "steady", "contact.restitution": 0.97,
    "contact.restitution_model": "wet_legendre2005",
}


DATA = Path("shared") / "data" / "gondret2002_St152_exp_gap.csv"


def data_file() -> Path:
    """The digitised record in the ``shared/data`` folder beside the repository (or inside it),
    found from the package or the working directory upwards."""
    for start in (Path(__file__).resolve(), Path.cwd().resolve()):
        for parent in (start, *start.parents):
            if (parent / DATA).exists():
                return parent / DATA
    raise FileNotFoundError(f"{DATA} not found in any folder above the package or the working directory")


def load_data(path: Path | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    import pandas as pd

    d = pd.read_csv(path or data_file(), comment="#")
    return d["t_s"].to_numpy(), d["gap_m"].to_numpy(), d["v_derived_m_s"].to_numpy()


def bounces(t: np.ndarray, gap: np.ndarray, n: int = 3):
    """Per bounce: (rebound velocity, apex time, apex height) from a gap record sampled like the
    experiment; the rebound velocity is the largest central-difference velocity between the impact
    (lowest sample) and the apex, as the data file derives its velocities."""
    v = np.gradient(gap, t)
    lows = [i for i in range(1, len(gap) - 1) if gap[i] < gap[i - 1] and gap[i] <= gap[i + 1]]
    highs = [i for i in range(1, len(gap) - 1) if gap[i] > gap[i - 1] and gap[i] >= gap[i + 1]]
    out = []
    for lo in lows:
        apex = next((j for j in highs if j > lo), None)
        if apex is None or len(out) == n:
            continue
        out.append((float(v[lo:apex + 1].max()), float(t[apex]), float(gap[apex])))
    return out


def run():
    t_d, gap_d, v_d = load_data()
    case = load_case(None, {**MODEL, "release.z": RADIUS + gap_d[0], "release.vz": float(v_d[0]),
                            "run.duration": float(t_d[-1] - t_d[0]), "run.output_step": 1e-4})
    r = simulate(case)
    t_s = r.dataset["time"].to_numpy() + t_d[0]
    gap_s = r.dataset["particle_position"].sel(component="z").to_numpy() - RADIUS
    on_grid = np.interp(t_d, t_s, gap_s)  # the simulation sampled like the experiment
    exp_b, sim_b = bounces(t_d, gap_d), bounces(t_d, on_grid)
    rebound = r.events["rebound_normal_speed"].to_numpy()
    checks = []
    for k, e in enumerate(exp_b, start=1):
        checks.append(Check("gondret_St152", f"bounce {k}", "rebound velocity [m/s] (simulated at contact end "
                            "vs largest data-derived velocity after the impact)", e[0], float(rebound[k - 1]), 0.05, "rel", "m/s"))
    if exp_b and sim_b:
        checks.append(Check("gondret_St152", "bounce 1", "apex height [m]", exp_b[0][2], sim_b[0][2], 0.10, "rel", "m"))
    rows = [{"bounce": k, "apex_time_exp_s": e[1], "apex_time_sim_s": s[1], "apex_height_exp_mm": e[2] * 1e3,
             "apex_height_sim_mm": s[2] * 1e3, "rebound_v_exp": e[0], "rebound_v_sim": s[0],
             "rebound_v_sim_exact": float(r.events["rebound_normal_speed"].iloc[k - 1]),
             "impact_v_sim": float(r.events["impact_normal_speed"].iloc[k - 1]),
             "restitution_used": float(r.events["restitution"].iloc[k - 1])}
            for k, (e, s) in enumerate(zip(exp_b, sim_b), start=1)]
    for prev, row in zip([None, *rows], rows):  # successive rebound ratios (VERIFY.md 3)
        for col, key in (("rebound_ratio_exp", "rebound_v_exp"), ("rebound_ratio_sim", "rebound_v_sim_exact")):
            row[col] = row[key] / prev[key] if prev else float("nan")
    return checks, {"t_exp": t_d, "gap_exp": gap_d, "v_exp": v_d, "result": r, "t0": t_d[0], "table": rows}
