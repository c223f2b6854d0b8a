"""Ensembles of the random walk's realisations (docs/model.md §2.3): a run with turbulent
dispersion is one realisation; the case run with seeds s, s + 1, ..., s + n - 1
(``forces.dispersion_seed``) in one parallel batch gives the mean and spread of the metrics
(30)-(34)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from orelift.analysis.metrics import METRIC_NAMES
from orelift.config import Case, ConfigError

ENSEMBLE_METRICS = METRIC_NAMES  # (30)-(34) and the collisions per period


def realisations(case: Case, n: int) -> list[Case]:
    """The case with seeds forces.dispersion_seed + 0, 1, ..., n - 1."""
    if case.forces.turbulent_dispersion == "off":
        raise ConfigError(
            "realisations: forces.turbulent_dispersion = 'off' gives one deterministic run; "
            "set it to 'pipe' or 'homogeneous'"
        )
    if case.is_swarm:
        raise ConfigError("realisations: a swarm's particles draw their own streams: run it once")
    if n < 2:
        raise ConfigError(f"realisations = {n}: an ensemble needs at least 2")
    seed = case.forces.dispersion_seed
    out = []
    for k in range(n):
        c = case.model_copy(deep=True)
        c.forces.dispersion_seed = seed + k
        out.append(c)
    return out


@dataclass
class Ensemble:
    """Per-realisation metrics (one row per seed) and their statistics."""

    case: Case
    table: pd.DataFrame

    def statistics(self) -> dict[str, dict[str, float]]:
        """Mean, standard deviation, standard error of the mean, min and max of each metric over
        the realisations that ran to the end (status ok)."""
        ok = self.table[self.table["status"] == "ok"]
        out = {}
        for key in ENSEMBLE_METRICS:
            v = ok[key].to_numpy(dtype=float)
            n = len(v)
            std = float(np.std(v, ddof=1)) if n > 1 else math.nan
            out[key] = {
                "mean": float(np.mean(v)) if n else math.nan,
                "std": std,
                "sem": std / math.sqrt(n) if n > 1 else math.nan,
                "min": float(np.min(v)) if n else math.nan,
                "max": float(np.max(v)) if n else math.nan,
            }
        return out

    def summary(self) -> dict:
        """For JSON: the statistics (NaN as None), the statuses, the fraction of realisations
        with wall contact and the case."""
        statuses = self.table["status"].value_counts().to_dict()
        stats = {
            k: {c: (None if math.isnan(v) else v) for c, v in s.items()} for k, s in self.statistics().items()
        }
        return {
            "realisations": len(self.table),
            "statuses": {str(k): int(v) for k, v in statuses.items()},
            "statistics": stats,
            "with_contact": float(np.mean(self.table["collisions_per_period"] > 0)),
            "config": self.case.model_dump(mode="json"),
        }


def run_ensemble(case: Case, n: int) -> Ensemble:
    """Run n realisations of ``case`` in one parallel batch (``orelift.simulate.simulate_many``)."""
    return run_ensembles([case], n)[0]


def run_ensembles(cases: list[Case], n: int) -> list[Ensemble]:
    """n realisations of each case, all of them in one parallel batch."""
    from orelift.simulate import simulate_many

    flat = [r for c in cases for r in realisations(c, n)]
    results = simulate_many(flat, keep="metrics")
    out = []
    for i, case in enumerate(cases):
        rows = []
        for c, r in zip(flat[i * n : (i + 1) * n], results[i * n : (i + 1) * n]):
            row = {"seed": c.forces.dispersion_seed, "status": r.status}
            row.update({k: (r.metrics or {}).get(k, math.nan) for k in ENSEMBLE_METRICS})
            rows.append(row)
        out.append(Ensemble(case, pd.DataFrame(rows)))
    return out
