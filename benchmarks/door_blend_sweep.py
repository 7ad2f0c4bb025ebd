"""Paper 001 without platform rotations: how the unstated blend height moves the optimum.

The blend is the height of p1 (and p5) below the top of the door path (``path.blend``); the
paper does not give it. For each blend and for the quintic and septic splines, the min-jerk
allocation (eq. 18, IPOPT, every constraint of eq. 19) is solved with Table 4 set to zero, and
its optimal T1, the changes of the maximum joint jerk (overall and interior, see
``interior_peak`` in ``optitraj/methods/bspline/planner.py``) and of the maximum torque against
the no-opt allocation (T1, T2) = (0.060, 0.065) s of the same path, and kappa_dz are tabulated.

The blend of the ``*_no_rotation`` cases of ``problems/parallel_robot_door.yaml`` is then
CHOSEN from this sweep by matching the paper's optimal time T1 = 0.028 s (Table 5, both
degrees): the grid blend that minimizes the summed squared T1 error of k5 and k7. This
calibrates one geometric parameter that the paper leaves out against the paper's optimal time
ONLY; no jerk or torque number enters the choice.

Usage::

    python benchmarks/door_blend_sweep.py            # 5..24 mm in 1 mm steps, writes docs
    python benchmarks/door_blend_sweep.py --quick    # 2 blends, no files written

Writes ``docs/reproduction/001_blend_sweep.md`` and ``docs/reproduction/001_blend_sweep.png``
(unless ``--quick`` or ``--no-write``). Every row is a certified result (status optimal and
the independent check passed) or the table says which is not.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from optitraj.methods.bspline.planner import DoorCase
from optitraj.solving import solve_case

PAPER_T1_S = 0.028        # Table 5, k5 and k7 (min jerk)
ZERO_ROTATIONS = [[0.0] * 5 for _ in range(3)]
DEFAULT_BLENDS_MM = tuple(float(b) for b in range(5, 25))
OUT = Path(__file__).resolve().parents[1] / "docs" / "reproduction"
KEYS = ("T1_s", "max_j_change_pct", "max_j_interior_change_pct", "max_tau_change_pct",
        "kappa_dz_mm", "max_j_deg_s3", "max_j_interior_deg_s3", "max_tau_Nm")


def sweep_case(blend_mm: float, degree: int, *, samples: int = 1001) -> DoorCase:
    """The min-jerk, no-rotation case of one sweep point."""
    return DoorCase(name=f"k{degree}_blend{blend_mm:g}mm", degree=degree, objective="min_jerk",
                    samples=samples, path={"blend": blend_mm * 1e-3,
                                           "rotations_deg": ZERO_ROTATIONS})


def run_sweep(blends_mm=DEFAULT_BLENDS_MM, degrees=(5, 7), *, samples: int = 1001) -> list[dict]:
    """Solve every (blend, degree); one row per point with the metrics in :data:`KEYS`."""
    rows = []
    for b in blends_mm:
        for k in degrees:
            r = solve_case(sweep_case(b, k, samples=samples))
            row = {"blend_mm": float(b), "degree": k, "status": r.status.value,
                   "certified": bool(r.ok)}
            m = r.metrics
            row |= {key: float("nan") if m.get(key) is None else m[key] for key in KEYS}
            ref = m.get("reference", {})
            row["ref_max_j_deg_s3"] = ref.get("max_j_deg_s3", float("nan"))
            row["ref_max_tau_Nm"] = ref.get("max_tau_Nm", float("nan"))
            rows.append(row)
    return rows


def choose_blend(rows: list[dict], target_T1: float = PAPER_T1_S) -> float:
    """The swept blend (mm) minimizing sum over degrees of (T1 - target)^2; certified rows only."""
    blends = sorted({r["blend_mm"] for r in rows})
    err = {}
    for b in blends:
        pts = [r for r in rows if r["blend_mm"] == b]
        if pts and all(r["certified"] for r in pts):
            err[b] = sum((r["T1_s"] - target_T1) ** 2 for r in pts)
    if not err:
        raise ValueError("no blend has a certified result for every degree")
    return min(err, key=err.get)


def markdown(rows: list[dict], chosen: float | None) -> str:
    """The sweep as a markdown table (one line per blend, k5 | k7 side by side)."""
    degrees = sorted({r["degree"] for r in rows})
    head = "| blend (mm) | " + " | ".join(
        f"k{k} T1 (s) | k{k} Δmax j | k{k} Δmax j interior | k{k} Δmax τ | k{k} κ_Δz (mm)"
        for k in degrees) + " |"
    sep = "|---" * (1 + 5 * len(degrees)) + "|"
    lines = [head, sep]
    for b in sorted({r["blend_mm"] for r in rows}):
        cells = [f"**{b:g}**" if chosen is not None and b == chosen else f"{b:g}"]
        for k in degrees:
            r = next(x for x in rows if x["blend_mm"] == b and x["degree"] == k)
            flag = "" if r["certified"] else f" ({r['status']}, not certified)"
            cells += [f"{r['T1_s']:.4f}{flag}", f"{r['max_j_change_pct']:+.1f} %",
                      f"{r['max_j_interior_change_pct']:+.1f} %",
                      f"{r['max_tau_change_pct']:+.1f} %", f"{r['kappa_dz_mm']:.2f}"]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def figure(rows: list[dict], path: Path, chosen: float | None) -> None:
    """T1, jerk changes and torque change against the blend (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for i, k in enumerate(sorted({r["degree"] for r in rows})):
        pts = sorted((r for r in rows if r["degree"] == k), key=lambda r: r["blend_mm"])
        b = [r["blend_mm"] for r in pts]
        c = f"C{i}"
        ax[0].plot(b, [r["T1_s"] for r in pts], "o-", color=c, label=f"k{k}")
        ax[1].plot(b, [r["max_j_change_pct"] for r in pts], "o-", color=c,
                   label=f"k{k} overall")
        ax[1].plot(b, [r["max_j_interior_change_pct"] for r in pts], "s--", color=c,
                   label=f"k{k} interior")
        ax[2].plot(b, [r["max_tau_change_pct"] for r in pts], "o-", color=c, label=f"k{k}")
    ax[0].axhline(PAPER_T1_S, color="k", lw=0.8, ls=":", label="paper T1 = 0.028 s")
    ax[1].axhline(-66.4, color="C0", lw=0.8, ls=":", label="paper k5 -66.4 %")
    ax[1].axhline(-77.3, color="C1", lw=0.8, ls=":", label="paper k7 -77.3 %")
    ax[2].axhline(-36.4, color="C0", lw=0.8, ls=":", label="paper k5 -36.4 %")
    ax[2].axhline(-37.6, color="C1", lw=0.8, ls=":", label="paper k7 -37.6 %")
    titles = ("optimal T1 (s)", "max joint jerk change vs no-opt (%)",
              "max torque change vs no-opt (%)")
    for a, title in zip(ax, titles):
        if chosen is not None:
            a.axvline(chosen, color="0.5", lw=0.8)
        a.set_title(title, fontsize=10)
        a.set_xlabel("blend: p1 below the top of the path (mm)")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle("Paper 001, no platform rotation: min-jerk allocation against the blend"
                 + (f" (chosen {chosen:g} mm)" if chosen is not None else ""))
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="2 blends, 301 samples, no files")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    blends, samples = ((10.0, 20.0), 301) if args.quick else (DEFAULT_BLENDS_MM, 1001)
    t0 = time.perf_counter()
    rows = run_sweep(blends, samples=samples)
    chosen = choose_blend(rows)
    table = markdown(rows, chosen)
    wall = time.perf_counter() - t0
    at = {r["degree"]: r for r in rows if r["blend_mm"] == chosen}
    summary = (f"Chosen blend (T1 matched to the paper's {PAPER_T1_S} s): **{chosen:g} mm** "
               f"-> " + "; ".join(f"k{k}: T1 = {r['T1_s']:.4f} s, max j {r['max_j_change_pct']:+.1f} %"
                                  f" (interior {r['max_j_interior_change_pct']:+.1f} %), max τ "
                                  f"{r['max_tau_change_pct']:+.1f} %" for k, r in sorted(at.items())))
    print(table)
    print(summary)
    print(f"{len(rows)} solves, {wall:.1f} s wall")
    if not (args.quick or args.no_write):
        OUT.mkdir(parents=True, exist_ok=True)
        (OUT / "001_blend_sweep.md").write_text(
            "<!-- generated by benchmarks/door_blend_sweep.py; do not edit -->\n"
            "Min-jerk allocation without platform rotation, changes against the no-opt "
            "allocation (0.060, 0.065) s of the same path and degree.\n\n"
            + table + "\n\n" + summary + "\n", encoding="utf-8")
        figure(rows, OUT / "001_blend_sweep.png", chosen)
        print(f"wrote {OUT / '001_blend_sweep.md'} and {OUT / '001_blend_sweep.png'}")
    return 0 if all(r["certified"] for r in rows) else 1


if __name__ == "__main__":
    raise SystemExit(main())
