"""Figures of the paper-000 fixed-time and overshoot-sweep kinds."""

from __future__ import annotations

import numpy as np

from .figures import drawer, mpl


@drawer("overshoot_sweep")
def plot_sweep(path, *, tms, pct, mono, w, case):
    """Exact overshoot vs motion time, the exact no-overshoot window shaded."""
    plt = mpl()
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(tms, pct, "-", color="C0", label="overshoot [%] (exact)")
    bad = ~np.array(mono)
    ax.plot(tms[bad], np.asarray(pct)[bad], ".", color="C3", ms=3, label="not monotone")
    for a, b in w:
        ax.axvspan(max(a, tms[0]), min(b, tms[-1]), color="C2", alpha=0.15,
                   label="exact no-overshoot window" if a == w[0][0] else None)
    ax.set_xscale("log")
    ax.set_xlabel("motion time tm [s]")
    ax.set_ylabel("overshoot [% of |xf - x0|]")
    ax.set_title(f"{case.name}: overshoot vs motion time")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


@drawer("normalized_shift")
def plot_shift(path, *, tr, other, case):
    """The same motion started at two times, in time and in normalized time (fig. 6-7)."""
    plt = mpl()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for t_, lab, ls in ((tr, f"[{case.t0:g}, {case.t0 + case.tm:g}] s", "-"),
                        (other, f"[{case.shift_t0:g}, {case.shift_t0 + case.tm:g}] s", "--")):
        t = t_.time_grid(n=600)
        x = t_.sample(t, 0)
        axes[0].plot(t, x, ls, label=lab)
        axes[1].plot((t - t_.t0) / case.tm, x, ls, label=lab)
    axes[0].set_xlabel("time t [s]")
    axes[1].set_xlabel("normalized time u = (t - t0) / tm")
    for ax in axes:
        ax.set_ylabel("position")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(f"{case.name}: same motion, different start time (paper fig. 6-7)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
