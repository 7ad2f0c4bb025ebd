"""Figure of a one-parameter batch sweep (batch.png)."""

from __future__ import annotations

from pathlib import Path

from .figures import mpl


def is_log_sweep(values) -> bool:
    """True for a positive geometric sweep spanning 20x or more (``log:a:b:n``): drawn on a
    log axis, where its points are evenly spaced."""
    import numpy as np

    x = np.unique(np.asarray([v for v in values if isinstance(v, (int, float))], float))
    if x.size < 3 or np.any(x <= 0) or x[-1] / x[0] < 20:
        return False
    r = np.diff(np.log(x))
    return bool(np.allclose(r, r.mean(), rtol=1e-6))


def kappa_label(records: list[dict]) -> str:
    """``κ_jerk [rad/s^2.5]`` when every record's joints share one unit, else the general form."""
    units = {u for r in records for u in (r.get("units") or ["?"])}
    base = units.pop() if len(units) == 1 and "?" not in units and "SI" not in units else None
    return f"κ_jerk [{base}/s^2.5]" if base else "κ_jerk [(joint unit)/s^2.5]"


def plot_sweep(records: list[dict], param: str, path: Path) -> None:
    """Duration and kappa_jerk of every case against the one swept parameter (a log axis for a
    geometric sweep)."""
    plt = mpl()

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for case in sorted({r["case"] for r in records}):
        rs = sorted((r for r in records if r["case"] == case and r.get("duration_s") is not None),
                    key=lambda r: r["params"][param])
        x = [r["params"][param] for r in rs]
        axes[0].plot(x, [r["duration_s"] for r in rs], "o-", label=case)
        axes[1].plot(x, [(r.get("metrics") or {}).get("kappa_jerk") for r in rs], "o-", label=case)
    log = is_log_sweep([r["params"][param] for r in records])
    for ax, lab in zip(axes, ("duration [s]", kappa_label(records))):
        if log:
            ax.set_xscale("log")
        ax.set_xlabel(param + (" (log scale)" if log else ""))
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
