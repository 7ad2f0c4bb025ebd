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
# # Paper 003 — SCARA lab: minimum-time quintic, multi-point motion, PID and computed torque
#
# The lab report's §1 (minimum-time synchronized quintic, stop / no-stop motion through three points) and §2 (PID and computed-torque tracking) from `problems/scara_lab.yaml`. The report prints formulas and qualitative claims but almost no numbers; its claims are quoted beside ours. The SCARA parameters and the bandwidth are our documented choices (docs/reproduction/003.md).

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
spec = ot.load_spec("problems/scara_lab.yaml")
t_start = time.perf_counter()
R = {r.name: r for r in ot.solve(spec)}
print(f"{len(R)} cases in {time.perf_counter() - t_start:.1f} s")
for n, r in R.items():
    print(f"  {n:26s} {r.method:28s} {r.status.value:9s} certified={r.certified} duration={r.duration_s:.6g} s")
    assert r.certified, n

# %% [markdown]
# ## §1.2 Minimum time of the synchronized quintic
#
# Derived for `r(u) = 10u³ − 15u⁴ + 6u⁵`: max|q̇| = (15/8)|D|/T, max|q̈| = (10/√3)|D|/T², so `t_f,j = max(15|D_j|/(8 k_v,j), sqrt(10|D_j|/(√3 k_a,j)))`. The report prints `t_f,j = MAX[3|D_j|/(2k_v,j), …]` — the **cubic** law's velocity factor 3/2.

# %%
c = spec.case("p2p_min_time")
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
assert abs(pk["velocity"][0] / np.deg2rad(kv[0]) - 1.25) < 1e-9

# %% [markdown]
# ## §1.4 Three points: stop at q2 vs no stop (degree 6, IPOPT over T and t1)
#
# The report: "the minimum travel time is decreased although we get a strange behavior for the acceleration in q3 and in this case kv and ka are never reached" (no numbers printed).

# %%
st, ns = R["multipoint_stop"], R["multipoint_no_stop"]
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
assert abs(m["peak_velocity_ratio"][0] - 1.0) < 1e-9

# %% [markdown]
# **The report's degree-6 system.** With `e = f = 0` it solves for `A, B, C, D` in `q = A t⁶ + B t⁵ + C t⁴ + D t³ + q1`; its eq1 (zero acceleration at t_f) reads `30A t_f⁴ + 20B t_f³ + 12C t_f² = 0`, missing `+ 6D t_f`. Below: the printed system reproduces the report's printed `c = −15(q1 − q3)/t_f⁴` and ends with a nonzero acceleration (the "strange behavior"); the corrected system ends at rest and is exactly our IPOPT solution.

# %%
Tf, t1 = ns.duration_s, m["t1_s"]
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
        print(f"joint {j+1} {tag}: acceleration at t_f = {acc_end:+.4f} rad/s²{extra}")

# %%
fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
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
fig.suptitle("Fig. 4–5 style: stop at q2 (dashed) vs no stop, degree 6 (solid); dotted: limits"); fig.tight_layout()

# %% [markdown]
# ## §2 PID vs computed torque tracking the 3.525-s quintic
#
# The report: both errors are "always much lower than the required 0.01", and "all PID errors are much higher than the ones of the computed torque (roughly 10^4 times higher)". Ours: continuous controllers on the exact model (the report's setting), a 1-kHz zero-order hold, and a plant mismatch (+2 kg payload, link-2 mass ×1.2, friction ×1.5).

# %%
sci = lambda x: "[" + ", ".join(f"{v:.2e}" for v in np.ravel(x)) + "]"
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
assert np.max(R["computed_torque"].metrics["max_abs_error_rad"]) < 1e-9

# %% [markdown]
# **The 10⁴ claim.** With an exact model and a continuous controller the computed-torque error equation `ë + K_v ė + K_p e = 0` starts at `e(0) = ė(0) = 0`, so its true error is identically zero: what a simulation shows is integration error (here ~1e-12 rad, so the ratio is ~1e9, set by the ODE tolerance). A 1-kHz ZOH gives ~10², and with a 20 % / 2-kg model mismatch computed torque (stiffness `M ω²`, no integral action) is ~4× *worse* than PID. The tracked motion with PID exceeds joint 1's velocity limit by ~0.14 % (the reference touches it exactly); the certificate above is for the reference trajectory.

# %%
fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for n, ls in (("pid", "-"), ("computed_torque", (0, (1, 3))), ("computed_torque_zoh", "--"), ("pid_mismatch", "-."), ("computed_torque_mismatch", ":")):
    sim = R[n].artifacts["simulation"]
    e = sim.q_ref - sim.q
    for j, ax in enumerate(axes):
        ax.semilogy(sim.t, np.abs(e[:, j]) + 1e-16, ls=ls, label=n)
for j, ax in enumerate(axes):
    ax.axhline(0.01, color="k", lw=0.7); ax.set_ylabel(f"|e_{j+1}| [rad]"); ax.grid(alpha=0.3, which="both")
axes[0].legend(fontsize=8, ncol=2); axes[-1].set_xlabel("t [s]")
fig.suptitle("Fig. 7/9 style: tracking errors (black: the lab's 0.01 rad)"); fig.tight_layout()
