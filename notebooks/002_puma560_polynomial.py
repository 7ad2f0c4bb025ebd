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
# # Paper 002 — PUMA560 polynomial interpolation
#
# Cubic, quintic, septic and mixed (5-7-5, 5-3-5) profiles through the path points of Table 2, exact peaks (Table 3), and the Cartesian quintic-vs-septic comparison (Table 5). Paper numbers are printed beside ours; see docs/reproduction/002.md for why they differ.

# %%
import os, pathlib
# run from the repository root whether started in notebooks/ or at the top
if pathlib.Path.cwd().name == "notebooks":
    os.chdir("..")
import numpy as np
import matplotlib.pyplot as plt  # inline in Jupyter; figures are kept in executed notebooks
import optitraj as ot

# %%
spec = ot.load_spec("problems/puma560_polynomial_joint.yaml")
results = {r.name: r for r in ot.solve(spec)}
paper = {"cubic": (0.6525, 1.3037), "quintic": (0.8156, 1.2528), "septic": (0.9516, 1.6303)}
print(f"{'profile':10s} {'v paper':>8s} {'v exact':>9s} {'a paper':>8s} {'a exact':>9s} certified")
for name, r in results.items():
    pv, pa = paper.get(name, (float('nan'), float('nan')))
    pk = r.verification.peaks
    print(f"{name:10s} {pv:8.4f} {pk['velocity'][0]:9.6f} {pa:8.4f} {pk['acceleration'][0]:9.6f} {r.certified}")
    assert r.certified

# %%
fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
t = np.linspace(0, 10, 2001)
for name, r in results.items():
    for k, ax in enumerate(axes):
        ax.plot(t, r.trajectory.sample(t, k)[:, 0], label=name)
for ax, lab in zip(axes, ["angle [rad]", "velocity [rad/s]", "acceleration [rad/s²]"]):
    ax.set_ylabel(lab); ax.grid(alpha=0.3)
axes[0].legend(); axes[-1].set_xlabel("time [s]")
fig.suptitle("Figures 3-5, 14-15: joint-space interpolation"); fig.tight_layout()

# %% [markdown]
# ## Table 5 — Cartesian space (our poses E and F; the paper does not give its own)

# %%
cart = {r.name: r for r in ot.solve("problems/puma560_polynomial_cartesian.yaml")}
paper5 = {"quintic": (0.2130, 0.0656), "septic": (0.2485, 0.0853)}
for name, r in cart.items():
    m = r.metrics
    print(f"{name:8s} mean max|v| paper {paper5[name][0]:.4f} ours {m['mean_peak_velocity']:.4f}   "
          f"mean max|a| paper {paper5[name][1]:.4f} ours {m['mean_peak_acceleration']:.4f}   "
          f"certified ({r.verification.method} @ {r.verification.resolution:.3g} s): {r.certified}")
q, s = cart["quintic"].metrics, cart["septic"].metrics
print(f"quintic lower than septic by {100*(1-q['mean_peak_velocity']/s['mean_peak_velocity']):.1f} % (v), "
      f"{100*(1-q['mean_peak_acceleration']/s['mean_peak_acceleration']):.1f} % (a); paper: 14 % / 23 %")
assert q["mean_peak_velocity"] < s["mean_peak_velocity"]
