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
# # Paper 001 — 6-RSS parallel robot: B-spline door path, jerk and deformation indices
#
# Operating-space 5th/7th-degree B-splines through the door-type key poses (Tables 3–4), joint motion by IK, and the time allocation (T1, T2, T2, T1) optimized by IPOPT for minimum jerk, minimum deformation (κ_def) and the comprehensive index (eq. 31), Tables 5–8 layout with the paper's values beside ours, plus the TOPP-RA baseline. The robot (geometry, masses, limits) is our documented guess — the paper gives none — so only trends are comparable (docs/reproduction/001.md).
#
# **Subset solved here** (the full spec takes ~45 s): `k5/k7/k3_no_opt`, `k5/k7_min_jerk`, `k5/k7_min_deformation`, `k5/k7_comprehensive`, `k5_xi_sweep` (all ten ξ of Table 8), a three-ξ copy of `k7_xi_sweep` (ξ = 1e5, 5e5, 1e6; ξ = 5e5 is the paper's choice for k7) and `k5_toppra`. Not run here: `k5_min_jerk_free`, the joint-space and no-rotation cases (see the doc).

# %%
import os, pathlib
# run from the repository root whether started in notebooks/ or at the top
if pathlib.Path.cwd().name == "notebooks":
    os.chdir("..")
import numpy as np
import matplotlib.pyplot as plt  # inline in Jupyter; figures are kept in executed notebooks
import optitraj as ot

# %%
import time, tempfile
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
print(f"total {sum(T.values()):.1f} s")


# %% [markdown]
# ## Tables 5–7: ours beside the paper (units °/s, °/s², °/s³, N m; paper in brackets)
#
# κ_jerk is in degree units (the paper's), κ_def = min(κ1, κ2), κ_Δz = height of the path's highest point above p3.

# %%
def fmt(x, p, spec_="{:.3g}"):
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
    assert R[f"{k}_min_jerk"].metrics["kappa_jerk"] <= R[f"{k}_no_opt"].metrics["kappa_jerk"]

# %% [markdown]
# **Differences** (docs/reproduction/001.md): (1) magnitudes: our robot is a documented guess, its arms are heavier and its slave arms longer, so our v/a/j are 2–5× lower and our torques higher; (2) the paper's min-jerk allocation T1 = 0.028 s turns the platform by up to 35° in 0.028 s; with the operating-space spline this swings the Euler angles far beyond the ±40° pose-angle bound (and k7 has no IK there), so our constrained optimum sits at T1 ≈ 0.07 s; (3) the printed ±30° bound is already violated by the paper's own no-opt septic spline (computed below), hence our ±40°; (4) eq. (29) is garbled, we use κ2 = ‖A‖_F/‖C‖_F, which makes κ_def ≈ 1 and nearly flat in T1, so the comprehensive optimum sits next to the min-jerk one; (5) κ_Δz = 0 at the min-jerk and comprehensive optima (p3 stays the highest point of the path); only the k5 min-deformation optimum bulges above p3 (table), far less than the paper's 10–12 mm, which come with its T1 ≈ 0.03 s allocation.

# %%
pr = R["k7_no_opt"].metrics["pose_angle_range_deg"]
print(f"k7 no-opt platform angle range: [{pr[0]:.2f}, {pr[1]:.2f}] deg (paper's bound ±30 deg)")
assert pr[0] < -30
ang = R["k5_min_deformation"].metrics["pose_angle_range_deg"]
print(f"k5 min-deformation angle range: [{ang[0]:.2f}, {ang[1]:.2f}] deg: the ±40 deg bound is active")
dd = {n: R[n].metrics["diag_dominance_margin"] for n in ("k5_no_opt", "k7_no_opt", "k3_no_opt")}
print("diagonal-dominance margin of (C_N)^-1 (eq. 22/30 would need > 0):", {k: round(v, 2) for k, v in dd.items()})

# %% [markdown]
# ## Table 8: ξ_def sweep of the comprehensive index (paper values in brackets, quoted from its Table 8)

# %%
paper8 = {  # xi/1e5: (k5 max j, k5 kappa_dz, k7 max j, k7 kappa_dz), paper Table 8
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
      f"(κ_def ≈ {np.mean(kd):.4f}); κ_jerk ≈ {R['k5_xi_sweep'].metrics['kappa_jerk']:.3g}")

# %% [markdown]
# The paper's trend (κ_Δz falling, max |j| rising with ξ) is not reproduced: κ_def = κ2 ≈ 0.98 hardly changes with T1 (printed above), so even ξ = 1e6 moves the optimum by well under a millisecond, and κ_Δz is already 0 at the min-jerk end.

