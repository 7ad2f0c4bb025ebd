"""Write the paper notebooks (outputs stripped). Run: python notebooks/make_notebooks.py

Each notebook uses the public API only and reproduces its paper's tables and figures from the
specs in problems/, with the paper's printed numbers beside ours.
"""

from pathlib import Path

import nbformat as nbf

HERE = Path(__file__).parent


def notebook(cells):
    nb = nbf.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.cells = [nbf.v4.new_markdown_cell(c[3:]) if c.startswith("md:") else nbf.v4.new_code_cell(c)
                for c in cells]
    return nb


SETUP = """import os, pathlib
# run from the repository root whether started in notebooks/ or at the top
if pathlib.Path.cwd().name == "notebooks":
    os.chdir("..")
import numpy as np
import matplotlib.pyplot as plt  # inline in Jupyter; figures are kept in executed notebooks
import optitraj as ot"""

NB_002 = [
    "md:# Paper 002 — PUMA560 polynomial interpolation\n\nCubic, quintic, septic and mixed "
    "(5-7-5, 5-3-5) profiles through the path points of Table 2, exact peaks (Table 3), and the "
    "Cartesian quintic-vs-septic comparison (Table 5). Paper numbers are printed beside ours; "
    "see docs/reproduction/002.md for why they differ.",
    SETUP,
    """spec = ot.load_spec("problems/puma560_polynomial_joint.yaml")
results = {r.name: r for r in ot.solve(spec)}
paper = {"cubic": (0.6525, 1.3037), "quintic": (0.8156, 1.2528), "septic": (0.9516, 1.6303)}
print(f"{'profile':10s} {'v paper':>8s} {'v exact':>9s} {'a paper':>8s} {'a exact':>9s} certified")
for name, r in results.items():
    pv, pa = paper.get(name, (float('nan'), float('nan')))
    pk = r.verification.peaks
    print(f"{name:10s} {pv:8.4f} {pk['velocity'][0]:9.6f} {pa:8.4f} {pk['acceleration'][0]:9.6f} {r.certified}")
    assert r.certified""",
    """fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
t = np.linspace(0, 10, 2001)
for name, r in results.items():
    for k, ax in enumerate(axes):
        ax.plot(t, r.trajectory.sample(t, k)[:, 0], label=name)
for ax, lab in zip(axes, ["angle [rad]", "velocity [rad/s]", "acceleration [rad/s²]"]):
    ax.set_ylabel(lab); ax.grid(alpha=0.3)
axes[0].legend(); axes[-1].set_xlabel("time [s]")
fig.suptitle("Figures 3-5, 14-15: joint-space interpolation"); fig.tight_layout()""",
    "md:## Table 5 — Cartesian space (our poses E and F; the paper does not give its own)",
    """cart = {r.name: r for r in ot.solve("problems/puma560_polynomial_cartesian.yaml")}
paper5 = {"quintic": (0.2130, 0.0656), "septic": (0.2485, 0.0853)}
for name, r in cart.items():
    m = r.metrics
    print(f"{name:8s} mean max|v| paper {paper5[name][0]:.4f} ours {m['mean_peak_velocity']:.4f}   "
          f"mean max|a| paper {paper5[name][1]:.4f} ours {m['mean_peak_acceleration']:.4f}   "
          f"certified ({r.verification.method} @ {r.verification.resolution:.3g} s): {r.certified}")
q, s = cart["quintic"].metrics, cart["septic"].metrics
print(f"quintic lower than septic by {100*(1-q['mean_peak_velocity']/s['mean_peak_velocity']):.1f} % (v), "
      f"{100*(1-q['mean_peak_acceleration']/s['mean_peak_acceleration']):.1f} % (a); paper: 14 % / 23 %")
assert q["mean_peak_velocity"] < s["mean_peak_velocity"]""",
]


