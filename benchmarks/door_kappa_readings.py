"""Paper 001, eq. (29): which reading of kappa_2 (if any) reproduces Table 6?

kappa_1 (eq. 23) and kappa_2 (eq. 29) depend only on the time allocation and the degree (the
matrix ``(C_N)^-1`` of eq. 20-21 is built from the key times alone), not on the robot, the path
or the rotations; kappa_dz (the height of the spline's highest point above p3) depends on the
z key values and the key times only (the B-spline interpolates each coordinate separately), so
it is the same with or without Table 4. Everything here is therefore exact and solver-free: a
0.5 ms grid of T1 over the planner's bounds [0.010, 0.115] s.

Readings (M is the matrix the index is applied to, A its off-diagonal part, lambda its
eigenvalues):

- ``off_share`` (in use): ``||A||_F / ||M||_F``; smaller = less coupling, like kappa_1.
- ``printed``: ``(||M||_F - ||A||_F) / ||M||_F``, the printed numerator with eq. (28)'s
  ``(sum lambda^2)^1/2 = ||M||_F``; equals ``1 - off_share`` (minimizing it rewards coupling).
- ``eigen_literal``: ``((sum |lambda|^2)^1/2 - ||A||_F) / (sum |lambda|^4)^1/2``, the printed
  symbols taken literally (eq. 28's identity fails for a non-symmetric M).

each on ``M = (C_N)^-1`` (the paper's eq. 21) and on ``M = C_N``; kappa_def = min(kappa_1,
kappa_2). Table 6 (k5): the min-deformation T1 is 0.054 s, with LESS deformation than the
min-jerk allocation (T1 = 0.028 s, kappa_dz 11.4 mm in Table 5).

Usage: ``python benchmarks/door_kappa_readings.py [--blend-mm 20] [--no-write]``: prints the
table and (at the spec's blend) writes ``docs/reproduction/001_kappa_readings.md``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import yaml

from optitraj.curves.bspline import interpolate
from optitraj.methods.bspline.door import door_key_poses
from optitraj.verify import extrema

T_TOTAL = 0.25
GRID = np.round(np.arange(0.010, 0.11501, 0.0005), 6)
SPEC = Path(__file__).resolve().parents[1] / "problems" / "parallel_robot_door.yaml"
PAPER = {"T1_min_def_k5": 0.054, "T1_min_jerk": 0.028}


def spec_blend_mm() -> float:
    """path.blend of the spec's k5_min_jerk_no_rotation case, in mm."""
    cases = yaml.safe_load(SPEC.read_text(encoding="utf-8"))["cases"]
    case = next(c for c in cases if c["name"] == "k5_min_jerk_no_rotation")
    return 1e3 * float(case.get("path", {}).get("blend", 0.01))


def kappa_1(M: np.ndarray) -> float:
    A = np.abs(M)
    return float((A.sum() - np.trace(A)) / np.trace(A))


def kappa_2(M: np.ndarray, reading: str) -> float:
    fro = np.linalg.norm(M)
    off = np.sqrt(max(fro**2 - np.sum(np.diag(M) ** 2), 0.0))
    if reading == "off_share":
        return float(off / fro)
    if reading == "printed":
        return float((fro - off) / fro)
    if reading == "eigen_literal":
        lam = np.abs(np.linalg.eigvals(M))
        return float((np.sqrt(np.sum(lam**2)) - off) / np.sqrt(np.sum(lam**4)))
    raise ValueError(reading)


READINGS = ("off_share", "printed", "eigen_literal")


def scan(k: int, blend_mm: float) -> dict:
    """Arrays over GRID: kappa_1 and kappa_2 of every reading on both matrices, kappa_dz (mm)."""
    P = door_key_poses(0.7, 0.025, blend_mm * 1e-3, -1.0, np.zeros((3, 5)))
    out: dict = {"kappa_dz_mm": []}
    for T1 in GRID:
        T2 = T_TOTAL / 2 - T1
        curve, C = interpolate(P, np.cumsum([0.0, T1, T2, T2, T1]), k)
        ex = extrema(curve.to_trajectory(), max_order=0)
        out["kappa_dz_mm"].append(max((ex.maximum["position"][2] - P[2, 2]) * 1e3, 0.0))
        for mname, M in (("inv", np.linalg.inv(C)), ("C", C)):
            out.setdefault(f"{mname}:kappa_1", []).append(kappa_1(M))
            for r in READINGS:
                out.setdefault(f"{mname}:{r}", []).append(kappa_2(M, r))
    return {key: np.asarray(v) for key, v in out.items()}


def monotone(v: np.ndarray) -> str:
    d = np.diff(v)
    if np.all(d >= -1e-12):
        return "rises with T1"
    if np.all(d <= 1e-12):
        return "falls with T1"
    return (f"not monotone: min at T1 = {GRID[int(np.argmin(v))]:.4f}, max at "
            f"{GRID[int(np.argmax(v))]:.4f}")


def table(blend_mm: float) -> str:
    s = {k: scan(k, blend_mm) for k in (5, 7)}
    lines = [f"κ indices against T1 (0.5 ms grid over [0.010, 0.115] s); κ_Δz with p1 "
             f"{blend_mm:g} mm below the top (independent of Table 4).", "",
             "| matrix | κ2 reading | κ1 (k5) | κ2 (k5) | κ_def = min: k5 argmin T1 (s), "
             "κ_Δz there (mm) | k7 argmin T1 (s), κ_Δz (mm) | Table 6 (k5 T1 = 0.054, less "
             "deformation than min-jerk)? |", "|---|---|---|---|---|---|---|"]
    for mname, label in (("inv", "(C_N)⁻¹ (eq. 21)"), ("C", "C_N")):
        for r in READINGS:
            cells = [label, f"`{r}`", monotone(s[5][f"{mname}:kappa_1"]),
                     monotone(s[5][f"{mname}:{r}"])]
            verdict = []
            for k in (5, 7):
                kdef = np.minimum(s[k][f"{mname}:kappa_1"], s[k][f"{mname}:{r}"])
                i = int(np.argmin(kdef))
                cells.append(f"{GRID[i]:.4f}, {s[k]['kappa_dz_mm'][i] + 0.0:.2f}")
                if k == 5:
                    i_mj = int(np.argmin(np.abs(GRID - PAPER["T1_min_jerk"])))
                    verdict = (abs(GRID[i] - PAPER["T1_min_def_k5"]) <= 0.005
                               and s[5]["kappa_dz_mm"][i] < s[5]["kappa_dz_mm"][i_mj])
            cells.append("yes" if verdict else "no")
            lines.append("| " + " | ".join(cells) + " |")
    lines += ["", "κ_Δz (mm) on the grid, for reference: " + ", ".join(
        f"T1 = {T1:.3f}: k5 {s[5]['kappa_dz_mm'][j]:.2f} / k7 {s[7]['kappa_dz_mm'][j]:.2f}"
        for T1 in (0.010, 0.028, 0.040, 0.054, 0.060, 0.080, 0.100)
        for j in [int(np.argmin(np.abs(GRID - T1)))])]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--blend-mm", type=float, default=None,
                    help="p1 below the top (default: the spec's no-rotation cases)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)
    text = table(spec_blend_mm() if args.blend_mm is None else args.blend_mm)
    print(text)
    if not args.no_write and args.blend_mm is None:
        out = SPEC.parents[1] / "docs" / "reproduction" / "001_kappa_readings.md"
        out.write_text("<!-- generated by benchmarks/door_kappa_readings.py; do not edit -->\n"
                       + text + "\n", encoding="utf-8")
        print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
