"""Figures of paper 001 cases (fig. 9, 11-13 style): path with key/control points, joint
velocity/acceleration/jerk/torque. matplotlib is imported only inside the drawers."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import drawer, mpl

DEG = 180.0 / np.pi


@drawer("door_path")
def path_png(path: Path, *, name: str, ev: dict, P: np.ndarray) -> None:
    """Path in xz with control and key points, and the platform angles (fig. 9 style)."""
    plt = mpl()

    curve = ev["curve"]
    t = np.linspace(0, curve.duration, 1500)
    x = curve(t)
    fig, ax = plt.subplots(1, 2, figsize=(12, 4.5))
    ax[0].plot(x[:, 0] * 1e3, (x[:, 2] - P[0, 2]) * 1e3, lw=1.5, label="B-spline")
    d = curve.control
    ax[0].plot(d[:, 0] * 1e3, (d[:, 2] - P[0, 2]) * 1e3, "s--", ms=4, lw=0.7,
               color="0.5", label="control points")
    ax[0].plot(P[:, 0] * 1e3, (P[:, 2] - P[0, 2]) * 1e3, "o", color="C3", label="key points")
    ax[0].set_xlabel("x [mm]")
    ax[0].set_ylabel("z - z0 [mm]")
    ax[0].set_title(f"{name}: path in xz, kappa_dz = {ev['metrics']['kappa_dz_mm']:.3g} mm")
    ax[0].legend(fontsize=8)
    ax[0].grid(alpha=0.3)
    for i, lab in enumerate(("alpha", "beta", "gamma")):
        ax[1].plot(t, x[:, 3 + i] * DEG, label=lab)
        ax[1].plot(ev["times"], P[:, 3 + i] * DEG, "o", color=f"C{i}")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("platform angle [deg]")
    ax[1].legend(fontsize=8)
    ax[1].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)

@drawer("door_joints")
def joints_png(path: Path, *, name: str, ev: dict, mot: dict) -> None:
    """Joint velocity, acceleration, jerk and torque (fig. 11-13 style)."""
    plt = mpl()

    fig, axes = plt.subplots(4, 1, figsize=(9, 10), sharex=True)
    items = [("velocity", DEG, "deg/s"), ("acceleration", DEG, "deg/s²"),
             ("jerk", DEG, "deg/s³"), ("torque", 1.0, "N m")]
    for ax, (key, sc, unit) in zip(axes, items):
        for j in range(6):
            ax.plot(mot["t"], mot[key][:, j] * sc, lw=1.2, label=f"theta{j + 1}")
        ax.set_ylabel(f"{key}\n[{unit}]")
        ax.grid(alpha=0.3)
        for tk in ev["times"][1:-1]:
            ax.axvline(tk, color="0.7", lw=0.6, ls=":")
    axes[0].legend(fontsize=7, ncol=6)
    axes[-1].set_xlabel("t [s]")
    fig.suptitle(f"{name}: joint motion (IK of the operating-space spline)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