NB_000 = [
    "md:# Paper 000 — power cable robot: minimum motion time, no overshoot, global state constraints\n\n"
    "Odd-degree boundary polynomials in normalized time `u = t/tm` (paper eq. 2–11), the no-overshoot "
    "window of the motion time (eq. 18–20), minimum time under velocity/acceleration limits, the "
    "endpoint-shift property (fig. 6–7), an overshoot sweep (fig. 8 style), the dual manipulator "
    "(§4, Table 1 style) and the Ruckig / TOPP-RA baselines. Everything is computed below from "
    "`problems/power_cable_min_time.yaml`; the paper's printed numbers are quoted from its text. "
    "See docs/reproduction/000.md for the derivations behind every difference.",
    SETUP,
    """import time
spec = ot.load_spec("problems/power_cable_min_time.yaml")
t_start = time.perf_counter()
results = {r.name: r for r in ot.solve(spec)}
print(f"{len(results)} cases solved in {time.perf_counter() - t_start:.1f} s")
for name, r in results.items():
    print(f"  {name:32s} {r.method:22s} {r.status.value:9s} certified={r.certified} "
          f"({r.verification.method if r.verification else '-'}) duration={r.duration_s or float('nan'):.6g} s")
    if r.kind != "mixing_control":   # §5 is another module's case: reported below, not asserted here
        assert r.certified, name""",
    "md:## §6.1 joint (`paper_case`): no-overshoot window and minimum time\n\n"
    "x0 = 1 rad, v0 = 0.5 rad/s, a0 = 0.52 rad/s² → xf = 6.4 rad, vf = 2.3 rad/s, af = 1.22 rad/s². "
    "The paper prints the optimal motion-time interval `0 < t < 0.51355` s (from its eq. 20) and "
    "gives no velocity/acceleration limits; ours (v_max = 3 rad/s, a_max = 4 rad/s²) are documented "
    "in the spec.",
    """pc, pf = results["paper_case"], results["paper_case_fast"]
m = pc.metrics
lo_paper, hi_paper = 0.0, spec.case("paper_case").paper["no_overshoot_window_hi"]
lo, hi = m["no_overshoot_window_s"]
print(f"{'quantity':38s} {'paper':>14s} {'ours':>22s}")
print(f"{'no-overshoot window [s]':38s} {f'(0, {hi_paper})':>14s} {f'(0, {hi:.9f}]':>22s}")
print(f"{'min time, IPOPT [s]':38s} {'-':>14s} {pc.duration_s:22.10f}")
print(f"{'min time, fast path (no NLP) [s]':38s} {'-':>14s} {pf.duration_s:22.10f}")
print(f"{'feasible window with our limits [s]':38s} {'-':>14s} {str(np.round(m['feasible_window_s'][0], 9)):>22s}")
b = m["binding"]
ratio_v = pc.verification.peaks["velocity"][0] / pc.limits.velocity[0]
print(f"binding: {b['constraint']} of {b['joint']} at u = {b['u']:.4f}; peak |v| / v_max = {ratio_v:.12f}")
assert abs(pc.duration_s - pf.duration_s) < 1e-6          # two independent methods agree
assert abs(ratio_v - 1.0) < 1e-9                          # the velocity limit is touched
assert pc.metrics["overshoot_percent"][0] == 0.0 and pc.metrics["monotone"][0]
assert hi > hi_paper                                      # the printed window is far too small""",
    "md:**Independent check of the window** by dense brute force on the plain quintic "
    "(`ot.boundary_polynomial`): monotone just inside our upper end, not just outside it. And the "
    "paper's eq. (19)–(20) condition `Φ'(0)·Φ'(1) ≥ 0` with `Φ'(0) = v0·tm/P`, `Φ'(1) = vf·tm/P` "
    "(`P = xf − x0`) is the product of the END velocities: positive for every `tm` here, so it "
    "cannot give an upper bound at all (and it is not sufficient for monotonicity).",
    """case = spec.case("paper_case")
start, end = np.array(case.start), np.array(case.end)
def monotone(tm, n=200_001):
    tr = ot.boundary_polynomial(start, end, tm)
    v = tr.sample(np.linspace(0, tm, n), 1)[:, 0]
    return bool(np.all(v >= 0))
inside, outside = monotone(hi * (1 - 1e-4)), monotone(hi * (1 + 1e-4))
print(f"monotone at {hi*(1-1e-4):.6f} s: {inside};  at {hi*(1+1e-4):.6f} s: {outside}")
assert inside and not outside
P = end[0, 0] - start[0, 0]
for tm in (0.1, 0.51355, 1.0, 9.4, 20.0):
    print(f"tm = {tm:7.4f} s: eq.(20) product Phi'(0)*Phi'(1) = {(start[0,1]*tm/P)*(end[0,1]*tm/P):.4g} (> 0)")""",
    "md:## Fig. 8a — the plain quintic at tm = 1 s\n\n"
    "The paper: at tm = 1 s (fig. 8a) the joint has \"already reached the endpoint position\" 6.4 rad "
    "at normalization time 0.64 and reaches it again at 0.96 (overshoot); tm = 0.5 s, inside its "
    "printed interval, is its improved motion (fig. 8b). With the correct quintic, "
    "tm = 1 s is inside our window (0, 9.4038] s, so the motion is monotone; the overshoot the paper "
    "describes appears only for tm beyond the window (tm = 20 s shown for contrast).",
    """r1 = results["paper_fig8a_tm_1s"]
x064 = r1.trajectory.sample(np.array([0.64 * 1.0]), 0)[0, 0]
print(f"tm = 1 s: x(u=0.64) = {x064:.3f} rad (paper: 6.4), overshoot = {r1.metrics['overshoot_percent'][0]:.3g} %, "
      f"monotone = {r1.metrics['monotone'][0]}, in window = {r1.metrics['tm_in_no_overshoot_window']}")
assert r1.metrics["monotone"][0] and r1.metrics["overshoot_percent"][0] == 0.0
u = np.linspace(0, 1, 801)
fig, ax = plt.subplots(figsize=(8, 4))
for tm in (0.5, 1.0, 5.0, 20.0):
    tr = ot.boundary_polynomial(start, end, tm)
    ax.plot(u, tr.sample(u * tm, 0)[:, 0], label=f"tm = {tm:g} s")
ax.axhline(end[0, 0], color="k", lw=0.7, ls="--"); ax.axvline(0.64, color="0.6", lw=0.7, ls=":")
ax.set_xlabel("normalized time u = t/tm"); ax.set_ylabel("θ [rad]"); ax.grid(alpha=0.3); ax.legend()
ax.set_title("Fig. 8 style: §6.1 joint, plain quintic for several tm (dashed: target 6.4 rad)")
fig.tight_layout()""",
    "md:## Fig. 6–7 — endpoint shift\n\nThe same motion (tm = 5 s) on [0, 5] s and on [1.5, 6.5] s is "
    "identical in normalized time.",
    """rs = results["endpoint_shift"]
tr0 = rs.trajectory
tr1 = tr0.shifted(tr0.t0 + rs.metrics["shift_t0_s"])
u = np.linspace(0, 1, 501)
diff = max(np.max(np.abs(tr0.sample(tr0.t0 + u * 5, k) - tr1.sample(tr1.t0 + u * 5, k))) for k in range(3))
print(f"planner's max difference {rs.metrics['shift_max_abs_difference']:.2e}; recomputed here {diff:.2e}")
assert rs.metrics["shift_max_abs_difference"] < 1e-9 and diff < 1e-9
fig, axes = plt.subplots(3, 2, figsize=(10, 6.5), sharex="col")
for k, lab in enumerate(["θ [rad]", "θ' [rad/s]", "θ'' [rad/s²]"]):
    for tr, name in ((tr0, "[0, 5] s"), (tr1, "[1.5, 6.5] s")):
        t = np.linspace(tr.t0, tr.tf, 501)
        axes[k, 0].plot(t, tr.sample(t, k)[:, 0], label=name)
        axes[k, 1].plot(u, tr.sample(tr.t0 + u * 5, k)[:, 0], ls="-" if tr is tr0 else "--", label=name)
    axes[k, 0].set_ylabel(lab)
for ax in axes.ravel(): ax.grid(alpha=0.3)
axes[0, 0].legend(); axes[-1, 0].set_xlabel("t [s]"); axes[-1, 1].set_xlabel("u = (t − t0)/tm")
fig.suptitle("Fig. 6–7 style: endpoint shift (right: the two curves coincide)"); fig.tight_layout()""",
    "md:## Overshoot vs motion time (fig. 8 style sweep)\n\nEach point is an exact (root-based) "
    "overshoot of the plain quintic; the exact no-overshoot window is shaded. Note what the window "
    "means: the motion is **monotone** (never moves back) for tm ≤ 9.4038 s. Just beyond it the "
    "velocity reverses mid-motion, but since vf = 2.3 rad/s > 0 the position first stays between "
    "x0 and xf: the position only passes 6.4 rad for larger tm (first sweep point printed below).",
    """sw = results["overshoot_sweep"].metrics
tm_s, ov = np.array(sw["sweep_tm_s"]), np.array(sw["sweep_overshoot_percent"])
mono = np.array(sw["sweep_monotone"], dtype=bool)
hi_sw = sw["no_overshoot_window_s"][1]
tm_over = tm_s[ov > 0].min()
print(f"sweep: {tm_s.size} values of tm in [{tm_s[0]:g}, {tm_s[-1]:g}] s; window agreement {sw['sweep_window_agreement']}")
print(f"monotone exactly for the sweep points with tm <= {hi_sw:.4f} s: {np.array_equal(mono, tm_s <= hi_sw)}")
print(f"first sweep point with position beyond xf: tm = {tm_over:.3f} s ({ov[tm_s == tm_over][0]:.3g} %)")
print(f"overshoot at tm = {sw['shown_tm_s']} s: {sw['overshoot_percent'][0]:.1f} %; max over sweep {ov.max():.0f} %")
assert sw["sweep_window_agreement"] == 1.0 and np.array_equal(mono, tm_s <= hi_sw)
assert np.all(ov[tm_s <= hi_sw] == 0) and np.all(ov[tm_s >= tm_over] > 0) and tm_over > hi_sw
fig, ax = plt.subplots(figsize=(8, 4))
ax.loglog(tm_s[ov > 0], ov[ov > 0], ".-", ms=3, label="position overshoot beyond xf")
ax.axvspan(tm_s[0], hi_sw, color="C2", alpha=0.2, label=f"monotone (no overshoot): tm ≤ {hi_sw:.4f} s")
ax.axvspan(hi_sw, tm_over, color="C1", alpha=0.15, label="velocity reverses, position within [x0, xf]")
ax.axvline(hi_paper, color="C3", ls="--", label=f"paper's bound {hi_paper} s")
ax.set_xlabel("tm [s]"); ax.set_ylabel("overshoot [%]"); ax.grid(alpha=0.3, which="both"); ax.legend(fontsize=8)
ax.set_title("§6.1 joint: overshoot of the plain quintic vs motion time"); fig.tight_layout()""",
    "md:## Dual manipulator (§4, eq. 14) — Table 1 style\n\n"
    "The paper (Table 1 text): the plain fifth-order interpolation overshoots by **32 % and 35 %**, the "
    "improved algorithm by none, and the motion time drops by **16 s** (manipulator 1) and **26 s** "
    "(manipulator 2). The paper gives neither the postures nor the velocity/acceleration limits; ours "
    "are documented in the spec (strokes in mm, converted to m by the planner), so only the pattern is "
    "comparable. The plain quintic uses an arbitrary tm = 60 s, so the \"time saved\" below is as "
    "arbitrary as the paper's.",
    """dm, dq = results["dual_manipulator"], results["dual_manipulator_plain_quintic"]
names = list(dm.trajectory.joint_names)
paper_ov = {1: 32, 2: 35}; paper_saved = {1: 16, 2: 26}
print(f"{'':14s} {'window hi [s]':>13s} {'min time [s]':>12s} {'binding':>12s} {'ov. opt [%]':>11s} "
      f"{'ov. quintic 60 s [%]':>20s} {'paper ov. [%]':>13s} {'saved vs 60 s':>13s} {'paper saved':>11s}")
for g, grp in enumerate(dm.metrics["groups"], start=1):
    idx = [names.index(j) for j in grp["joints"]]
    ovq = {names[i]: round(dq.metrics["overshoot_percent"][i], 1) for i in idx}
    ovo = max(dm.metrics["overshoot_percent"][i] for i in idx)
    print(f"manipulator {g:d}  {grp['no_overshoot_window_s'][1]:13.4f} {grp['tm_s']:12.4f} "
          f"{grp['binding']['joint'] + ' ' + grp['binding']['constraint'][:3]:>12s} {ovo:11.1f} "
          f"{max(ovq.values()):20.1f} {paper_ov[g]:13d} {dq.duration_s - grp['tm_s']:13.1f} {paper_saved[g]:11d}")
    print(f"{'':14s} plain-quintic overshoot per joint: {ovq}")
    assert ovo == 0.0
    # independent closed form: with a0 = 0 and the end at rest, y'''(1) = 60 D - 24 v0 tm, so the
    # quintic stays monotone near u = 1 only while tm < 2.5 D / v0 (per joint; min over the group)
    st, en = np.array(spec.case("dual_manipulator").start)[idx], np.array(spec.case("dual_manipulator").end)[idx]
    scale = np.array([1.0 if u_ == "rad" else 1e-3 for u_ in np.array(spec.case("dual_manipulator").units)[idx]])
    D, v0 = (en[:, 0] - st[:, 0]) * scale, st[:, 1] * scale
    bound = np.min(2.5 * D / v0)
    print(f"{'':14s} closed-form window end min_j 2.5 D_j / v0_j = {bound:.9f} s")
    assert abs(bound - grp["no_overshoot_window_s"][1]) < 1e-6 * bound
    r_v = max(dm.verification.peaks["velocity"][i] / dm.limits.velocity[i] for i in idx)
    assert abs(r_v - 1.0) < 1e-9""",
    "md:Note: docs/reproduction/000.md lists the windows as (0, 35.7315] and (0, 40.7317] s; the "
    "planner and the closed form above both give 35.73009 and 40.73009 s (= 2.5·D/v0 of the rotary "
    "joints), so the doc's 4th decimal is stale.",
    """fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for k, (ax, lab) in enumerate(zip(axes, ["θ1 [rad]", "θ2 [rad]"])):
    i = names.index(f"theta{k + 1}")
    for r, ls in ((dm, "-"), (dq, "--")):
        t = np.linspace(0, r.duration_s, 801)
        ax.plot(t, r.trajectory.sample(t, 0)[:, i], ls, label=f"{r.name} ({r.duration_s:.2f} s)")
    ax.axhline(np.array(spec.case("dual_manipulator").end)[i, 0], color="k", lw=0.7, ls=":")
    ax.set_ylabel(lab); ax.grid(alpha=0.3); ax.legend(fontsize=8)
axes[-1].set_xlabel("t [s]"); fig.suptitle("Dual manipulator: optimized vs plain quintic (dotted: target)")
fig.tight_layout()""",
    "md:## Baselines (measured by optitraj): Ruckig and TOPP-RA\n\n"
    "Ruckig gets the polynomial's own peak jerk as its jerk limit; TOPP-RA follows the polynomial's "
    "path. Both are certified with the same exact checker (TOPP-RA enforces limits at its grid points "
    "only and cannot impose boundary accelerations, hence \"not certified\").",
    """print(f"{'case':17s} {'planner':10s} {'duration [s]':>12s} {'vs poly':>8s} {'certified':>9s} {'worst ratio':>11s} {'max ov. [%]':>11s}")
for r in (results["paper_case"], results["dual_manipulator"]):
    print(f"{r.name:17s} {'ours':10s} {r.duration_s:12.4f} {1.0:8.3f} {str(r.certified):>9s} "
          f"{r.verification.worst_ratio:11.4f} {max(r.metrics['overshoot_percent']):11.2g}")
    for bname, bl in r.metrics["baselines"].items():
        print(f"{'':17s} {bname:10s} {bl['duration_s']:12.4f} {bl['duration_vs_polynomial']:8.3f} "
              f"{str(bl['certified']):>9s} {bl['worst_ratio']:11.4f} {max(bl['overshoot_percent']):11.2g}")
        print(f"{'':28s}{bl['message']}")
assert results["paper_case"].metrics["baselines"]["ruckig"]["certified"]""",
    "md:## Mixing control (§5)\n\nShown only if the spec has a `mixing_control` case (§5 belongs to "
    "the control-simulation module; docs/reproduction/000.md defers it). The paper's §5 derives the "
    "PV / PA / PVA laws; no number of it is quoted here. Below, each law's maximum tracking error (in "
    "the joint units) and whether the tracked motion stays within the limits, per scenario, as the "
    "planner reports them (not asserted: that module's own tests cover it).",
    """mix = [r for r in results.values() if r.kind == "mixing_control"]
if not mix:
    print("no mixing_control case in problems/power_cable_min_time.yaml: skipped")
for r in mix:
    print(f"{r.name}: {r.status.value}, reference certified={r.certified}, reference tm = {r.duration_s or float('nan'):.4f} s")
    for law, res in (r.metrics.get("mixing") or {}).items():
        if not isinstance(res, dict):
            continue
        for scen, d in res.items():
            if isinstance(d, dict) and "max_abs_error" in d:
                print(f"  {law:4s} {scen:14s} max|e| = {np.array2string(np.array(d['max_abs_error']), precision=3):34s} "
                      f"within limits: {d.get('within_limits')}, after the transient: {d.get('within_limits_after_transient')}")"""
]

