"""Run the validation groups, collect their checks and figures, write ``validation.json``."""

from __future__ import annotations

import json
from pathlib import Path

from orelift.result import write_atomic
from orelift.validation import Check


def _contact():
    from orelift.validation import contact, figures

    checks, data = contact.run_all()
    return checks, {"contact_force_overlap": figures.force_overlap(data["loops"]),
                    "contact_rebound_ratio": figures.rebound_ratio(checks)}


GROUPS = {"contact": _contact}


def select(only: list[str] | None) -> list[str]:
    """Group names matching ``--only`` (a group name, or a check-name prefix's group)."""
    if not only:
        return list(GROUPS)
    unknown = [o for o in only if o.split(".")[0] not in GROUPS]
    if unknown:
        raise ValueError(f"--only {unknown[0]}: unknown check group; choose from {', '.join(GROUPS)}")
    return [g for g in GROUPS if g in {o.split(".")[0] for o in only}]


def validate(only: list[str] | None = None, out: Path | None = None) -> list[Check]:
    """Run the selected groups; with ``out``, write figures and ``validation.json`` there."""
    import matplotlib.pyplot as plt

    checks: list[Check] = []
    for group in select(only):
        rows, figs = GROUPS[group]()
        checks += rows
        for name, fig in figs.items():
            if out is not None:
                (out / "figures").mkdir(parents=True, exist_ok=True)
                write_atomic(out / "figures" / f"{name}.png", lambda tmp, fig=fig: fig.savefig(tmp, format="png", dpi=110))
            plt.close(fig)
    if out is not None:
        doc = [c.to_dict() for c in checks]
        write_atomic(out / "validation.json", lambda tmp: Path(tmp).write_text(json.dumps(doc, indent=2)))
    return checks
