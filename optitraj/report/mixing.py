"""Figures of the paper-000 mixing-control simulations (tracking errors per variant/scenario)."""

from __future__ import annotations

from .figures import drawer, mpl


def plot_mixing(sims: dict, variants, scenarios, names, units, scales, path, title: str = ""):
    """Tracking error of every variant: one row per joint, one column per scenario.

    Parameters
    ----------
    sims : dict ``(variant, scenario) -> SimulationResult``
    names, units : sequences of length n (joint names, display units)
    scales : array, shape (n,)
        SI value of one display unit (errors are divided by it).
    """
    plt = mpl()
    n = len(names)
    fig, axes = plt.subplots(n, len(scenarios), figsize=(4.2 * len(scenarios), 2.6 * n),
                             sharex=True, squeeze=False)
    for c, scen in enumerate(scenarios):
        for v in variants:
            r = sims[(v, scen)]
            for j in range(n):
                axes[j, c].plot(r.t, r.error[:, j] / scales[j], lw=1.0,
                                label=f"{v.upper()} max {r.max_abs_error[j] / scales[j]:.2g}")
        for j in range(n):
            ax = axes[j, c]
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best")
            ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
            if c == 0:
                ax.set_ylabel(f"e {names[j]} [{units[j]}]")
            if j == 0:
                ax.set_title(scen.replace("_", " "))
        axes[-1, c].set_xlabel("time [s]")
    fig.suptitle(title or "mixing control: tracking error q* - q")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_variant(sims: dict, names, units, scales, path, title: str = ""):
    """One variant: desired vs actual position, error and torque per joint (columns).

    ``sims`` maps scenario -> SimulationResult; the rows are position, error, torque.
    """
    plt = mpl()
    n = len(names)
    fig, axes = plt.subplots(3, n, figsize=(4.4 * n, 8.0), sharex=True, squeeze=False)
    first = next(iter(sims.values()))
    tunit = ["N m" if u in ("rad", "deg") else "N" for u in units]
    for j in range(n):
        axes[0, j].plot(first.t, first.q_ref[:, j] / scales[j], "k--", lw=1.8, label="desired")
        for scen, r in sims.items():
            axes[0, j].plot(r.t, r.q[:, j] / scales[j], lw=0.9, label=f"actual, {scen}")
            axes[1, j].plot(r.t, r.error[:, j] / scales[j], lw=0.9,
                            label=f"{scen}: max {r.max_abs_error[j] / scales[j]:.2g}")
            axes[2, j].plot(r.t, r.torque[:, j], lw=0.9, label=scen)
        axes[0, j].set_title(names[j])
        axes[0, j].set_ylabel(f"position [{units[j]}]")
        axes[1, j].set_ylabel(f"error q* - q [{units[j]}]")
        axes[1, j].ticklabel_format(axis="y", style="sci", scilimits=(-2, 3))
        axes[2, j].set_ylabel(f"torque / force [{tunit[j]}]")
        axes[2, j].set_xlabel("time [s]")
        for ax in axes[:, j]:
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, loc="best")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


@drawer("mixing_summary")
def _mixing_summary(path, *, sims, variants, scenarios, names, units, scales, title=""):
    plot_mixing(sims, variants, scenarios, names, units, scales, path, title)


@drawer("mixing_variant")
def _mixing_variant(path, *, sims, names, units, scales, title=""):
    plot_variant(sims, names, units, scales, path, title)