NB_001 = [
    "md:# Paper 001 — 6-RSS parallel robot: B-spline door path, jerk and deformation indices\n\n"
    "Operating-space 5th/7th-degree B-splines through the door-type key poses (Tables 3–4), joint "
    "motion by IK, and the time allocation (T1, T2, T2, T1) optimized by IPOPT for minimum jerk, "
    "minimum deformation (κ_def) and the comprehensive index (eq. 31), Tables 5–8 layout with the "
    "paper's values beside ours, plus the TOPP-RA baseline. The robot (geometry, masses, limits) is "
    "our documented guess — the paper gives none — so only trends are comparable "
    "(docs/reproduction/001.md).\n\n"
    "**Subset solved here** (the full spec takes ~45 s): `k5/k7/k3_no_opt`, `k5/k7_min_jerk`, "
    "`k5/k7_min_deformation`, `k5/k7_comprehensive`, `k5_xi_sweep` (all ten ξ of Table 8), a "
    "three-ξ copy of `k7_xi_sweep` (ξ = 1e5, 5e5, 1e6; ξ = 5e5 is the paper's choice for k7) and "
    "`k5_toppra`. Not run here: `k5_min_jerk_free`, the joint-space and no-rotation cases (see the doc).",
    SETUP,
    """import time, tempfile
spec = ot.load_spec("problems/parallel_robot_door.yaml")
names = ["k5_no_opt", "k7_no_opt", "k3_no_opt", "k5_min_jerk", "k7_min_jerk", "k5_min_deformation",
         "k7_min_deformation", "k5_comprehensive", "k7_comprehensive", "k5_xi_sweep", "k5_toppra"]
cases = [spec.case(n) for n in names]
c7 = spec.case("k7_xi_sweep")   # validated copy with three of its ten weights
cases.append(type(c7).model_validate({**c7.model_dump(), "name": "k7_xi_sweep_3",
                                      "xi_def": [1.0e5, 5.0e5, 1.0e6]}))
R, T = {}, {}
for c in cases:
    t0 = time.perf_counter(); R[c.name] = ot.solve(c); T[c.name] = time.perf_counter() - t0
for n, r in R.items():
    v = r.verification
    print(f"{n:20s} {r.status.value:9s} certified={r.certified} ({v.method}"
          f"{'' if v.resolution is None else f' @ {v.resolution*1e3:.2f} ms'}) {T[n]:5.1f} s")
    assert r.certified, n
print(f"total {sum(T.values()):.1f} s")""",
    "md:## Tables 5–7: ours beside the paper (units °/s, °/s², °/s³, N m; paper in brackets)\n\n"
    "κ_jerk is in degree units (the paper's), κ_def = min(κ1, κ2), κ_Δz = height of the path's "
    "highest point above p3.",
    """def fmt(x, p, spec_="{:.3g}"):
    s = spec_.format(x)
    return s if p is None else f"{s} ({spec_.format(p)})"
rows = ["k5_no_opt", "k7_no_opt", "k3_no_opt", "k5_min_jerk", "k7_min_jerk", "k5_min_deformation",
        "k7_min_deformation", "k5_comprehensive", "k7_comprehensive"]
hdr = ("case", "T1 / T2 [s]", "max|v|", "max|a|", "max|j|", "max|τ|", "κ_jerk", "κ_def", "κ_Δz mm")
print(f"{hdr[0]:19s} {hdr[1]:32s} {hdr[2]:20s} {hdr[3]:20s} {hdr[4]:20s} {hdr[5]:14s} {hdr[6]:>9s} {hdr[7]:>6s} {hdr[8]:>12s}")
for n in rows:
    m, p = R[n].metrics, (R[n].artifacts.get("paper") or {})
    t12 = f"{m['T1_s']:.4f} / {m['T2_s']:.4f}"
    if "T1_s" in p: t12 += f" ({p['T1_s']} / {p['T2_s']})"
    dz = 0.0 if abs(m["kappa_dz_mm"]) < 1e-9 else m["kappa_dz_mm"]   # round-off of a zero bulge
    print(f"{n:19s} {t12:32s} {fmt(m['max_v_deg_s'], p.get('max_v_deg_s')):20s} "
          f"{fmt(m['max_a_deg_s2'], p.get('max_a_deg_s2')):20s} {fmt(m['max_j_deg_s3'], p.get('max_j_deg_s3')):20s} "
          f"{fmt(m['max_tau_Nm'], p.get('max_tau_Nm'), '{:.1f}'):14s} {m['kappa_jerk']:9.3g} {m['kappa_def']:6.3f} "
          f"{fmt(dz, p.get('kappa_dz_mm'), '{:.2f}'):>12s}")
for n in rows[3:]:
    for run in R[n].metrics["ipopt"]:
        assert run["status"] == "Solve_Succeeded", (n, run)
# the min-jerk optimum does not have more jerk than the no-opt allocation it started from
for k in ("k5", "k7"):
    assert R[f"{k}_min_jerk"].metrics["kappa_jerk"] <= R[f"{k}_no_opt"].metrics["kappa_jerk"]""",
    "md:**Differences** (docs/reproduction/001.md): (1) magnitudes: our robot is a documented guess, "
    "its arms are heavier and its slave arms longer, so our v/a/j are 2–5× lower and our torques "
    "higher; (2) the paper's min-jerk allocation T1 = 0.028 s turns the platform by up to 35° in "
    "0.028 s; with the operating-space spline this swings the Euler angles far beyond the ±40° "
    "pose-angle bound (and k7 has no IK there), so our constrained optimum sits at T1 ≈ 0.07 s; "
    "(3) the printed ±30° bound is already violated by the paper's own no-opt septic spline "
    "(computed below), hence our ±40°; (4) eq. (29) is garbled, we use κ2 = ‖A‖_F/‖C‖_F, which "
    "makes κ_def ≈ 1 and nearly flat in T1, so the comprehensive optimum sits next to the min-jerk "
    "one; (5) κ_Δz = 0 at the min-jerk and comprehensive optima (p3 stays the highest point of the "
    "path); only the k5 min-deformation optimum bulges above p3 (table), far less than the paper's "
    "10–12 mm, which come with its T1 ≈ 0.03 s allocation.",
    """pr = R["k7_no_opt"].metrics["pose_angle_range_deg"]
print(f"k7 no-opt platform angle range: [{pr[0]:.2f}, {pr[1]:.2f}] deg (paper's bound ±30 deg)")
assert pr[0] < -30
ang = R["k5_min_deformation"].metrics["pose_angle_range_deg"]
print(f"k5 min-deformation angle range: [{ang[0]:.2f}, {ang[1]:.2f}] deg: the ±40 deg bound is active")
dd = {n: R[n].metrics["diag_dominance_margin"] for n in ("k5_no_opt", "k7_no_opt", "k3_no_opt")}
print("diagonal-dominance margin of (C_N)^-1 (eq. 22/30 would need > 0):", {k: round(v, 2) for k, v in dd.items()})""",
    "md:## Table 8: ξ_def sweep of the comprehensive index (paper values in brackets, quoted from "
    "its Table 8)",
    """paper8 = {  # xi/1e5: (k5 max j, k5 kappa_dz, k7 max j, k7 kappa_dz), paper Table 8
    1: (4.93e6, 10, 3.98e6, 10), 2: (4.35e6, 7.7, 3.96e6, 7.9), 3: (4.08e6, 6.7, 4.09e6, 5.9),
    4: (4.25e6, 5.0, 4.51e6, 4.2), 5: (4.57e6, 3.6, 5.13e6, 2.9), 6: (4.99e6, 2.4, 5.84e6, 1.8),
    7: (5.53e6, 1.6, 6.63e6, 1.0), 8: (6.15e6, 0.9, 7.47e6, 0.5), 9: (6.50e6, 0.6, 7.90e6, 0.3),
    10: (6.87e6, 0.4, 8.34e6, 0.1)}
s5 = {round(row["xi_def"] / 1e5): row for row in R["k5_xi_sweep"].metrics["xi_sweep"]}
s7 = {round(row["xi_def"] / 1e5): row for row in R["k7_xi_sweep_3"].metrics["xi_sweep"]}
print(f"{'ξ/1e5':>5s} | {'k5 T1 [s]':>9s} {'k5 max|j|':>20s} {'k5 κ_Δz':>12s} | {'k7 T1 [s]':>9s} {'k7 max|j|':>20s} {'k7 κ_Δz':>12s}")
for x, (pj5, pz5, pj7, pz7) in paper8.items():
    a = s5[x]
    line = f"{x:5d} | {a['T1_s']:9.5f} {a['max_j_deg_s3']:9.4g} ({pj5:9.3g}) {a['kappa_dz_mm']:5.2f} ({pz5:4.1f})"
    if x in s7:
        b = s7[x]
        line += f" | {b['T1_s']:9.5f} {b['max_j_deg_s3']:9.4g} ({pj7:9.3g}) {b['kappa_dz_mm']:5.2f} ({pz7:4.1f})"
    else:
        line += f" | {'not run':>9s} {'':9s} ({pj7:9.3g}) {'':5s} ({pz7:4.1f})"
    print(line)
t1 = [s5[x]["T1_s"] for x in sorted(s5)]
kd = [s5[x]["kappa_def"] for x in sorted(s5)]
print(f"k5: over the whole sweep T1 moves by {1e3*(max(t1)-min(t1)):.2f} ms and κ_def by {max(kd)-min(kd):.1e} "
      f"(κ_def ≈ {np.mean(kd):.4f}); κ_jerk ≈ {R['k5_xi_sweep'].metrics['kappa_jerk']:.3g}")""",
    "md:The paper's trend (κ_Δz falling, max |j| rising with ξ) is not reproduced: κ_def = κ2 ≈ 0.98 "
    "hardly changes with T1 (printed above), so even ξ = 1e6 moves the optimum by well under a "
    "millisecond, and κ_Δz is already 0 at the min-jerk end.",
    "md:## Reductions vs no optimization (max joint jerk / max torque)\n\n"
    "The paper: with its chosen ξ (6e5 for k5, 5e5 for k7) jerk −69.4 % / −72.3 % and torque "
    "−51.4 % / −38.9 % (conclusion 3); min-jerk alone −66.4 % / −77.3 % jerk and −36.4 % / −37.6 % "
    "torque (Table 5 text).",
    """red = [("k5 min_jerk", "k5_min_jerk", "k5_no_opt"), ("k7 min_jerk", "k7_min_jerk", "k7_no_opt"),
       ("k5 ξ = 6e5 (paper's)", "k5_xi_sweep", "k5_no_opt"), ("k7 ξ = 5e5 (paper's)", "k7_xi_sweep_3", "k7_no_opt")]
paper_red = {"k5_min_jerk": (-66.4, -36.4), "k7_min_jerk": (-77.3, -37.6), "k5_xi_sweep": (-69.4, -51.4),
             "k7_xi_sweep_3": (-72.3, -38.9)}
print(f"{'':22s} {'ξ reported':>10s} {'jerk ours':>10s} {'jerk paper':>10s} {'torque ours':>11s} {'torque paper':>12s}")
for lab, n, ref in red:
    m, m0 = R[n].metrics, R[ref].metrics
    dj = 100 * (m["max_j_deg_s3"] / m0["max_j_deg_s3"] - 1)
    dt = 100 * (m["max_tau_Nm"] / m0["max_tau_Nm"] - 1)
    # the planner's own change metrics are relative to the same no-opt allocation
    assert abs(dj - m["max_j_change_pct"]) < 1e-6 and abs(dt - m["max_tau_change_pct"]) < 1e-6
    xi = next(c.xi_report for c in cases if c.name == n) if "sweep" in n else "-"
    print(f"{lab:22s} {xi if isinstance(xi, str) else f'{xi:.0e}':>10s} {dj:9.1f}% {paper_red[n][0]:9.1f}% {dt:10.1f}% {paper_red[n][1]:11.1f}%")""",
    "md:Our jerk reductions are an order of magnitude smaller and our torque goes *up*: the "
    "rotation-constrained optimum keeps T1 ≈ 0.07 s (difference 2 above), where the paper's "
    "optimum has T1 ≈ 0.03 s.",
    "md:## The door path (fig. 9/11 style) and the joint jerk\n\nPath pictures from the planner's "
    "own figure writers (`r.artifacts[\"writers\"]`, xz path with control and key points, platform "
    "angles), then the joint jerk of no-opt vs min-jerk from the returned trajectories.",
    """tmp = pathlib.Path(tempfile.mkdtemp())
show = ["k5_no_opt", "k5_min_jerk", "k5_min_deformation"]
fig, axes = plt.subplots(len(show), 1, figsize=(12, 4.3 * len(show)))
for ax, n in zip(axes, show):
    png = tmp / f"{n}_path.png"
    R[n].artifacts["writers"][png.name](png)
    ax.imshow(plt.imread(png)); ax.axis("off")
fig.tight_layout()""",
    """fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for ax, k in zip(axes, ("k5", "k7")):
    for n, ls in ((f"{k}_no_opt", "--"), (f"{k}_min_jerk", "-")):
        tr = R[n].trajectory
        ax.plot(tr.t, np.max(np.abs(np.rad2deg(tr.jerk)), axis=1), ls,
                label=f"{n}: max {R[n].metrics['max_j_deg_s3']:.3g} °/s³")
    ax.set_ylabel("max_i |j_i| [°/s³]"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
axes[-1].set_xlabel("t [s]"); fig.suptitle("Largest joint jerk over time (IK of the operating-space spline)")
fig.tight_layout()""",
    "md:## Baseline: TOPP-RA on the k5 no-opt path (same joint v/a limits)",
    """tp, bs = R["k5_toppra"], R["k5_min_jerk"]
print(f"TOPP-RA: {tp.duration_s:.4f} s (B-spline {bs.duration_s} s), max joint jerk {tp.metrics['max_j_deg_s3']:.3g} °/s³ "
      f"vs min-jerk B-spline {bs.metrics['max_j_deg_s3']:.3g} °/s³ (×{tp.metrics['max_j_deg_s3']/bs.metrics['max_j_deg_s3']:.0f})")
print(f"TOPP-RA raw worst ratio {tp.metrics['toppra_raw_worst_ratio']:.3f} -> limits scaled by "
      f"{tp.metrics['toppra_limit_backoff']:.3f} until the exact check passed ({tp.verification.method}, "
      f"worst ratio {tp.verification.worst_ratio:.4f})")
assert tp.verification.method == "exact" and tp.certified and tp.duration_s < bs.duration_s""",
]

