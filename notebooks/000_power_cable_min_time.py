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
# # Paper 000 — power cable robot: minimum motion time, no overshoot, global state constraints
#
# Odd-degree boundary polynomials in normalized time `u = t/tm` (paper eq. 2–11), the no-overshoot window of the motion time (eq. 18–20), minimum time under velocity/acceleration limits, the endpoint-shift property (fig. 6–7), an overshoot sweep (fig. 8 style), the dual manipulator (§4, Table 1 style) and the Ruckig / TOPP-RA baselines. Everything is computed below from `problems/power_cable_min_time.yaml`; the paper's printed numbers are quoted from its text. See docs/reproduction/000.md for the derivations behind every difference.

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
spec = ot.load_spec("problems/power_cable_min_time.yaml")
t_start = time.perf_counter()
results = {r.name: r for r in ot.solve(spec)}
print(f"{len(results)} cases solved in {time.perf_counter() - t_start:.1f} s")
for name, r in results.items():
    print(f"  {name:32s} {r.method:22s} {r.status.value:9s} certified={r.certified} "
          f"({r.verification.method if r.verification else '-'}) duration={r.duration_s or float('nan'):.6g} s")
    if r.kind != "mixing_control":   # §5 is another module's case: reported below, not asserted here
        assert r.certified, name

# %% [markdown]
# ## §6.1 joint (`paper_case`): no-overshoot window and minimum time
#
# x0 = 1 rad, v0 = 0.5 rad/s, a0 = 0.52 rad/s² → xf = 6.4 rad, vf = 2.3 rad/s, af = 1.22 rad/s². The paper prints the optimal motion-time interval `0 < t < 0.51355` s (from its eq. 20) and gives no velocity/acceleration limits; ours (v_max = 3 rad/s, a_max = 4 rad/s²) are documented in the spec.

# %%
pc, pf = results["paper_case"], results["paper_case_fast"]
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
assert hi > hi_paper                                      # the printed window is far too small

# %% [markdown]
# **Independent check of the window** by dense brute force on the plain quintic (`ot.boundary_polynomial`): monotone just inside our upper end, not just outside it. And the paper's eq. (19)–(20) condition `Φ'(0)·Φ'(1) ≥ 0` with `Φ'(0) = v0·tm/P`, `Φ'(1) = vf·tm/P` (`P = xf − x0`) is the product of the END velocities: positive for every `tm` here, so it cannot give an upper bound at all (and it is not sufficient for monotonicity).

# %%
case = spec.case("paper_case")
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
    print(f"tm = {tm:7.4f} s: eq.(20) product Phi'(0)*Phi'(1) = {(start[0,1]*tm/P)*(end[0,1]*tm/P):.4g} (> 0)")

# %% [markdown]
# ## Fig. 8a — the plain quintic at tm = 1 s
#
# The paper: at tm = 1 s (fig. 8a) the joint has "already reached the endpoint position" 6.4 rad at normalization time 0.64 and reaches it again at 0.96 (overshoot); tm = 0.5 s, inside its printed interval, is its improved motion (fig. 8b). With the correct quintic, tm = 1 s is inside our window (0, 9.4038] s, so the motion is monotone; the overshoot the paper describes appears only for tm beyond the window (tm = 20 s shown for contrast).

# %%
r1 = results["paper_fig8a_tm_1s"]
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
fig.tight_layout()

# %% [markdown]
# ## Fig. 6–7 — endpoint shift
#
# The same motion (tm = 5 s) on [0, 5] s and on [1.5, 6.5] s is identical in normalized time.

# %%
rs = results["endpoint_shift"]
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
fig.suptitle("Fig. 6–7 style: endpoint shift (right: the two curves coincide)"); fig.tight_layout()

# %% [markdown]
# ## Overshoot vs motion time (fig. 8 style sweep)
#
# Each point is an exact (root-based) overshoot of the plain quintic; the exact no-overshoot window is shaded. Note what the window means: the motion is **monotone** (never moves back) for tm ≤ 9.4038 s. Just beyond it the velocity reverses mid-motion, but since vf = 2.3 rad/s > 0 the position first stays between x0 and xf: the position only passes 6.4 rad for larger tm (first sweep point printed below).

