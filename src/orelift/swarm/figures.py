"""Figures of a swarm: a snapshot of the section (particles to scale in a side and a cross-section
view, riser frame), the radial concentration profile, the impact statistics, and an animation.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection


def _frame(ds, i: int, length: float):
    """Riser-frame centres at time index i: x - x_c, y - y_c, z wrapped into the section (only
    that sample read, from a store too)."""
    at = ds[["x_rel", "y_rel", "z"]].isel(time=i)
    z = at["z"].to_numpy()
    return at["x_rel"].to_numpy(), at["y_rel"].to_numpy(), z - length * np.floor(z / length)


def _discs(ax, u, v, diameters):
    """Spheres to scale: discs of their diameter in data units."""
    coll = EllipseCollection(
        diameters,
        diameters,
        np.zeros_like(diameters),
        units="xy",
        offsets=np.column_stack([u, v]),
        offset_transform=ax.transData,
        facecolors="tab:brown",
        edgecolors="k",
        linewidths=0.3,
    )
    ax.add_collection(coll)
    return coll


def _pipe_axes(fig, pipe_radius: float, length: float):
    side, cross = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1, 1]})
    for ax in (side, cross):
        ax.set_aspect("equal")
    side.set_xlim(-pipe_radius, pipe_radius)
    side.set_ylim(0, length)
    side.axvline(-pipe_radius, color="k")
    side.axvline(pipe_radius, color="k")
    side.set_xlabel("x - x_c [m]")
    side.set_ylabel("z in the section [m]")
    cross.add_patch(plt.Circle((0, 0), pipe_radius, fill=False, color="k"))
    cross.set_xlim(-1.05 * pipe_radius, 1.05 * pipe_radius)
    cross.set_ylim(-1.05 * pipe_radius, 1.05 * pipe_radius)
    cross.set_xlabel("x - x_c [m]")
    cross.set_ylabel("y - y_c [m]")
    return side, cross


def snapshot(ds, pipe_radius: float, length: float, index: int = -1):
    """The section at time index ``index``: side view (x, z) and cross-section (x, y)."""
    fig = plt.figure(figsize=(9, 6))
    side, cross = _pipe_axes(fig, pipe_radius, length)
    x, y, z = _frame(ds, index, length)
    d = ds["diameter"].to_numpy()
    _discs(side, x, z, d)
    _discs(cross, x, y, d)
    fig.suptitle(f"{len(d)} particles, t = {float(ds['time'][index]):.3f} s (riser frame)")
    fig.tight_layout()
    return fig


def concentration_profile(profile):
    """Time-averaged solids fraction against r/R."""
    fig, ax = plt.subplots(figsize=(5, 4))
    ax.step(profile["r_outer"] / profile["r_outer"].max(), profile["solids_fraction"], where="pre")
    ax.set_xlabel("r / R")
    ax.set_ylabel("solids fraction [-]")
    ax.set_xlim(0, 1)
    ax.set_title("radial concentration profile (window average)")
    fig.tight_layout()
    return fig


def impact_statistics(walls, pairs):
    """Histograms of the wall and pair impact normal speeds."""
    fig, ax = plt.subplots(figsize=(6, 4))
    speeds = [
        s for s in (walls["impact_normal_speed"].dropna(), pairs["impact_normal_speed"].dropna()) if len(s)
    ]
    top = max((float(s.max()) for s in speeds), default=1.0)
    bins = np.linspace(0.0, top, 30)
    for frame, label in ((walls, "wall"), (pairs, "pair")):
        v = frame["impact_normal_speed"].dropna()
        if len(v):
            ax.hist(v, bins=bins, alpha=0.6, label=f"{label} ({len(v)})")
    ax.set_xlabel("impact normal speed [m/s]")
    ax.set_ylabel("contacts")
    ax.legend()
    fig.tight_layout()
    return fig


def animate(ds, pipe_radius: float, length: float, path: Path, fps: int = 20, progress=None) -> None:
    """Write the swarm in the riser frame, one frame per stored sample, as a GIF (Pillow) or, for
    a .mp4 path, an MP4 (ffmpeg); ``progress(i, n)`` is called after each frame."""
    from matplotlib import animation

    fig = plt.figure(figsize=(9, 6))
    side, cross = _pipe_axes(fig, pipe_radius, length)
    d = ds["diameter"].to_numpy()
    x, y, z = _frame(ds, 0, length)
    a, b = _discs(side, x, z, d), _discs(cross, x, y, d)
    title = fig.suptitle("")
    n = ds.sizes["time"]

    def draw(i):
        x, y, z = _frame(ds, i, length)
        a.set_offsets(np.column_stack([x, z]))
        b.set_offsets(np.column_stack([x, y]))
        title.set_text(f"t = {float(ds['time'][i]):.3f} s")
        if progress:
            progress(i + 1, n)
        return a, b, title

    writer = animation.FFMpegWriter(fps=fps) if path.suffix == ".mp4" else animation.PillowWriter(fps=fps)
    animation.FuncAnimation(fig, draw, frames=n, blit=False).save(str(path), writer=writer)
    plt.close(fig)


def frames_for(ds, seconds: float, fps: int):
    """Indices of at most ``seconds * fps`` evenly spaced samples (the animation's frames)."""
    n = ds.sizes["time"]
    keep = max(1, min(n, int(math.ceil(seconds * fps))))
    return np.unique(np.linspace(0, n - 1, keep).round().astype(int))
