"""Figures of the benchmark report (matplotlib only here; the report assembles them)."""

from __future__ import annotations

import io
from typing import Any

import numpy as np

from .figures import mpl


def median_finite(xs):
    """Median of the finite values (None when there are none)."""
    xs = [x for x in xs if x is not None and np.isfinite(x)]
    return float(np.median(xs)) if xs else None


def _png(fig) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100)
    return buf.getvalue()


def bench_plots(records: list[dict], examples: dict[str, dict[str, Any]]) -> dict[str, bytes]:
    """The benchmark report's figures as PNG bytes, by file name.

    Parameters
    ----------
    records : list of dict
        One per (problem, method) run (see :func:`optitraj.bench.run.run_suite`).
    examples : dict
        ``{family: {method: trajectory}}``: the first problem of each family, every method.
    """
    plt = mpl()
    return {**_versus_size(plt, records), **_jerk_vs_time(plt, records),
            **{f"example_{fam}.png": _example(plt, fam, trajs) for fam, trajs in examples.items()}}


#: one marker and line style per method, so that a line lying on another stays visible
MARKERS, LINESTYLES = "osD^vP*X", ("-", "--", ":", "-.")


def certified_pct(records: list[dict], method: str) -> float:
    """Share of ``method``'s records that passed the independent check, in %."""
    rs = [r for r in records if r["method"] == method]
    return 100.0 * sum(bool(r.get("certified")) for r in rs) / len(rs) if rs else 0.0


def size_panel(ax, fam: str, rs: list[dict], key: str) -> None:
    """One family's median ``key`` by problem size on ``ax``: a distinct marker, line style and
    small horizontal offset per method (``min_time_fast`` no longer hides under
    ``min_time_ipopt``), each legend entry with the method's certified %."""
    from matplotlib.ticker import MaxNLocator

    methods = sorted({r["method"] for r in rs})
    sizes = sorted({r["size"] for r in rs})
    step = 0.04 * (max(sizes) - min(sizes) or 1)
    for i, m in enumerate(methods):
        ys = [median_finite([r.get(key) for r in rs if r["method"] == m and r["size"] == s])
              for s in sizes]
        dx = (i - (len(methods) - 1) / 2) * step
        ax.plot([s + dx for s in sizes], ys, marker=MARKERS[i % len(MARKERS)],
                linestyle=LINESTYLES[i % len(LINESTYLES)], markerfacecolor="none",
                label=f"{m} ({certified_pct(rs, m):.0f} % certified)")
    if key == "duration_ratio":
        ax.axhline(1.0, color="0.5", lw=0.8, zorder=0, label="1.0 = shortest on the problem")
    ax.set_title(fam)
    ax.xaxis.set_major_locator(MaxNLocator(integer=True))  # sizes are integers
    ax.set_xlabel("problem size (joints or waypoints)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)


def _versus_size(plt, records: list[dict]) -> dict[str, bytes]:
    """Duration ratio and solve time against the problem size, one panel per family that has
    several sizes."""
    out = {}
    fams = [f for f in sorted({r["family"] for r in records})
            if len({r["size"] for r in records if r["family"] == f}) > 1]
    if not fams:
        return out
    for key, label, log in (("duration_ratio", "duration / shortest on the problem", False),
                            ("solve_time_s", "solve time [s]", True)):
        fig, axes = plt.subplots(1, len(fams), figsize=(5 * len(fams), 3.8), squeeze=False)
        for ax, fam in zip(axes[0], fams):
            size_panel(ax, fam, [r for r in records if r["family"] == fam], key)
            ax.set_ylabel(label)
            if log:
                ax.set_yscale("log")
            else:  # no offsets like 1e-13+1 on ratio axes
                ax.ticklabel_format(axis="y", useOffset=False, style="plain")
        fig.tight_layout()
        out[f"{key}_vs_size.png"] = _png(fig)
        plt.close(fig)
    return out


def _jerk_vs_time(plt, records: list[dict]) -> dict[str, bytes]:
    """kappa_jerk against the duration ratio, one panel per family with several methods."""
    multi = [f for f in sorted({r["family"] for r in records})
             if len({r["method"] for r in records if r["family"] == f}) > 1]
    if not multi:
        return {}
    fig, axes = plt.subplots(1, len(multi), figsize=(4.8 * len(multi), 4.2), squeeze=False)
    markers = "osD^vP*X"
    for ax, fam in zip(axes[0], multi):
        rs_f = [r for r in records if r["family"] == fam]
        for i, m in enumerate(sorted({r["method"] for r in rs_f})):
            rs = [r for r in rs_f if r["method"] == m and r.get("kappa_jerk") and r.get("duration_ratio")]
            ax.scatter([r["duration_ratio"] for r in rs], [r["kappa_jerk"] for r in rs], s=22,
                       marker=markers[i % len(markers)], alpha=0.8,
                       label=f"{m} ({certified_pct(rs_f, m):.0f} % certified)")
        ax.set_xlabel("duration / shortest on the problem")
        ax.set_ylabel("κ_jerk [u/s^2.5] (lower is smoother)")
        ax.set_yscale("log")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        ax.set_title(f"{fam}: time vs smoothness")
    fig.tight_layout()
    out = {"jerk_vs_time.png": _png(fig)}
    plt.close(fig)
    return out


def _example(plt, fam: str, trajs: dict) -> bytes:
    """One problem of a family, every method: the first coordinate's position and velocity."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for m, tr in trajs.items():
        t = tr.time_grid(n=1500) if tr.exact else tr.t
        axes[0].plot(t, tr.sample(t, 0)[:, 0], label=m)
        axes[1].plot(t, tr.sample(t, 1)[:, 0], label=m)
    axes[0].set_ylabel(f"{tr.joint_names[0]}: position [SI]")
    axes[1].set_ylabel(f"{tr.joint_names[0]}: velocity [SI/s]")
    axes[1].set_xlabel("time [s]")
    axes[0].legend(fontsize=7)
    axes[0].set_title(f"{fam}: one problem, every method (first coordinate, "
                      f"{tr.joint_names[0]})")
    for ax in axes:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    png = _png(fig)
    plt.close(fig)
    return png
