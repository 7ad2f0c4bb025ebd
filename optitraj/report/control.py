"""Tracking plots (matplotlib is imported only inside the function)."""

from __future__ import annotations

from pathlib import Path

from .figures import drawer, mpl


@drawer("tracking")
def plot_tracking(path: str | Path, *, result, title: str | None = None) -> Path:
    """Desired vs actual position, tracking error and joint torque vs time.

    Parameters
    ----------
    result : SimulationResult
    path : str or Path
        PNG file to write.
    """
    plt = mpl()
    t = result.t
    n = result.q.shape[1]
    names = result.joint_names or tuple(f"q{j + 1}" for j in range(n))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 9), sharex=True)
    for j in range(n):
        c = colors[j % len(colors)]
        axes[0].plot(t, result.q_ref[:, j], "--", color=c, lw=1.6, label=f"{names[j]} desired")
        axes[0].plot(t, result.q[:, j], "-", color=c, lw=0.9, label=f"{names[j]} actual")
        axes[1].plot(t, result.error[:, j], color=c, lw=1.1,
                     label=f"{names[j]}: max |e| = {result.max_abs_error[j]:.3g} rad")
        axes[2].plot(t, result.torque[:, j], color=c, lw=1.1, label=names[j])
    tf = getattr(result.reference, "tf", None)
    for ax in axes:
        if tf is not None and tf < t[-1]:
            ax.axvline(tf, color="0.6", lw=0.7, ls=":")
        ax.grid(alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    axes[0].set_ylabel("position [rad]")
    axes[1].set_ylabel("error q* - q [rad]")
    axes[1].ticklabel_format(axis="y", style="sci", scilimits=(-2, 2))
    axes[2].set_ylabel("torque [N m]")
    axes[2].set_xlabel("time [s]")
    mode = "continuous" if result.zoh_rate is None else f"ZOH {result.zoh_rate:g} Hz"
    fig.suptitle(title or f"{result.controller.get('controller', '')} tracking ({mode})")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
