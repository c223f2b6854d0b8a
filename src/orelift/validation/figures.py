"""Figures of ``orelift validate``: one function per figure, returning a matplotlib Figure."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from orelift.paper.figures import STYLE  # noqa: E402


def force_overlap(loops: dict):
    """Normal force versus overlap through one impact (Hertz loading, dashpot hysteresis)."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(4.6, 3.4), constrained_layout=True)
    for label, (delta, force) in loops.items():
        m = delta > 0
        ax.plot(delta[m] * 1e6, force[m], label=label)
    ax.set_xlabel(r"overlap $\delta_n$ [$\mu$m]")
    ax.set_ylabel(r"normal force $F_n$ [N]")
    ax.set_title("alumina sphere, 3.9 m/s, rigid wall")
    ax.legend()
    return fig


def rebound_ratio(checks):
    """Measured rebound ratio versus the target restitution, both dashpot modes, all speeds."""
    with plt.rc_context(STYLE):
        fig, ax = plt.subplots(figsize=(4.6, 3.4), constrained_layout=True)
    for mode, marker in (("clipped", "o"), ("attractive", "x")):
        rows = [c for c in checks if c.name == "restitution" and c.case.startswith(mode)]
        ax.plot([c.expected for c in rows], [c.obtained for c in rows], marker, label=f"{mode} (0.1, 3.9, 10 m/s)")
    ax.plot([0, 1], [0, 1], "k:", lw=0.8, label="target")
    ax.set_xlabel(r"target restitution $e_n$")
    ax.set_ylabel("rebound / impact normal speed")
    ax.legend()
    return fig
