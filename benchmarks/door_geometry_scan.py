"""Paper 001 with Table 4's rotations: is the paper's T1 = 0.028 s reachable for ANY 6-RSS?

Two pieces of evidence, both computed here (fixed seed, no IPOPT: dense scans of the one
allocation parameter T1, refined by bounded Brent, so the result does not depend on a solver):

1. Geometry-free facts of the pose spline (Table 4 rotations, key times (T1, T2, T2, T1)):
   the range of the Euler angles at T1 = 0.028 s, the T1 interval in which they stay inside
   +-30 deg (the paper's bound) and +-40 deg (ours), and the T1 that minimizes the ROTATION
   part of the task-space jerk, ``int |(alpha''', beta''', gamma''')|^2 dt`` (exact Gauss
   quadrature of the piecewise polynomial).
2. A scan over random 6-RSS geometries (link lengths, radii, joint pair spacings; the path
   height z0 placed where the key poses are deepest inside the workspace). For each geometry
   whose no-opt path (T1 = 0.060 s) is reachable within the planner's default reach limit
   ((G/R)^2 <= 0.9, eq. 2) for k5 and k7: the kappa_jerk-optimal T1 (eq. 18; only IK
   existence imposed, the angle bound is reported separately by part 1), the change of the
   maximum joint jerk at it, and at T1 = 0.028 s, against T1 = 0.060 s.

Usage::

    python benchmarks/door_geometry_scan.py            # 80 geometries, writes the docs table
    python benchmarks/door_geometry_scan.py --quick    # 4 geometries, no files
    python benchmarks/door_geometry_scan.py -n 40

Writes ``docs/reproduction/001_geometry_scan.md`` unless ``--quick``/``--no-write``.
Joint jerk is exact at each evaluation point (CasADi AD through the IK, as in the planner);
its maximum is taken on ``SAMPLES`` points plus the key times.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from optitraj.curves.bspline import interpolate
from optitraj.methods.bspline.door import door_key_poses
from optitraj.methods.bspline.planner import TABLE4
from optitraj.robots.rss_parallel import RSSParallel
from optitraj.verify import extrema

SEED = 16
T_TOTAL, T1_REF, T1_PAPER = 0.25, 0.060, 0.028
T1_GRID = np.round(np.arange(0.010, 0.11501, 0.0025), 6)
N_GAUSS, SAMPLES = 10, 601
# the planner's default limits.reach: (G/R)^2 <= 0.9 <=> reach margin 1 - |G|/R >= 1 - sqrt(0.9)
MIN_REACH_MARGIN = 1.0 - np.sqrt(0.9)
DEG = 180.0 / np.pi
OUT = Path(__file__).resolve().parents[1] / "docs" / "reproduction"


def times(T1: float) -> np.ndarray:
    T2 = T_TOTAL / 2 - T1
    return np.cumsum([0.0, T1, T2, T2, T1])


def pose_curve(P: np.ndarray, T1: float, k: int):
    return interpolate(P, times(T1), k)[0]


# ------------------------------------------------------------------ 1: the pose spline alone
def angle_range_deg(P: np.ndarray, T1: float, k: int) -> tuple[float, float]:
    """Exact min and max over the three Euler angles of the pose spline (degrees)."""
    ex = extrema(pose_curve(P, T1, k).to_trajectory(), max_order=0)
    return (float(np.rad2deg(ex.minimum["position"][3:].min())),
            float(np.rad2deg(ex.maximum["position"][3:].max())))


def rotation_jerk_energy(P: np.ndarray, T1: float, k: int) -> float:
    """``int_0^T |(alpha''', beta''', gamma''')|^2 dt`` (rad^2/s^5), exact Gauss per span."""
    c = pose_curve(P, T1, k)
    xg, wg = np.polynomial.legendre.leggauss(k)  # exact for degree 2 (k - 3) <= 2k - 1
    knots = np.unique(c.knots) * c.duration
    total = 0.0
    for a, b in zip(knots[:-1], knots[1:]):
        t = a + (xg + 1) / 2 * (b - a)
        total += float(np.sum(wg[:, None] * (b - a) / 2 * c(t, 3)[:, 3:] ** 2))
    return total


def argmin_T1(f, lo: float = 0.010, hi: float = 0.115) -> float:
    """Grid over :data:`T1_GRID`, then bounded Brent around the best grid point."""
    grid = T1_GRID[(T1_GRID >= lo) & (T1_GRID <= hi)]
    vals = np.array([f(T1) for T1 in grid])
    if not np.isfinite(vals).any():
        return float("nan")
    i = int(np.nanargmin(np.where(np.isfinite(vals), vals, np.nan)))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    r = minimize_scalar(lambda x: min(f(x), 1e300), bounds=(a, b), method="bounded",
                        options={"xatol": 1e-5})
    return float(r.x)


def angle_feasible_intervals(P: np.ndarray, k: int, bounds_deg=(30.0, 40.0)) -> dict:
    """Per bound: smallest and largest T1 of a 0.5 ms grid whose Euler angles stay within it."""
    grid = np.arange(0.010, 0.1151, 0.0005)
    worst = np.array([max(abs(v) for v in angle_range_deg(P, T1, k)) for T1 in grid])
    out = {}
    for bound in bounds_deg:
        ok = grid[worst <= bound]
        out[bound] = (float(ok.min()), float(ok.max())) if ok.size else (np.nan, np.nan)
    return out


def rotation_evidence(z0: float = -1.0, blend: float = 0.01) -> dict:
    """Part 1 for k5 and k7 with Table 4 (independent of the robot)."""
    P = door_key_poses(0.7, 0.025, blend, z0, np.array(TABLE4))
    out = {}
    for k in (5, 7):
        within = angle_feasible_intervals(P, k)
        out[k] = {"angles_at_0.028_deg": angle_range_deg(P, T1_PAPER, k),
                  "angles_at_0.060_deg": angle_range_deg(P, T1_REF, k),
                  "T1_min_rotation_jerk_s": argmin_T1(lambda T1, k=k: rotation_jerk_energy(P, T1, k)),
                  "T1_within_30deg_s": within[30.0], "T1_within_40deg_s": within[40.0]}
    return out


# ------------------------------------------------------------------ 2: random geometries
def random_robot(rng: np.random.Generator) -> RSSParallel:
    """A 6-RSS with motors at 120 k +- dphi and platform joints at 120 k +- dpsi."""
    dphi, dpsi = np.deg2rad(rng.uniform(3, 20)), np.deg2rad(rng.uniform(35, 58))
    base = np.deg2rad([0.0, 0.0, 120.0, 120.0, 240.0, 240.0])
    sign = np.array([-1, 1, -1, 1, -1, 1])
    return RSSParallel(a=float(rng.uniform(0.25, 0.45)), b=float(rng.uniform(0.10, 0.28)),
                       l1=float(rng.uniform(0.25, 0.45)), l2=float(rng.uniform(0.85, 1.35)),
                       phi=tuple(base + sign * dphi), psi=tuple(base + sign * dpsi))


def place_path(robot: RSSParallel) -> float:
    """z0 (bottom of the path) maximizing the smallest reach margin of the five key poses."""
    best, z_best = -np.inf, float("nan")
    for z0 in np.arange(-0.30, -1.80, -0.01):
        P = door_key_poses(0.7, 0.025, 0.01, z0, np.array(TABLE4))
        with np.errstate(invalid="ignore"):
            m = np.nanmin(np.where(np.isfinite(r := robot.reach_margin(tuple(P.T))), r, -1.0))
        if m > best:
            best, z_best = m, float(z0)
    return z_best if best > 0 else float("nan")


def jerk_function(robot: RSSParallel):
    """CasADi ``(x, x', x'', x''') -> theta'''``: the planner's IK jet without the torques."""
    import casadi as ca

    s = ca.SX.sym("s")
    X = [ca.SX.sym(f"x{r}", 6) for r in range(4)]
    xs = X[0] + X[1] * s + X[2] * s**2 / 2 + X[3] * s**3 / 6
    d = ca.vertcat(*robot.ik([xs[i] for i in range(6)]))
    for _ in range(3):
        d = ca.jacobian(d, s)
    return ca.Function("jerk", X, [ca.substitute(d, s, 0)])


def joint_jerk(f, c, t: np.ndarray) -> np.ndarray:
    """(N, 6) joint jerk in deg/s^3 (NaN where the IK has no solution)."""
    return np.array(f(*(c(t, r).T for r in range(4)))).T * DEG


def kappa_jerk(f, c) -> float:
    """eq. (18) by N_GAUSS-point Gauss per knot span; inf if the IK fails anywhere."""
    xg, wg = np.polynomial.legendre.leggauss(N_GAUSS)
    knots = np.unique(c.knots) * c.duration
    total = 0.0
    for a, b in zip(knots[:-1], knots[1:]):
        with np.errstate(invalid="ignore"):
            j = joint_jerk(f, c, a + (xg + 1) / 2 * (b - a))
        if not np.all(np.isfinite(j)):
            return float("inf")
        total += np.sum(wg[:, None] * (b - a) / 2 * j**2) / 6.0
    return float(np.sqrt(total))


def max_jerk(f, c, T1: float) -> float:
    t = np.unique(np.r_[np.linspace(0.0, T_TOTAL, SAMPLES), times(T1)])
    with np.errstate(invalid="ignore"):
        j = joint_jerk(f, c, t)
    return float(np.abs(j).max()) if np.all(np.isfinite(j)) else float("nan")


def scan_geometry(robot: RSSParallel, z0: float, degrees=(5, 7)) -> dict | None:
    """Optimal T1 and max-jerk changes for one geometry, or None if the no-opt path fails."""
    P = door_key_poses(0.7, 0.025, 0.01, z0, np.array(TABLE4))
    f = jerk_function(robot)
    row = {"z0": z0}
    for k in degrees:
        c_ref = pose_curve(P, T1_REF, k)
        with np.errstate(invalid="ignore"):
            margin = robot.reach_margin(tuple(c_ref(np.linspace(0, T_TOTAL, SAMPLES)).T))
        if not np.nanmin(np.where(np.isfinite(margin), margin, -1.0)) >= MIN_REACH_MARGIN:
            return None
        ref = max_jerk(f, c_ref, T1_REF)
        if not np.isfinite(ref):
            return None
        T1 = argmin_T1(lambda x, k=k: kappa_jerk(f, pose_curve(P, x, k)))
        jo = max_jerk(f, pose_curve(P, T1, k), T1)
        jp = max_jerk(f, pose_curve(P, T1_PAPER, k), T1_PAPER)
        row[k] = {"T1_opt_s": T1, "ref_max_j": ref,
                  "dj_opt_pct": 100 * (jo / ref - 1),
                  "dj_028_pct": 100 * (jp / ref - 1) if np.isfinite(jp) else float("nan")}
    return row


def run_scan(n: int, seed: int = SEED) -> list[dict]:
    """One row per geometry (of ``n`` drawn) whose no-opt path is reachable."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        robot = random_robot(rng)
        z0 = place_path(robot)
        if np.isfinite(z0):
            row = scan_geometry(robot, z0)
            if row is not None:
                rows.append(row | {"robot": robot})
    return rows


def _stats(v) -> str:
    v = np.asarray([x for x in v if np.isfinite(x)])
    if v.size == 0:
        return "– | – | –"
    return f"{v.min():.4g} | {np.median(v):.4g} | {v.max():.4g}"


def markdown(rows, n_tried, evidence, ours) -> str:
    lines = ["| quantity | k | min | median | max |", "|---|---|---|---|---|"]
    for k in (5, 7):
        lines += [f"| κ_jerk-optimal T1 (s) | {k} | {_stats(r[k]['T1_opt_s'] for r in rows)} |",
                  f"| Δ max joint jerk at that T1 | {k} | "
                  f"{_stats(r[k]['dj_opt_pct'] for r in rows)} |",
                  f"| Δ max joint jerk at T1 = 0.028 s | {k} | "
                  f"{_stats(r[k]['dj_028_pct'] for r in rows)} |",
                  f"| no-opt max joint jerk (°/s³) | {k} | "
                  f"{_stats(r[k]['ref_max_j'] for r in rows)} |"]
    nan028 = {k: sum(1 for r in rows if not np.isfinite(r[k]["dj_028_pct"])) for k in (5, 7)}
    text = [f"{len(rows)} of {n_tried} random geometries reachable (within the reach limit) "
            "along the no-opt path "
            f"(seed {SEED}); at T1 = 0.028 s the IK has no solution somewhere on the path for "
            f"{nan028[5]} (k5) / {nan028[7]} (k7) of them (left out of that row). Changes are "
            "against T1 = 0.060 s of the same geometry and degree.", "", *lines, ""]
    for k in (5, 7):
        e, o = evidence[k], ours[k]
        text.append(f"- k{k}, Table 4 (any robot): Euler angles at T1 = 0.028 s span "
                    f"{e['angles_at_0.028_deg'][0]:.1f}…{e['angles_at_0.028_deg'][1]:.1f}° "
                    f"(at 0.060 s: {e['angles_at_0.060_deg'][0]:.1f}…"
                    f"{e['angles_at_0.060_deg'][1]:.1f}°); they stay within ±30° for T1 in "
                    f"[{e['T1_within_30deg_s'][0]:.4f}, {e['T1_within_30deg_s'][1]:.4f}] s and "
                    f"within ±40° for T1 in [{e['T1_within_40deg_s'][0]:.4f}, "
                    f"{e['T1_within_40deg_s'][1]:.4f}] s; the rotation part of the task-space "
                    f"jerk is smallest at T1 = {e['T1_min_rotation_jerk_s']:.4f} s.")
        text.append(f"- k{k}, our geometry (cross-check of this scan against the planner): "
                    f"κ_jerk-optimal T1 = {o['T1_opt_s']:.4f} s, Δ max j there "
                    f"{o['dj_opt_pct']:+.1f} %, at 0.028 s "
                    + (f"{o['dj_028_pct']:+.1f} %." if np.isfinite(o["dj_028_pct"])
                       else "no IK solution along the path."))
    return "\n".join(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=80, help="random geometries (default 80)")
    ap.add_argument("--quick", action="store_true", help="4 geometries, no files")
    ap.add_argument("--no-write", action="store_true")
    args = ap.parse_args(argv)
    n = 4 if args.quick else args.n
    t0 = time.perf_counter()
    evidence = rotation_evidence()
    ours = scan_geometry(RSSParallel(), -1.0)
    rows, tried = run_scan(n), n
    text = markdown(rows, tried, evidence, ours)
    print(text)
    print(f"{tried} geometries, {time.perf_counter() - t0:.1f} s wall")
    if not (args.quick or args.no_write):
        (OUT / "001_geometry_scan.md").write_text(
            "<!-- generated by benchmarks/door_geometry_scan.py; do not edit -->\n" + text + "\n",
            encoding="utf-8")
        print(f"wrote {OUT / '001_geometry_scan.md'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
