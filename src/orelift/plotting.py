"""Figures: one function per figure, each taking data and returning (or drawing on) matplotlib axes."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no GUI backend, faster start-up

from orelift.result import Result


def time_histories(result: Result, periods: float = 3.0, axes=None):
    """Relative displacement, relative lateral velocity and vertical velocity over the last
    ``periods`` riser periods (as the paper's Figs 9, 16, 20), contacts marked."""
    case = result.case
    ds = result.dataset
    D, U, T = case.riser.diameter, case.riser.axial_velocity, case.period
    t = ds["time"].to_numpy()
    m = t >= t[-1] - periods * T
    tt = (t[m] - t[-1] + periods * T) / T
    if axes is None:
        fig = Figure(figsize=(7, 7))
        axes = fig.subplots(3, 1, sharex=True)
        fig.subplots_adjust(left=0.12, right=0.97, top=0.95, bottom=0.08, hspace=0.12)
    else:
        fig = axes[0].figure
    series = [
        (ds["relative_displacement"].to_numpy()[m] / D, r"$(x_p - x_c)/D$"),
        (ds["relative_lateral_velocity"].to_numpy()[m] / U, r"$v_{px,re}/U$"),
        (ds["particle_velocity"].sel(component="z").to_numpy()[m] / U, r"$v_{pz}/U$"),
    ]
    starts = result.events["t_start"].to_numpy()
    starts = (starts[starts >= t[-1] - periods * T] - t[-1] + periods * T) / T
    for ax, (y, label) in zip(axes, series):
        ax.plot(tt, y, lw=1.2, color="C0")
        for s in starts:
            ax.axvline(s, color="C3", lw=0.8, ls="--")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    lim = (1 - case.lam) / 2
    axes[0].axhline(lim, color="0.4", lw=0.8)
    axes[0].axhline(-lim, color="0.4", lw=0.8)
    axes[-1].set_xlabel(r"$t/T$ (last periods)")
    title = (
        rf"$fD/U = {case.f_star:.3g}$, $A_m/D = {case.a_star:.3g}$, $\beta = {case.beta:.3g}$, "
        rf"$\lambda = {case.lam:.3g}$; {len(starts)} contacts shown (dashed)"
    )
    axes[0].set_title(title, fontsize=10)
    return fig, np.asarray(axes)