# %%
sw = results["overshoot_sweep"].metrics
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
ax.set_title("§6.1 joint: overshoot of the plain quintic vs motion time"); fig.tight_layout()

# %% [markdown]
# ## Dual manipulator (§4, eq. 14) — Table 1 style
#
# The paper (Table 1 text): the plain fifth-order interpolation overshoots by **32 % and 35 %**, the improved algorithm by none, and the motion time drops by **16 s** (manipulator 1) and **26 s** (manipulator 2). The paper gives neither the postures nor the velocity/acceleration limits; ours are documented in the spec (strokes in mm, converted to m by the planner), so only the pattern is comparable. The plain quintic uses an arbitrary tm = 60 s, so the "time saved" below is as arbitrary as the paper's.

# %%
dm, dq = results["dual_manipulator"], results["dual_manipulator_plain_quintic"]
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
    assert abs(r_v - 1.0) < 1e-9

# %% [markdown]
# Note: docs/reproduction/000.md lists the windows as (0, 35.7315] and (0, 40.7317] s; the planner and the closed form above both give 35.73009 and 40.73009 s (= 2.5·D/v0 of the rotary joints), so the doc's 4th decimal is stale.

# %%
fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for k, (ax, lab) in enumerate(zip(axes, ["θ1 [rad]", "θ2 [rad]"])):
    i = names.index(f"theta{k + 1}")
    for r, ls in ((dm, "-"), (dq, "--")):
        t = np.linspace(0, r.duration_s, 801)
        ax.plot(t, r.trajectory.sample(t, 0)[:, i], ls, label=f"{r.name} ({r.duration_s:.2f} s)")
    ax.axhline(np.array(spec.case("dual_manipulator").end)[i, 0], color="k", lw=0.7, ls=":")
    ax.set_ylabel(lab); ax.grid(alpha=0.3); ax.legend(fontsize=8)
axes[-1].set_xlabel("t [s]"); fig.suptitle("Dual manipulator: optimized vs plain quintic (dotted: target)")
fig.tight_layout()

# %% [markdown]
# ## Baselines (measured by optitraj): Ruckig and TOPP-RA
#
# Ruckig gets the polynomial's own peak jerk as its jerk limit; TOPP-RA follows the polynomial's path. Both are certified with the same exact checker (TOPP-RA enforces limits at its grid points only and cannot impose boundary accelerations, hence "not certified").

# %%
print(f"{'case':17s} {'planner':10s} {'duration [s]':>12s} {'vs poly':>8s} {'certified':>9s} {'worst ratio':>11s} {'max ov. [%]':>11s}")
for r in (results["paper_case"], results["dual_manipulator"]):
    print(f"{r.name:17s} {'ours':10s} {r.duration_s:12.4f} {1.0:8.3f} {str(r.certified):>9s} "
          f"{r.verification.worst_ratio:11.4f} {max(r.metrics['overshoot_percent']):11.2g}")
    for bname, bl in r.metrics["baselines"].items():
        print(f"{'':17s} {bname:10s} {bl['duration_s']:12.4f} {bl['duration_vs_polynomial']:8.3f} "
              f"{str(bl['certified']):>9s} {bl['worst_ratio']:11.4f} {max(bl['overshoot_percent']):11.2g}")
        print(f"{'':28s}{bl['message']}")
assert results["paper_case"].metrics["baselines"]["ruckig"]["certified"]

# %% [markdown]
# ## Mixing control (§5)
#
# Shown only if the spec has a `mixing_control` case (§5 belongs to the control-simulation module; docs/reproduction/000.md defers it). The paper's §5 derives the PV / PA / PVA laws; no number of it is quoted here. Below, each law's maximum tracking error (in the joint units) and whether the tracked motion stays within the limits, per scenario, as the planner reports them (not asserted: that module's own tests cover it).

# %%
mix = [r for r in results.values() if r.kind == "mixing_control"]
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
                      f"within limits: {d.get('within_limits')}, after the transient: {d.get('within_limits_after_transient')}")
