"""Figure of the active-compliance simulation (paper 004 section 4)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .figures import drawer, mpl


@drawer("compliance")
def compliance_png(path: Path, *, name: str, log, adm) -> None:
    """Position vs plan, force estimate, compliance offset (paper 004 fig. 13/14 style)."""
    plt = mpl()

    fig, ax = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j, n in enumerate("xyz"):
        (line,) = ax[0].plot(log.t, log.x[:, j], label=f"P{n}")
        ax[0].plot(log.t, log.plan[:, j], "--", color=line.get_color(), lw=0.9, label=f"plan {n}")
        ax[1].plot(log.t, log.f_meas[:, j], color=line.get_color(), lw=0.7, label=f"F{n} (estimate)")
        ax[2].plot(log.t, 1e3 * log.x_e[:, j], color=line.get_color(), label=f"Xe {n}")
    fmin = np.max(np.broadcast_to(adm.f_min, (3,)))
    for s in (1, -1):
        ax[1].axhline(s * fmin, color="k", ls=":", lw=0.8)
    ax[0].set_ylabel("position [m]"), ax[1].set_ylabel("force [N]\n(dotted: ±F_min)")
    ax[2].set_ylabel("compliance X_e [mm]"), ax[2].set_xlabel("time [s]")
    for a in ax:
        a.grid(alpha=0.3), a.legend(fontsize=7, ncol=6)
    fig.suptitle(f"{name}: active compliance (paper 004 fig. 13/14 style)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
