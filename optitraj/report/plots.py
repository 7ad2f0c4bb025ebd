"""The generic trajectory plot of every result (position, velocity, acceleration, jerk)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..trajectory import ORDER_NAMES, Trajectory
from ..units import UNKNOWN, unit
from .figures import mpl

#: piece boundaries are drawn (dotted) up to this many pieces; beyond, they would hide the curves
MAX_BREAK_LINES = 60


def _torque_panel(result):
    """(the sampled torque check, ``t -> tau``) when the result has both, else None."""
    ver = result.verification
    chk = next((c for c in (ver.sampled if ver is not None else ()) if c.quantity == "torque"), None)
    tau = result.artifacts.get("torque")
    return None if chk is None or tau is None else (chk, tau)


def plot_result(result, path: str | Path, title: str | None = None) -> Path:
    """Position, velocity, acceleration and jerk vs time, one line per joint, limits dashed;
    with a torque check (a robot case), joint torque against its limits below.

    Exact peaks found by the verifier are marked with a dot on each curve (torque: the sampled
    check's peak).
    """
    plt = mpl()
    traj = result.trajectory
    t = traj.time_grid(n=2000) if isinstance(traj, Trajectory) else traj.t
    lim = result.limits.for_joints(traj.n_joints)
    ver = result.verification
    torque = _torque_panel(result)
    fig, axes = plt.subplots(4 + (torque is not None), 1, figsize=(9, 10 + 2.4 * (torque is not None)),
                             sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, (ax, name) in enumerate(zip(axes, ORDER_NAMES)):
        y = traj.sample(t, k)
        for j in range(traj.n_joints):
            c = colors[j % len(colors)]
            ax.plot(t, y[:, j], color=c, lw=1.4, label=traj.joint_names[j])
            if ver is not None:
                tp = ver.extrema.peak_time[name][j]
                ax.plot([tp], traj.sample(np.array([tp]), k)[:, j], "o", color=c, ms=4)
            bound = getattr(lim, name)
            if bound is not None:
                if name == "position":
                    for b in bound[j]:
                        ax.axhline(b, color=c, ls="--", lw=0.8, alpha=0.7)
                else:
                    for b in (bound[j], -bound[j]):
                        ax.axhline(b, color=c, ls="--", lw=0.8, alpha=0.7)
        if isinstance(traj, Trajectory) and 1 < traj.n_segments <= MAX_BREAK_LINES:
            for tb in traj.breaks[1:-1]:
                ax.axvline(tb, color="0.7", lw=0.6, ls=":")
        # every joint's SI unit (mixed robots: each distinct unit, e.g. "rad/s | m/s")
        us = dict.fromkeys(unit(u, k) for u in (result.units or (UNKNOWN,)))
        ax.set_ylabel(f"{name}\n[{' | '.join(us)}]")
        ax.grid(alpha=0.3)
    if torque is not None:
        chk, tau_of = torque
        tau = tau_of(t)
        ax = axes[4]
        for j in range(traj.n_joints):
            c = colors[j % len(colors)]
            ax.plot(t, tau[:, j], color=c, lw=1.4)
            ax.plot([chk.peak_time[j]], tau_of(np.array([chk.peak_time[j]]))[:, j], "o", color=c, ms=4)
            for b in (chk.limit[j], -chk.limit[j]):
                ax.axhline(b, color=c, ls="--", lw=0.8, alpha=0.7)
        ax.set_ylabel(f"torque\n[{chk.unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize=8, ncol=min(6, traj.n_joints))
    axes[-1].set_xlabel("time [s]")
    cert = "certified" if result.certified else "NOT certified"
    how = "" if ver is None else (
        f" ({ver.method}" + "".join(f" + {c.quantity} sampled" for c in ver.sampled) + ")")
    fig.suptitle(title or f"{result.name} — {result.method} — {result.status.value}, {cert}{how}")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