NB_003 = [
    "md:# Paper 003 — SCARA lab: minimum-time quintic, multi-point motion, PID and computed torque\n\n"
    "The lab report's §1 (minimum-time synchronized quintic, stop / no-stop motion through three "
    "points) and §2 (PID and computed-torque tracking) from `problems/scara_lab.yaml`. The report "
    "prints formulas and qualitative claims but almost no numbers; its claims are quoted beside "
    "ours. The SCARA parameters and the bandwidth are our documented choices "
    "(docs/reproduction/003.md).",
    SETUP,
    """import time
spec = ot.load_spec("problems/scara_lab.yaml")
t_start = time.perf_counter()
R = {r.name: r for r in ot.solve(spec)}
print(f"{len(R)} cases in {time.perf_counter() - t_start:.1f} s")
for n, r in R.items():
    print(f"  {n:26s} {r.method:28s} {r.status.value:9s} certified={r.certified} duration={r.duration_s:.6g} s")
    assert r.certified, n""",
    "md:## §1.2 Minimum time of the synchronized quintic\n\n"
    "Derived for `r(u) = 10u³ − 15u⁴ + 6u⁵`: max|q̇| = (15/8)|D|/T, max|q̈| = (10/√3)|D|/T², so "
    "`t_f,j = max(15|D_j|/(8 k_v,j), sqrt(10|D_j|/(√3 k_a,j)))`. The report prints "
    "`t_f,j = MAX[3|D_j|/(2k_v,j), …]` — the **cubic** law's velocity factor 3/2.",
    """c = spec.case("p2p_min_time")
D = np.abs(np.subtract(c.q_end, c.q_start)); kv = np.array(c.limits.velocity); ka = np.array(c.limits.acceleration)
t_v, t_a = 15 * D / (8 * kv), np.sqrt(10 * D / (np.sqrt(3) * ka))
r = R["p2p_min_time"]
for j in range(2):
    print(f"joint {j+1}: D = {D[j]:g} deg, velocity-limited {t_v[j]:.4f} s, acceleration-limited {t_a[j]:.4f} s")
tf = float(np.max(np.maximum(t_v, t_a)))
print(f"t_f closed form here = {tf:.6f} s, planner = {r.duration_s:.6f} s "
      f"({r.metrics['limiting_joint']} {r.metrics['limiting_quantity']})")
ratios = {q: np.asarray(v) for q, v in r.verification.ratios.items()}
print("exact peak/limit ratios:", {q: np.round(v, 9).tolist() for q, v in ratios.items()})
assert abs(r.duration_s - tf) < 1e-12
assert abs(ratios["velocity"][0] - 1.0) < 1e-9 and np.all(ratios["acceleration"] < 1)
# the report's (cubic) time applied to the quintic
t_cubic = float(np.max(3 * D / (2 * kv)))
q = ot.boundary_polynomial(np.c_[np.deg2rad(c.q_start), np.zeros((2, 2))], np.c_[np.deg2rad(c.q_end), np.zeros((2, 2))], t_cubic)
pk = ot.exact_peaks(q)
print(f"report's formula: t_f = {t_cubic:.4f} s -> quintic peak |v1| / k_v1 = "
      f"{pk['velocity'][0] / np.deg2rad(kv[0]):.4f} (limit violated by the 15/8 ÷ 3/2 = 1.25 factor)")
assert abs(pk["velocity"][0] / np.deg2rad(kv[0]) - 1.25) < 1e-9""",
    "md:## §1.4 Three points: stop at q2 vs no stop (degree 6, IPOPT over T and t1)\n\n"
    "The report: \"the minimum travel time is decreased although we get a strange behavior for the "
    "acceleration in q3 and in this case kv and ka are never reached\" (no numbers printed).",
    """st, ns = R["multipoint_stop"], R["multipoint_no_stop"]
m = ns.metrics
print(f"stop at q2:  legs {np.round(st.metrics['leg_times_s'], 4).tolist()} s = {st.duration_s:.4f} s, "
      f"binding {st.metrics['leg_limiting']}")
print(f"no stop:     T = {ns.duration_s:.4f} s, t1 = {m['t1_s']:.4f} s, saves {m['time_saved_vs_stop_s']:.4f} s "
      f"({100*m['time_saved_vs_stop_s']/st.duration_s:.2f} %), active: {m['active_limits']}")
print(f"peak/limit ratios (no stop): velocity {np.round(m['peak_velocity_ratio'], 4).tolist()}, "
      f"acceleration {np.round(m['peak_acceleration_ratio'], 4).tolist()}  (report: never reached)")
pts = np.array(spec.case("multipoint_no_stop").points)
bound = float(np.max(15 * np.abs(pts[-1] - pts[0]) / (8 * np.array(spec.case("multipoint_no_stop").limits.velocity))))
print(f"analytic lower bound for any t1 (mid-motion velocity of every degree-6 rest-to-rest law): {bound:.6f} s")
assert ns.duration_s < st.duration_s and abs(ns.duration_s - bound) < 1e-6
assert abs(m["peak_velocity_ratio"][0] - 1.0) < 1e-9""",
    "md:**The report's degree-6 system.** With `e = f = 0` it solves for `A, B, C, D` in "
    "`q = A t⁶ + B t⁵ + C t⁴ + D t³ + q1`; its eq1 (zero acceleration at t_f) reads "
    "`30A t_f⁴ + 20B t_f³ + 12C t_f² = 0`, missing `+ 6D t_f`. Below: the printed system reproduces the "
    "report's printed `c = −15(q1 − q3)/t_f⁴` and ends with a nonzero acceleration (the \"strange "
    "behavior\"); the corrected system ends at rest and is exactly our IPOPT solution.",
    """Tf, t1 = ns.duration_s, m["t1_s"]
qs = np.deg2rad(pts)                      # (3 points, 2 joints)
def degree6(q1, q2, q3, printed):
    M = np.array([[30*Tf**4, 20*Tf**3, 12*Tf**2, 0.0 if printed else 6*Tf],
                  [6*Tf**5, 5*Tf**4, 4*Tf**3, 3*Tf**2],
                  [Tf**6, Tf**5, Tf**4, Tf**3],
                  [t1**6, t1**5, t1**4, t1**3]])
    return np.linalg.solve(M, [0.0, 0.0, q3 - q1, q2 - q1])
t = np.linspace(0, Tf, 1001)
ours = ns.trajectory.sample(t, 0)
for j in range(2):
    for printed in (True, False):
        A, B, C, Dc = degree6(*qs[:, j], printed)
        acc_end = 30*A*Tf**4 + 20*B*Tf**3 + 12*C*Tf**2 + 6*Dc*Tf
        tag = "printed  " if printed else "corrected"
        extra = ""
        if printed:
            extra = f", C vs printed -15(q1-q3)/tf^4: {C:.6g} vs {-15*(qs[0, j]-qs[2, j])/Tf**4:.6g}"
            assert abs(C + 15*(qs[0, j]-qs[2, j])/Tf**4) < 1e-9 * abs(C)
        else:
            qq = A*t**6 + B*t**5 + C*t**4 + Dc*t**3 + qs[0, j]
            dev = np.max(np.abs(qq - ours[:, j]))
            extra = f", max |q - q_IPOPT| = {dev:.2e} rad"
            assert dev < 1e-6 and abs(acc_end) < 1e-9
        print(f"joint {j+1} {tag}: acceleration at t_f = {acc_end:+.4f} rad/s²{extra}")""",
    """fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
for r, ls in ((st, "--"), (ns, "-")):
    tt = np.linspace(0, r.duration_s, 1200)
    for k, ax in enumerate(axes):
        y = np.rad2deg(r.trajectory.sample(tt, k))
        for j in range(2):
            ax.plot(tt, y[:, j], ls, color=f"C{j}", label=f"{r.name} q{j+1}" if k == 0 else None)
lim = spec.case("multipoint_no_stop").limits
for j in range(2):
    axes[1].axhline(-lim.velocity[j], color=f"C{j}", lw=0.6, ls=":")
    axes[2].axhline(lim.acceleration[j], color=f"C{j}", lw=0.6, ls=":")
    axes[2].axhline(-lim.acceleration[j], color=f"C{j}", lw=0.6, ls=":")
for ax, lab in zip(axes, ["q [deg]", "q' [deg/s]", "q'' [deg/s²]"]):
    ax.set_ylabel(lab); ax.grid(alpha=0.3)
axes[0].legend(fontsize=8); axes[-1].set_xlabel("t [s]")
fig.suptitle("Fig. 4–5 style: stop at q2 (dashed) vs no stop, degree 6 (solid); dotted: limits"); fig.tight_layout()""",
    "md:## §2 PID vs computed torque tracking the 3.525-s quintic\n\n"
    "The report: both errors are \"always much lower than the required 0.01\", and \"all PID errors "
    "are much higher than the ones of the computed torque (roughly 10^4 times higher)\". Ours: "
    "continuous controllers on the exact model (the report's setting), a 1-kHz zero-order hold, and "
    "a plant mismatch (+2 kg payload, link-2 mass ×1.2, friction ×1.5).",
    """sci = lambda x: "[" + ", ".join(f"{v:.2e}" for v in np.ravel(x)) + "]"
print(f"{'setting':12s} {'PID max|e| [rad]':>22s} {'CT max|e| [rad]':>22s} {'PID/CT':>20s} {'max|τ| PID':>14s} {'max|τ| CT':>14s}")
ratio = {}
for setting, (p, ct) in {"continuous": ("pid", "computed_torque"), "ZOH 1 kHz": ("pid_zoh", "computed_torque_zoh"),
                         "mismatch": ("pid_mismatch", "computed_torque_mismatch")}.items():
    ep, ec = np.array(R[p].metrics["max_abs_error_rad"]), np.array(R[ct].metrics["max_abs_error_rad"])
    ratio[setting] = ep / ec
    print(f"{setting:12s} {sci(ep):>22s} {sci(ec):>22s} {sci(ep / ec):>20s} "
          f"{str(np.round(R[p].metrics['max_abs_torque_Nm'], 2).tolist()):>14s} "
          f"{str(np.round(R[ct].metrics['max_abs_torque_Nm'], 2).tolist()):>14s}")
    assert R[p].metrics["meets_error_limit"] and R[ct].metrics["meets_error_limit"]
print("PID gains (report's rule, a = max_q M_jj):", {k: np.round(R['pid'].metrics[k], 2).tolist() for k in ('gains_Kp', 'gains_Kv', 'gains_Ki')})
print("PID closed-loop poles per joint:", [complex(*p_) for p_ in R["pid"].metrics["closed_loop_poles"][0]])
print("tracked velocity / limit (PID, continuous):", np.round(R["pid"].metrics["tracked_velocity_ratio"], 4).tolist())
assert np.all(ratio["mismatch"] < 1)       # with model error, computed torque is the worse one here
assert np.max(R["computed_torque"].metrics["max_abs_error_rad"]) < 1e-9""",
    "md:**The 10⁴ claim.** With an exact model and a continuous controller the computed-torque error "
    "equation `ë + K_v ė + K_p e = 0` starts at `e(0) = ė(0) = 0`, so its true error is identically "
    "zero: what a simulation shows is integration error (here ~1e-12 rad, so the ratio is ~1e9, set "
    "by the ODE tolerance). A 1-kHz ZOH gives ~10², and with a 20 % / 2-kg model mismatch computed "
    "torque (stiffness `M ω²`, no integral action) is ~4× *worse* than PID. The tracked motion with "
    "PID exceeds joint 1's velocity limit by ~0.14 % (the reference touches it exactly); the "
    "certificate above is for the reference trajectory.",
    """fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for n, ls in (("pid", "-"), ("computed_torque", (0, (1, 3))), ("computed_torque_zoh", "--"), ("pid_mismatch", "-."), ("computed_torque_mismatch", ":")):
    sim = R[n].artifacts["simulation"]
    e = sim.q_ref - sim.q
    for j, ax in enumerate(axes):
        ax.semilogy(sim.t, np.abs(e[:, j]) + 1e-16, ls=ls, label=n)
for j, ax in enumerate(axes):
    ax.axhline(0.01, color="k", lw=0.7); ax.set_ylabel(f"|e_{j+1}| [rad]"); ax.grid(alpha=0.3, which="both")
axes[0].legend(fontsize=8, ncol=2); axes[-1].set_xlabel("t [s]")
fig.suptitle("Fig. 7/9 style: tracking errors (black: the lab's 0.01 rad)"); fig.tight_layout()""",
]

