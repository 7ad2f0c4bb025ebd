# ---
# jupyter:
#   jupytext:
#     notebook_metadata_filter: -jupytext.text_representation.jupytext_version
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Paper 004 — lightweight manipulator: minimum-bending Bezier replanning and active compliance
#
# Replanning A → B → C → D (poses of Table 2, velocities of Table 3) with cubic Bezier curves whose handle length k minimizes the bending energy J (eq. 2–5), spherical Bezier orientation (eq. 6–8), the fig. 9–12 plots, and the two active-compliance experiments of §5.2, from `problems/lightweight_arm_bezier.yaml`. k_min, the Cartesian/angular limits and α are our documented choices (docs/reproduction/004.md). The two `_jerk` cases (a jerk-limited time law, beyond the paper) hold v, a and j inside every segment but are not certified: the paper's curves are only C¹ at a target the motion passes through, so the acceleration jumps there.

# %%
import os, pathlib
# run from the repository root whether started in notebooks/ or at the top
if pathlib.Path.cwd().name == "notebooks":
    os.chdir("..")
import numpy as np
import matplotlib.pyplot as plt  # inline in Jupyter; figures are kept in executed notebooks
import optitraj as ot

# %%
import time
from scipy.integrate import quad
spec = ot.load_spec("problems/lightweight_arm_bezier.yaml")
t_start = time.perf_counter()
R = {r.name: r for r in ot.solve(spec)}
print(f"{len(R)} cases in {time.perf_counter() - t_start:.1f} s")
for n, r in R.items():
    print(f"  {n:20s} {r.method:20s} {r.status.value:9s} certified={r.certified} ({r.verification.method}) "
          f"duration={r.duration_s:.4f} s")
    if n.endswith("_jerk"):  # v, a, j hold inside segments; the C1 joins make a jerk impulse
        assert r.status.ok and not r.certified and not r.verification.violations, n
        print("      " + next(x for x in r.verification.notes if "jerk limit" in x))
    else:
        assert r.certified, n

# %% [markdown]
# ## k per segment (eq. 3) and the clamp (eq. 5)
#
# Derived: `J(k) = 12|D|² − 36k D·(V0+V1) + 36k²(|V0|² + V0·V1 + |V1|²)`, minimized at `k = D·(V0+V1) / (2(|V0|² + V0·V1 + |V1|²))` — the paper's eq. (3). Below, k from the waypoints of the spec (computed here), J by numerical quadrature of `∫|C''(μ)|²dμ` on the returned curve, beside the planner's values; the QP (CVXPY + Clarabel) must give the same k.

# %%
c = spec.case("replan_ABCD")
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
print(f"\nB->C: V_B + V_C = {np.add(wp[1].velocity, wp[2].velocity).tolist()} -> eq. (3) gives k = 0; "
      f"clamped to k_min = {c.k_min} s; J = {seg_bc.J:.5f} (J at k = 0 would be "
      f"{r.metrics['segments'][1]['J_unclamped_k']:.5f})")

# %% [markdown]
# Two handles (`kA`, `kB`, not in the paper) give the same J here: on A→B and C→D one end velocity is zero so that handle has no effect (it sits on the bound), and on B→C the unconstrained optimum is below k_min for both handles.

# %% [markdown]
# ## Durations: natural Bezier time law vs TOPP-RA on the same curves

# %%
rt = R["replan_ABCD_toppra"]
print(f"{'segment':8s} {'auto [s]':>9s} {'law':>12s} {'sync (auto)':>42s} {'TOPP-RA [s]':>12s} {'sync (TOPP-RA)':>42s}")
for sa, st in zip(r.metrics["segments"], rt.metrics["segments"]):
    print(f"{sa['segment']:8s} {sa['duration_s']:9.3f} {sa['time_law']:>12s} {sa['sync']:>42s} {st['duration_s']:12.3f} {st['sync']:>42s}")
print(f"{'total':8s} {r.duration_s:9.3f} {'':>12s} {rt.duration_s:12.3f}")
print("peak |v| per axis (exact):", np.round(r.verification.peaks["velocity"], 3).tolist(), "auto;",
      np.round(rt.verification.peaks["velocity"], 3).tolist(), "TOPP-RA; limit", c.limits.velocity, "m/s")
print(f"peak angular speed (sampled): {r.metrics['peak_angular_speed_sampled']:.4f} / {c.angular.max_speed} rad/s")
assert rt.duration_s < r.duration_s
assert r.metrics["peak_angular_speed_sampled"] <= c.angular.max_speed

# %% [markdown]
# The paper gives no durations or limits for this experiment; its "N = 185 and 511 values corresponding to points B and C" are not defined in the text, so we cannot compare them.

# %% [markdown]
# ## Fig. 9–12 style: path, velocity, rotation axis, angular velocity

# %%
tt = np.linspace(0, r.duration_s, 3000)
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
assert np.allclose(wBC, [wp[1].omega, wp[2].omega], atol=1e-4)

# %% [markdown]
# ## §5.2 Active compliance (fig. 13–14)
#
# The paper: obstacle — "when t = 1.28 s, the external force in the Y-axis direction reaches the threshold, and the position P_y no longer increase"; push — the trajectory moves along +Z at 2.4 s, the force disappears at 3.6 s and the arm "catches up with the planned linear trajectory at 5.7 s". Our geometry and timing of the obstacle are our own, so its threshold time is not comparable; the push times are the paper's, the catch-up time is a result (the damping ratio K_b/K_p = 0.5 s was chosen to respect the 1 m/s limit, not to hit 5.7 s).

# %%
ob, pu = R["compliance_obstacle"], R["compliance_push"]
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
assert abs(log.rejoin_time(mp["t_release_s"]) - mp["t_rejoin_s"]) < 1e-12

# %%
fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex="col")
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
fig.tight_layout()
