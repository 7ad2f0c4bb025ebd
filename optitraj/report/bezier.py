"""Figures and extra files of the Bezier replanner: paper 004 fig. 9-12 style plots and the
orientation CSV. matplotlib is imported lazily inside the drawers only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..curves import quaternion as qt
from .figures import drawer, mpl


@drawer("bezier_motion")
def figures(path: Path, *, name: str, segs, traj, sampler, t_wp) -> None:
    """Path with control polygons, velocity, rotation axis, angular velocity (fig. 9-12)."""
    plt = mpl()
    t = np.linspace(traj.t0, traj.tf, 3000)
    p, v = traj.sample(t), traj.sample(t, 1)
    q, w = sampler(t)
    rv = qt.to_rotvec(q)
    ang = np.linalg.norm(rv, axis=1, keepdims=True)
    axis = np.where(ang > 1e-9, rv / np.maximum(ang, 1e-300), 0.0)
    fig = plt.figure(figsize=(13, 9))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], lw=1.6, label="planned path")
    for s in segs:
        cp = s.curve.points
        ax.plot(cp[:, 0], cp[:, 1], cp[:, 2], "--", color="0.6", lw=0.8)
        ax.plot(cp[1:3, 0], cp[1:3, 1], cp[1:3, 2], "s", color="0.5", ms=3)
    wp = traj.sample(t_wp)
    ax.plot(wp[:, 0], wp[:, 1], wp[:, 2], "o", mfc="none", color="r", ms=8, label="waypoints")
    ax.set_xlabel("X [m]"), ax.set_ylabel("Y [m]"), ax.set_zlabel("Z [m]")
    ax.set_title("fig. 9: path (dashed: Bezier control polygons)")
    ax.legend(fontsize=8)
    panels = [(v, "velocity [m/s]", "fig. 10: Cartesian velocity", ("Vx", "Vy", "Vz")),
              (axis, "rotation axis (unit)", "fig. 11: rotation axis of the orientation",
               ("kx", "ky", "kz")),
              (w, "angular velocity [rad/s]", "fig. 12: angular velocity (world)",
               ("wx", "wy", "wz"))]
    for i, (y, lab, title, names) in enumerate(panels):
        a = fig.add_subplot(2, 2, i + 2)
        for j in range(3):
            a.plot(t, y[:, j], label=names[j])
        if i == 0:
            a.plot(t, np.linalg.norm(v, axis=1), "k:", lw=1, label="|V|")
        if i == 2:
            a.plot(t, np.linalg.norm(w, axis=1), "k:", lw=1, label="|w|")
        for tb in t_wp:
            a.axvline(tb, color="0.7", lw=0.6, ls=":")
        a.set_xlabel("time [s]"), a.set_ylabel(lab), a.set_title(title)
        a.grid(alpha=0.3), a.legend(fontsize=8, ncol=4)
    seg_txt = ", ".join(f"{s.name}: k={'/'.join(f'{k:.4g}' for k in s.k)}"
                        f"{' (clamped)' if s.clamped else ''}" for s in segs)
    fig.suptitle(f"{name} — {seg_txt}", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)

@drawer("bezier_orientation_csv")
def orientation_csv(path: Path, *, traj, sampler) -> None:
    """Orientation along the motion: quaternion, rotation vector, angular velocity."""
    t = np.linspace(traj.t0, traj.tf, 2001)
    q, w = sampler(t)
    rv = qt.to_rotvec(q)
    data = np.column_stack([t, q, rv, w])
    header = "t,qw,qx,qy,qz,rx,ry,rz,wx,wy,wz"
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.10g")
