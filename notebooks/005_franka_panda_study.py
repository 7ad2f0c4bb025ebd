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
# # A Franka Panda (and a UR5) at their datasheet limits: torque along a planned path
#
# Beyond the papers: `problems/franka_panda.yaml` and `problems/ur5.yaml` plan for robots described by a URDF (example-robot-data's, dynamics by Pinocchio's RNEA). Here a Panda follows a 10-waypoint joint path as fast as its datasheet's velocity, acceleration and torque limits allow; TOPP-RA and COPP TOPP2-RA get the same spline, the same station grid and the same torque rows. The torque of every motion is checked on 1 ms samples against the limits and plotted per joint.

# %%
import os, pathlib
# run from the repository root whether started in notebooks/ or at the top
if pathlib.Path.cwd().name == "notebooks":
    os.chdir("..")
import numpy as np
import matplotlib.pyplot as plt  # inline in Jupyter; figures are kept in executed notebooks
import optitraj as ot
from optitraj.robots.urdf import load_named

# %%
spec = ot.load_spec("problems/franka_panda.yaml")
case = spec.case("path_torque")
r = ot.solve(case)
print(f"{r.name}: {r.method} {r.status.value}, duration {r.duration_s:.4f} s, certified={r.certified}")
print("limit sources:", r.metrics["limit_sources"])
for name, b in r.metrics["baselines"].items():
    print(f"  {name:22s} duration {b['duration_s']:.4f} s ({b['duration_vs_polynomial']:.4f} x ours), "
          f"certified={b['certified']}, own computation {1e3 * b['compute_s']:.2f} ms")
    print(f"  {'':22s} {b['violations'][0] if b['violations'] else 'no violation'}")
assert r.certified

# %% [markdown]
# ## Torque against its limit, per joint
#
# The torque is Pinocchio's RNEA on the exact composed motion `q(t) = p(s(t))`, sampled every 0.5 ms here (the certificate samples every 1 ms). The dashed lines are the datasheet's limits (87 N m for joints 1-4, 12 N m for joints 5-7).

# %%
robot = load_named("panda")
dyn = robot.dynamics()
tr = r.trajectory
t = np.arange(tr.t0, tr.tf, 5e-4)
q, qd, qdd = (tr.sample(t, k) for k in range(3))
tau = dyn.rne(q, qd, qdd)
limit = np.asarray(case.limits.torque, float)
fig, axes = plt.subplots(7, 1, figsize=(8, 11), sharex=True)
for j, ax in enumerate(axes):
    ax.plot(t, tau[:, j], lw=1.2)
    ax.axhline(limit[j], ls="--", c="r", lw=0.8)
    ax.axhline(-limit[j], ls="--", c="r", lw=0.8)
    ax.set_ylabel(f"{robot.joint_names[j].replace('panda_', '')}\n[N m]", fontsize=8)
axes[-1].set_xlabel("t [s]")
fig.suptitle(f"Panda path_torque: joint torque vs the datasheet's limits (duration {r.duration_s:.3f} s)")
fig.tight_layout()
plt.show()
chk = r.verification.sampled[0]
print("peak |tau| / limit per joint (certificate, 1 ms samples):", np.round(chk.ratio, 4).tolist())
print("peak |tau| / limit per joint (this plot, 0.5 ms samples): ",
      np.round(np.abs(tau).max(axis=0) / limit, 4).tolist())
assert np.all(np.abs(np.abs(tau).max(axis=0) / limit - chk.ratio) < 5e-3)

# %% [markdown]
# ## Which limit binds where
#
# Along the path, each instant's tightest limit (velocity, acceleration or torque, as a fraction of its bound): a time-optimal law rides one of them at every instant.

# %%
ratios = {"velocity": np.abs(qd) / np.asarray(r.limits.velocity), "acceleration": np.abs(qdd) / np.asarray(r.limits.acceleration),
          "torque": np.abs(tau) / limit}
tight = np.stack([v.max(axis=1) for v in ratios.values()])
fig, ax = plt.subplots(figsize=(8, 3))
for name, row in zip(ratios, tight):
    ax.plot(t, row, label=name, lw=1)
ax.set_ylim(0, 1.05); ax.set_xlabel("t [s]"); ax.set_ylabel("max over joints of |x| / limit"); ax.legend(loc="lower right")
fig.tight_layout()
plt.show()
print("share of time each limit is the tightest:",
      {k: round(float(np.mean(np.argmax(tight, axis=0) == i)), 3) for i, k in enumerate(ratios)})

# %% [markdown]
# At the datasheet's torques the Panda's torque does not bind on this path (joint 2 peaks at about two thirds of its 87 N m): acceleration does. `problems/panda_path.yaml` follows the same path with joints 2 and 4 lowered to 55 and 40 N m (our choice), and then torque binds:

# %%
low = ot.solve(ot.load_spec("problems/panda_path.yaml").case("panda_torque"))
chk_low = low.verification.sampled[0]
print(f"panda_path/panda_torque: duration {low.duration_s:.4f} s (datasheet torques: {r.duration_s:.4f} s), "
      f"certified={low.certified}, torque peak / limit {np.round(chk_low.ratio, 4).tolist()}")
assert low.certified and chk_low.ratio.max() > 0.999 and low.duration_s > r.duration_s

# %% [markdown]
# ## The same with a UR5
#
# `problems/ur5.yaml`: the datasheet's joint speed (180 deg/s) and the joints' rated torques (150 N m, 28 N m); the datasheet gives no acceleration or jerk limit, so 8 rad/s² and 400 rad/s³ are our choice (stated in the spec).

# %%
ur = ot.solve(ot.load_spec("problems/ur5.yaml").case("path_torque"))
print(f"UR5 {ur.name}: duration {ur.duration_s:.4f} s, certified={ur.certified}, "
      f"torque peak / limit {np.round(ur.verification.sampled[0].ratio, 3).tolist()}")
for name, b in ur.metrics["baselines"].items():
    print(f"  {name:22s} duration {b['duration_s']:.4f} s, certified={b['certified']}")
assert ur.certified
