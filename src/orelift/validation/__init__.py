"""``orelift validate``: checks against exact solutions, contact mechanics and experiments.

Each group is a function returning ``Check`` rows (and figures); the registry maps group
names to them so that ``--only`` can pick a subset.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass


@dataclass
class Check:
    """One verified quantity. ``mode``: "abs" |obtained - expected|, "rel" the same over
    |expected|, "at_least" / "at_most" the amount by which obtained falls below / exceeds
    expected; it passes when that error is within ``tolerance``."""

    name: str
    case: str
    quantity: str
    expected: float
    obtained: float
    tolerance: float
    mode: str = "abs"
    unit: str = ""

    @property
    def error(self) -> float:
        diff = self.obtained - self.expected
        if self.mode == "rel":
            return abs(diff) / abs(self.expected) if self.expected else math.inf
        if self.mode == "at_least":
            return max(0.0, -diff)
        if self.mode == "at_most":
            return max(0.0, diff)
        return abs(diff)

    @property
    def passed(self) -> bool:
        return bool(math.isfinite(self.obtained) and self.error <= self.tolerance)

    def to_dict(self) -> dict:
        return {**asdict(self), "error": self.error, "passed": self.passed}