NB_004 = [
    "md:# Paper 004 — lightweight manipulator: minimum-bending Bezier replanning and active compliance\n\n"
    "Replanning A → B → C → D (poses of Table 2, velocities of Table 3) with cubic Bezier curves whose "
    "handle length k minimizes the bending energy J (eq. 2–5), spherical Bezier orientation (eq. 6–8), "
    "the fig. 9–12 plots, and the two active-compliance experiments of §5.2, from "
    "`problems/lightweight_arm_bezier.yaml`. k_min, the Cartesian/angular limits and α are our "
    "documented choices (docs/reproduction/004.md).",
    SETUP,
    """import time
from scipy.integrate import quad
spec = ot.load_spec("problems/lightweight_arm_bezier.yaml")
t_start = time.perf_counter()
R = {r.name: r for r in ot.solve(spec)}
print(f"{len(R)} cases in {time.perf_counter() - t_start:.1f} s")
for n, r in R.items():
    print(f"  {n:20s} {r.method:20s} {r.status.value:9s} certified={r.certified} ({r.verification.method}) "
          f"duration={r.duration_s:.4f} s")
    assert r.certified, n""",
    "md:## k per segment (eq. 3) and the clamp (eq. 5)\n\n"
    "Derived: `J(k) = 12|D|² − 36k D·(V0+V1) + 36k²(|V0|² + V0·V1 + |V1|²)`, minimized at "
    "`k = D·(V0+V1) / (2(|V0|² + V0·V1 + |V1|²))` — the paper's eq. (3). Below, k from the waypoints "
    "of the spec (computed here), J by numerical quadrature of `∫|C''(μ)|²dμ` on the returned curve, "
    "beside the planner's values; the QP (CVXPY + Clarabel) must give the same k.",
    """c = spec.case("replan_ABCD")
wp = c.waypoints
r, rq, r2 = R["replan_ABCD"], R["replan_ABCD_qp"], R["replan_ABCD_two_k"]
print(f"{'segment':8s} {'k eq.(3) here':>13s} {'k used':>8s} {'clamped':>8s} {'k QP':>8s} {'J':>9s} {'J quad':>9s} "
      f"{'J two-k':>9s} {'two-k (kA, kB)':>16s}")
for i, seg in enumerate(r.artifacts["segments"]):
    a, b = wp[i], wp[i + 1]
    D = np.subtract(b.xyz, a.xyz); V0, V1 = np.array(a.velocity), np.array(b.velocity)
    den = 2 * (V0 @ V0 + V0 @ V1 + V1 @ V1)
    k_eq3 = D @ (V0 + V1) / den if den > 0 else float("nan")
    Jq = quad(lambda mu: float(np.sum(seg.curve.evaluate(mu, 2) ** 2)), 0, 1, epsabs=1e-13)[0]
    kq = rq.metrics["k"][i]; k2 = r2.metrics["k"][i]; J2 = r2.metrics["J"][i]
    print(f"{seg.name:8s} {k_eq3:13.4f} {seg.k[0]:8.4f} {str(seg.clamped):>8s} {kq:8.4f} {seg.J:9.5f} {Jq:9.5f} "
          f"{J2:9.5f} {str(np.round(k2, 4).tolist()):>16s}")
    assert abs(Jq - seg.J) < 1e-9 and abs(kq - seg.k[0]) < 1e-9
    assert J2 <= seg.J * (1 + 1e-9)                        # two handles never bend more
    if np.isfinite(k_eq3) and k_eq3 >= c.k_min:
        assert abs(k_eq3 - seg.k[0]) < 1e-12
    else:
        assert seg.clamped and seg.k[0] == c.k_min
seg_bc = r.artifacts["segments"][1]
print(f"\\nB->C: V_B + V_C = {np.add(wp[1].velocity, wp[2].velocity).tolist()} -> eq. (3) gives k = 0; "
      f"clamped to k_min = {c.k_min} s; J = {seg_bc.J:.5f} (J at k = 0 would be "
      f"{r.metrics['segments'][1]['J_unclamped_k']:.5f})")""",
    "md:Two handles (`kA`, `kB`, not in the paper) give the same J here: on A→B and C→D one end "
    "velocity is zero so that handle has no effect (it sits on the bound), and on B→C the "
    "unconstrained optimum is below k_min for both handles.",
    "md:## Durations: natural Bezier time law vs TOPP-RA on the same curves",
    """rt = R["replan_ABCD_toppra"]
print(f"{'segment':8s} {'auto [s]':>9s} {'law':>12s} {'sync (auto)':>42s} {'TOPP-RA [s]':>12s} {'sync (TOPP-RA)':>42s}")
for sa, st in zip(r.metrics["segments"], rt.metrics["segments"]):
    print(f"{sa['segment']:8s} {sa['duration_s']:9.3f} {sa['time_law']:>12s} {sa['sync']:>42s} {st['duration_s']:12.3f} {st['sync']:>42s}")
print(f"{'total':8s} {r.duration_s:9.3f} {'':>12s} {rt.duration_s:12.3f}")
print("peak |v| per axis (exact):", np.round(r.verification.peaks["velocity"], 3).tolist(), "auto;",
      np.round(rt.verification.peaks["velocity"], 3).tolist(), "TOPP-RA; limit", c.limits.velocity, "m/s")
print(f"peak angular speed (sampled): {r.metrics['peak_angular_speed_sampled']:.4f} / {c.angular.max_speed} rad/s")
assert rt.duration_s < r.duration_s
assert r.metrics["peak_angular_speed_sampled"] <= c.angular.max_speed""",
    "md:The paper gives no durations or limits for this experiment; its \"N = 185 and 511 values "
    "corresponding to points B and C\" are not defined in the text, so we cannot compare them.",
    "md:## Fig. 9–12 style: path, velocity, rotation axis, angular velocity",
    """tt = np.linspace(0, r.duration_s, 3000)
pos, vel = r.trajectory.sample(tt, 0), r.trajectory.sample(tt, 1)
quat, omega = r.artifacts["orientation"](tt)
fig = plt.figure(figsize=(12, 9))
ax = fig.add_subplot(2, 2, 1)
ax.plot(pos[:, 1], pos[:, 2], lw=1.8, label="path (x = 0.3433 m)")
for seg in r.artifacts["segments"]:
    cp = seg.curve.points
    ax.plot(cp[:, 1], cp[:, 2], "s--", ms=4, lw=0.7, color="0.5")
for w in wp:
    ax.plot(w.xyz[1], w.xyz[2], "o", color="C3"); ax.annotate(w.name, (w.xyz[1], w.xyz[2]), xytext=(5, 5), textcoords="offset points")
ax.set_xlabel("y [m]"); ax.set_ylabel("z [m]"); ax.set_title("fig. 9: path and control polygons"); ax.grid(alpha=0.3); ax.axis("equal")
ax = fig.add_subplot(2, 2, 2)
for i, lab in enumerate("xyz"):
    ax.plot(tt, vel[:, i], label=f"v_{lab}")
ax.set_xlabel("t [s]"); ax.set_ylabel("[m/s]"); ax.set_title("fig. 10: Cartesian velocity"); ax.legend(); ax.grid(alpha=0.3)
# fig. 11: unit rotation axis of each orientation's axis-angle (quaternion [w, x, y, z])
w_, xyz_ = quat[:, 0], quat[:, 1:]
axis = xyz_ / np.maximum(np.linalg.norm(xyz_, axis=1, keepdims=True), 1e-12) * np.sign(w_)[:, None]
ax = fig.add_subplot(2, 2, 3)
for i, lab in enumerate("xyz"):
    ax.plot(tt, axis[:, i], label=f"axis_{lab}")
ax.set_xlabel("t [s]"); ax.set_title("fig. 11: rotation axis (axis-angle)"); ax.legend(); ax.grid(alpha=0.3)
ax = fig.add_subplot(2, 2, 4)
for i, lab in enumerate("xyz"):
    ax.plot(tt, omega[:, i], label=f"ω_{lab}")
ax.set_xlabel("t [s]"); ax.set_ylabel("[rad/s]"); ax.set_title("fig. 12: world angular velocity"); ax.legend(); ax.grid(alpha=0.3)
for tb in np.cumsum(r.metrics["segment_durations_s"])[:-1]:
    for a_ in fig.axes[1:]:
        a_.axvline(tb, color="0.6", lw=0.6, ls=":")
fig.tight_layout()
# the boundary velocities of Table 3 are met at B and C
tB, tC = np.cumsum(r.metrics["segment_durations_s"])[:2]
vB, vC = r.trajectory.sample(np.array([tB, tC]), 1)
print("v(B) =", np.round(vB, 12).tolist(), " v(C) =", np.round(vC, 12).tolist())
assert np.allclose(vB, wp[1].velocity, atol=1e-9) and np.allclose(vC, wp[2].velocity, atol=1e-9)
_, wBC = r.artifacts["orientation"](np.array([tB, tC]))
print("ω(B) =", np.round(wBC[0], 6).tolist(), " ω(C) =", np.round(wBC[1], 6).tolist(), "(Table 3:",
      list(wp[1].omega), list(wp[2].omega), ")")
assert np.allclose(wBC, [wp[1].omega, wp[2].omega], atol=1e-4)""",
    "md:## §5.2 Active compliance (fig. 13–14)\n\n"
    "The paper: obstacle — \"when t = 1.28 s, the external force in the Y-axis direction reaches the "
    "threshold, and the position P_y no longer increase\"; push — the trajectory moves along +Z at "
    "2.4 s, the force disappears at 3.6 s and the arm \"catches up with the planned linear trajectory "
    "at 5.7 s\". Our geometry and timing of the obstacle are our own, so its threshold time is not "
    "comparable; the push times are the paper's, the catch-up time is a result (the damping ratio "
    "K_b/K_p = 0.5 s was chosen to respect the 1 m/s limit, not to hit 5.7 s).",
    """ob, pu = R["compliance_obstacle"], R["compliance_push"]
mo, mp = ob.metrics, pu.metrics
print(f"{'quantity':44s} {'paper':>8s} {'ours':>10s}")
print(f"{'obstacle: threshold reached [s]':44s} {1.28:8.2f} {mo['t_threshold_s']:10.3f}")
print(f"{'obstacle: max contact force [N]':44s} {'-':>8s} {mo['max_contact_force_N']:10.2f}")
print(f"{'obstacle: back-off along y [mm]':44s} {'-':>8s} {1e3*mo['wall_axis_backoff_m']:10.2f}")
print(f"{'obstacle: x tracking error [mm]':44s} {'-':>8s} {1e3*mo['other_axes_max_tracking_error_m']:10.3f}")
push = spec.case("compliance_push").push
print(f"{'push: force on / off [s] (spec = paper)':44s} {'2.4/3.6':>8s} {f'{push.t_on}/{push.t_off}':>10s}")
print(f"{'push: max yield along +z [m]':44s} {'-':>8s} {mp['max_yield_along_push_m']:10.3f}")
print(f"{'push: rejoins the plan (within 2 mm) [s]':44s} {5.7:8.1f} {mp['t_rejoin_s']:10.3f}")
for m_ in (mo, mp):
    assert m_["eq14_holds"]
assert mp["t_rejoin_s"] > mp["t_release_s"]
log = pu.artifacts["log"]
assert abs(log.rejoin_time(mp["t_release_s"]) - mp["t_rejoin_s"]) < 1e-12""",
    """fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col")
for col, (res, ax_i, lab) in enumerate(((ob, 1, "y"), (pu, 2, "z"))):
    lg = res.artifacts["log"]
    axes[0, col].plot(lg.t, lg.plan[:, ax_i], "--", label=f"plan {lab}")
    axes[0, col].plot(lg.t, lg.x[:, ax_i], label=f"actual {lab}")
    if col == 0:
        axes[0, col].plot(lg.t, lg.plan[:, 0], "--", label="plan x"); axes[0, col].plot(lg.t, lg.x[:, 0], label="actual x")
    axes[0, col].set_ylabel("[m]"); axes[0, col].legend(fontsize=8); axes[0, col].grid(alpha=0.3)
    axes[1, col].plot(lg.t, np.abs(lg.f_meas[:, ax_i]), lw=0.6, alpha=0.6, label=f"measured |F_{lab}|")
    axes[1, col].plot(lg.t, np.abs(lg.f_true[:, ax_i]), label=f"true |F_{lab}|")
    axes[1, col].axhline(2.5, color="k", lw=0.7, ls=":", label="F_min")
    axes[1, col].set_ylabel("[N]"); axes[1, col].set_xlabel("t [s]"); axes[1, col].legend(fontsize=8); axes[1, col].grid(alpha=0.3)
axes[0, 0].axvline(mo["t_threshold_s"], color="0.5", lw=0.7); axes[0, 1].axvline(mp["t_rejoin_s"], color="0.5", lw=0.7)
axes[0, 0].set_title("fig. 13 style: foam obstacle in y"); axes[0, 1].set_title("fig. 14 style: operator push along +z")
fig.tight_layout()""",
]


NOTEBOOKS = {
    "000_power_cable_min_time.ipynb": NB_000,
    "001_parallel_robot_bspline.ipynb": NB_001,
    "002_puma560_polynomial.ipynb": NB_002,
    "003_scara_lab.ipynb": NB_003,
    "004_lightweight_arm_bezier.ipynb": NB_004,
}


def main():
    for name, cells in NOTEBOOKS.items():
        nbf.write(notebook(cells), HERE / name)


if __name__ == "__main__":
    main()
