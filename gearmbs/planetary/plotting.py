"""Figures of a planetary stage: Campbell diagram, planet mesh forces, load shares.

Each function takes results and returns ``(fig, ax)``; no physics here.
"""

import numpy as np
from ..deprecation import positional_for_now


def _plt():
    import os

    import matplotlib

    if (matplotlib.get_backend().lower() not in ("agg", "pdf", "svg")
            and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))):  # fmt: skip
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


KIND_COLOURS = {"rotational": "C0", "translational": "C1", "planet": "C2", "coupled": "C7"}


@positional_for_now("ax")
def plot_campbell(cb, mesh_order=None, *, ax=None):
    """Frequencies (Hz) against carrier speed (rad/s), coloured by the kind at each speed;
    `mesh_order` (mesh frequency per unit carrier speed) draws the mesh-frequency line."""
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(7, 4.5))
    f = cb.frequencies / (2 * np.pi)
    for j in range(f.shape[1]):
        kinds = [cb.kind[i][j] for i in range(len(cb.speeds))]
        ax.scatter(cb.speeds, f[:, j], s=6, c=[KIND_COLOURS.get(k, "k") for k in kinds])
    if mesh_order is not None:
        ax.plot(cb.speeds, mesh_order * cb.speeds / (2 * np.pi), "k--", lw=1, label="mesh frequency")
        ax.legend(loc="upper left")
    for k, c in KIND_COLOURS.items():
        ax.scatter([], [], s=12, c=c, label=k)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_xlabel("carrier speed (rad/s)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title("Campbell diagram (carrier frame, gyroscopic)")
    return fig, ax


@positional_for_now("ax")
def plot_mesh_forces(res, periods=5, *, ax=None):
    """The sun-planet and ring-planet mesh forces of every planet over the last periods."""
    plt = _plt()
    fig, ax = (ax[0].figure, ax) if ax is not None else plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    n = min(len(res.t), periods * res.steps_per_period + 1)
    t = (res.t[-n:] - res.t[-n]) * 1e3
    for k, (name, F) in enumerate(res.mesh_force.items()):
        a = ax[0] if "sun-" in name else ax[1]
        a.plot(t, F[-n:], lw=1, label=name.split(".", 1)[1])
    for a, title in zip(ax, ("sun-planet meshes", "ring-planet meshes")):
        a.set_ylabel("mesh force (N)")
        a.set_title(title, fontsize=9)
        a.legend(fontsize=7, ncol=4)
    ax[1].set_xlabel("time (ms)")
    return fig, ax


@positional_for_now("ax")
def plot_load_shares(static, dynamic=None, *, ax=None):
    """Bar chart of each planet's share of the load (static and time-averaged dynamic)."""
    plt = _plt()
    fig, ax = (ax.figure, ax) if ax is not None else plt.subplots(figsize=(5.5, 3.5))
    N = len(static.shares)
    x = np.arange(1, N + 1)
    w = 0.38 if dynamic is not None else 0.7
    ax.bar(x - (w / 2 if dynamic is not None else 0), static.shares * N, w,
           label=f"static, K_gamma = {static.K_gamma:.3f}")  # fmt: skip
    if dynamic is not None:
        ax.bar(x + w / 2, dynamic.shares * N, w, label=f"dynamic mean, K_gamma = {dynamic.K_gamma:.3f}")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xticks(x)
    ax.set_xlabel("planet")
    ax.set_ylabel("N x load share")
    ax.legend(fontsize=8)
    return fig, ax
