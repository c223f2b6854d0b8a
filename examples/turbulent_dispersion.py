"""The riser studies with the pipe's turbulence on (docs/dispersion.md): the reference and
collision cases (with the paper's 15 mm particle and a 2 mm one) and study S1 (f*D/U x A/D),
each as an ensemble of random-walk realisations beside the paper's deterministic run, and how
the metrics and the collision boundary move.

    python examples/turbulent_dispersion.py [out_dir] [--seeds N] [--periods P]

Writes dispersion_cases.csv (the four cases: off, and the ensemble's mean and spread),
dispersion_s1.csv (every S1 case) and dispersion_s1.png (the collision boundary and the mean
lifting velocity against A/D, off and on) into out_dir.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from orelift import studies
from orelift.config import Case, load_case
from orelift.ensemble import ENSEMBLE_METRICS, run_ensembles
from orelift.simulate import simulate_many


def with_walk(case: Case, periods: float) -> tuple[Case, Case]:
    """The case as the paper runs it and with the pipe's turbulence, both for ``periods``."""
    off = case.model_copy(deep=True)
    off.run.periods = periods
    off.run.averaging_periods = min(20, int(periods // 2))
    on = off.model_copy(deep=True)
    on.forces.turbulent_dispersion = "pipe"
    return off, on


def compare(cases: list[Case], seeds: int, periods: float) -> pd.DataFrame:
    """One row per case: its groups, each metric off, and on (mean, std over the seeds), and the
    fraction of realisations with wall contact."""
    pairs = [with_walk(c, periods) for c in cases]
    offs = simulate_many([a for a, _ in pairs], keep="metrics")
    ons = run_ensembles([b for _, b in pairs], seeds)
    rows = []
    for case, off, on in zip(cases, offs, ons):
        stats = on.statistics()
        row = {"f_star": case.f_star, "a_star": case.a_star, "status_off": off.status}
        for k in ENSEMBLE_METRICS:
            row[f"{k}_off"] = (off.metrics or {}).get(k, np.nan)
            row[f"{k}_on"] = stats[k]["mean"]
            row[f"{k}_on_std"] = stats[k]["std"]
        row["with_contact_on"] = float(np.mean(on.table["collisions_per_period"] > 0))
        row["ok_on"] = int((on.table["status"] == "ok").sum())
        rows.append(row)
    return pd.DataFrame(rows)


def boundary(table: pd.DataFrame, column: str) -> dict[float, float]:
    """For each f*D/U, the smallest A/D from which every larger amplitude has wall contact (in
    more than half the realisations for the ensemble's fraction)."""
    out = {}
    for f, g in table.groupby("f_star"):
        g = g.sort_values("a_star")
        touching, a = (g[column] > 0.5).to_numpy(), g["a_star"].to_numpy()
        k = len(a)
        while k > 0 and touching[k - 1]:
            k -= 1
        out[float(f)] = float(a[k]) if k < len(a) else np.nan
    return out


def figure(table: pd.DataFrame, path: Path) -> None:
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.2))
    off = boundary(table.assign(touch=(table["collisions_per_period_off"] > 0).astype(float)), "touch")
    on = boundary(table, "with_contact_on")
    fs = sorted(off)
    ax0.plot(fs, [off[f] for f in fs], "k-o", label="time-mean flow (the paper)")
    ax0.plot(fs, [on[f] for f in fs], "C3--s", label="with the pipe's turbulence (half the seeds)")
    ax0.set_xlabel("f D/U")
    ax0.set_ylabel("smallest A/D with wall contact")
    ax0.set_title("collision boundary of study S1")
    ax0.legend()
    freqs = sorted(table["f_star"].unique())
    shown = {freqs[0], freqs[2 * (len(freqs) - 1) // 3], freqs[-1]}  # the lowest, one between, the highest
    for i, (f, g) in enumerate(table.groupby("f_star")):
        if f not in shown:
            continue
        g = g.sort_values("a_star")
        ax1.plot(g["a_star"], g["vpz_ave_over_U_off"], "-", color=f"C{i}", label=f"f D/U = {f:g}, off")
        ax1.errorbar(
            g["a_star"], g["vpz_ave_over_U_on"], yerr=g["vpz_ave_over_U_on_std"], fmt="o", ms=3,
            color=f"C{i}", capsize=2, label=f"f D/U = {f:g}, on (mean, std)",
        )  # fmt: skip
    ax1.set_xlabel("A/D")
    ax1.set_ylabel("v_pz,ave / U")
    ax1.set_title("mean lifting velocity (33)")
    ax1.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(out_dir: Path, seeds: int = 8, periods: float = 40.0, s1: list[Case] | None = None) -> dict:
    """Run the study (``s1``: the S1 cases, or a subset of them) and write its tables and figure."""
    out_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    small = {"particle.diameter": 0.002}  # lambda = 0.02: a particle that follows more of the eddies
    named = {
        "reference": load_case(None, {}),
        "collision": load_case(None, {"riser.motion.frequency": 1.5}),
        "reference, d = 2 mm": load_case(None, small),
        "collision, d = 2 mm": load_case(None, {**small, "riser.motion.frequency": 1.5}),
    }
    cases = compare(list(named.values()), seeds, periods)
    cases.insert(0, "case", list(named))
    cases.to_csv(out_dir / "dispersion_cases.csv", index=False)
    s1 = s1 if s1 is not None else [c for _, c in studies.cases("S1")]
    table = compare(s1, seeds, periods)
    table.to_csv(out_dir / "dispersion_s1.csv", index=False)
    figure(table, out_dir / "dispersion_s1.png")
    return {"cases": cases, "s1": table, "seconds": time.perf_counter() - t0}


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out_dir", nargs="?", type=Path, default=Path("dispersion-study"))
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--periods", type=float, default=40.0)
    args = ap.parse_args()
    res = main(args.out_dir, args.seeds, args.periods)
    pd.set_option("display.width", 200)
    print(res["cases"].T.to_string())
    print(
        f"{len(res['s1'])} S1 cases x {args.seeds} seeds in {res['seconds']:.0f} s; tables and figure in {args.out_dir}/"
    )