# %% [markdown]
# ## Reductions vs no optimization (max joint jerk / max torque)
#
# The paper: with its chosen ξ (6e5 for k5, 5e5 for k7) jerk −69.4 % / −72.3 % and torque −51.4 % / −38.9 % (conclusion 3); min-jerk alone −66.4 % / −77.3 % jerk and −36.4 % / −37.6 % torque (Table 5 text).

# %%
red = [("k5 min_jerk", "k5_min_jerk", "k5_no_opt"), ("k7 min_jerk", "k7_min_jerk", "k7_no_opt"),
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
    print(f"{lab:22s} {xi if isinstance(xi, str) else f'{xi:.0e}':>10s} {dj:9.1f}% {paper_red[n][0]:9.1f}% {dt:10.1f}% {paper_red[n][1]:11.1f}%")

# %% [markdown]
# Our jerk reductions are an order of magnitude smaller and our torque goes *up*: the rotation-constrained optimum keeps T1 ≈ 0.07 s (difference 2 above), where the paper's optimum has T1 ≈ 0.03 s.

# %% [markdown]
# ## The door path (fig. 9/11 style) and the joint jerk
#
# Path pictures drawn from the figures the planner returns as data (`r.artifacts["figures"]`, drawn with `ot.draw_figure`: xz path with control and key points, platform angles), then the joint jerk of no-opt vs min-jerk from the returned trajectories.

# %%
tmp = pathlib.Path(tempfile.mkdtemp())
show = ["k5_no_opt", "k5_min_jerk", "k5_min_deformation"]
fig, axes = plt.subplots(len(show), 1, figsize=(12, 4.3 * len(show)))
for ax, n in zip(axes, show):
    png = tmp / f"{n}_path.png"
    ot.draw_figure(R[n].artifacts["figures"][png.name], png)
    ax.imshow(plt.imread(png)); ax.axis("off")
fig.tight_layout()

# %%
fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for ax, k in zip(axes, ("k5", "k7")):
    for n, ls in ((f"{k}_no_opt", "--"), (f"{k}_min_jerk", "-")):
        tr = R[n].trajectory
        ax.plot(tr.t, np.max(np.abs(np.rad2deg(tr.jerk)), axis=1), ls,
                label=f"{n}: max {R[n].metrics['max_j_deg_s3']:.3g} °/s³")
    ax.set_ylabel("max_i |j_i| [°/s³]"); ax.grid(alpha=0.3); ax.legend(fontsize=8)
axes[-1].set_xlabel("t [s]"); fig.suptitle("Largest joint jerk over time (IK of the operating-space spline)")
fig.tight_layout()

# %% [markdown]
# ## Baseline: TOPP-RA on the k5 no-opt path (same joint v/a limits)

# %%
tp, bs = R["k5_toppra"], R["k5_min_jerk"]
print(f"TOPP-RA: {tp.duration_s:.4f} s (B-spline {bs.duration_s} s), max joint jerk {tp.metrics['max_j_deg_s3']:.3g} °/s³ "
      f"vs min-jerk B-spline {bs.metrics['max_j_deg_s3']:.3g} °/s³ (×{tp.metrics['max_j_deg_s3']/bs.metrics['max_j_deg_s3']:.0f})")
print(f"TOPP-RA raw worst ratio {tp.metrics['toppra_raw_worst_ratio']:.3f} -> limits scaled by "
      f"{tp.metrics['toppra_limit_backoff']:.3f} until the exact check passed ({tp.verification.method}, "
      f"worst ratio {tp.verification.worst_ratio:.4f})")
assert tp.verification.method == "exact" and tp.certified and tp.duration_s < bs.duration_s

# %% [markdown]
# ## The reading that reproduces the paper's optimal time allocation: no rotation, p1's height from a sweep
#
# The height of p1 below the top of the door path (the "blend") is not given by the paper and it moves
# the optimum. `benchmarks/door_blend_sweep.py` solves the min-jerk allocation without rotation for
# blends of 5-24 mm (k5 and k7); the blend of the `*_no_rotation` cases (20 mm) is the one whose optimal
# T1 matches the paper's 0.028 s. Nothing else was calibrated: jerk and torque are read off at that blend.
# The figure below is the one the script writes (run it to regenerate; the table is in
# docs/reproduction/001_blend_sweep.md).

# %%
from IPython.display import Image, display  # noqa: E402

display(Image("docs/reproduction/001_blend_sweep.png"))
for n in ("k5_min_jerk_no_rotation", "k7_min_jerk_no_rotation"):
    R[n] = ot.solve(spec.case(n))
    m = R[n].metrics
    print(f"{n}: T1 = {m['T1_s']:.4f} s, max joint jerk {m['max_j_change_pct']:+.1f} % "
          f"(interior {m['max_j_interior_change_pct']:+.1f} %), torque {m['max_tau_change_pct']:+.1f} %")
