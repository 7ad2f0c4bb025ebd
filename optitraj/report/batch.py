"""Figure of a one-parameter batch sweep (batch.png)."""

from __future__ import annotations

from pathlib import Path

from .figures import mpl


def plot_sweep(records: list[dict], param: str, path: Path) -> None:
    """Duration and kappa_jerk of every case against the one swept parameter."""
    plt = mpl()

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for case in sorted({r["case"] for r in records}):
        rs = sorted((r for r in records if r["case"] == case and r.get("duration_s") is not None),
                    key=lambda r: r["params"][param])
        x = [r["params"][param] for r in rs]
        axes[0].plot(x, [r["duration_s"] for r in rs], "o-", label=case)
        axes[1].plot(x, [(r.get("metrics") or {}).get("kappa_jerk") for r in rs], "o-", label=case)
    for ax, lab in zip(axes, ("duration [s]", "κ_jerk")):
        ax.set_xlabel(param)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
