# Paper 000 (power cable robot, improved polynomial interpolation): minimum motion time with
# no overshoot and global state constraints, §3-§4 and §6.
#
# Limits that the paper does not give are OUR documented choices (see docs/reproduction/000.md):
# - paper_case: v_max = 3 rad/s, a_max = 4 rad/s^2 for the §6.1 rotation joint (above its
#   boundary states |vf| = 2.3 rad/s, |af| = 1.22 rad/s^2; without limits the minimum time is 0).
# - dual_manipulator: rotary joints 0.2 rad/s, 0.1 rad/s^2; prismatic joints 10 mm/s, 5 mm/s^2
#   (a slow live-line field robot). Position limits are eq. (14).
# Postures (ours, documented): initial = both arms at ~45 deg (pi/4) with short strokes,
# already moving toward the operation posture at a small speed (the hand-over from the
# previous motion: with rest-to-rest states a quintic can never overshoot, so the paper's
# Table 1 overshoot implies nonzero boundary velocities); operation posture = arms raised,
# strokes extended, arriving at rest (vf = af = 0) to clamp.
name: power_cable_min_time
description: "Paper 000: minimum-time no-overshoot boundary polynomials, windows, baselines."
reproduction: docs/reproduction/000.md   # where every difference from the paper is explained
cases:
  - name: paper_case
    kind: min_time_p2p
    description: "§6.1 joint, minimum time under v/a limits, no overshoot (IPOPT, certified)."
    paper: {no_overshoot_window_hi: 0.51355}
    joints: [theta]
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    limits: &paper_lim {velocity: 3.0, acceleration: 4.0}
    baselines: [ruckig, toppra]
  - name: paper_case_fast
    kind: min_time_p2p
    method: min_time_fast
    description: "Same as paper_case with the exact fast path (no NLP)."
    joints: [theta]
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    limits: *paper_lim
  - name: paper_fig8a_tm_1s
    kind: fixed_time_p2p
    description: "Fig. 8a: the plain quintic at tm = 1 s (the paper reports overshoot here)."
    joints: [theta]
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    tm: 1.0
  - name: endpoint_shift
    kind: fixed_time_p2p
    description: "Fig. 6-7: the same motion on [0, 5] s and [1.5, 6.5] s, identical in normalized time."
    joints: [theta]
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    tm: 5.0
    t0: 0.0
    shift_t0: 1.5
  - name: overshoot_sweep
    kind: overshoot_sweep
    description: "Overshoot (%) and monotonicity of the §6.1 quintic vs tm; the exact window shaded."
    joints: [theta]
    start: [[1.0, 0.5, 0.52]]
    end: [[6.4, 2.3, 1.22]]
    tm_range: [0.1, 100.0]
    points: 300
    show_tm: 20.0
  - name: dual_manipulator
    kind: min_time_p2p
    description: "Both manipulators, synchronized per manipulator, eq. (14) limits, min time, no overshoot."
    joints: [theta1, d1, d2, theta2, d3, d4, d5]
    units: [rad, mm, mm, rad, mm, mm, mm]
    groups: [[theta1, d1, d2], [theta2, d3, d4, d5]]
    start: &dual_start
      - [0.7853982, 0.05, 0.0]
      - [20.0, 3.0, 0.0]
      - [10.0, 2.0, 0.0]
      - [0.7853982, 0.05, 0.0]
      - [30.0, 3.0, 0.0]
      - [20.0, 3.0, 0.0]
      - [15.0, 2.0, 0.0]
    end: &dual_end
      - [1.5, 0.0, 0.0]
      - [120.0, 0.0, 0.0]
      - [80.0, 0.0, 0.0]
      - [1.6, 0.0, 0.0]
      - [180.0, 0.0, 0.0]
      - [150.0, 0.0, 0.0]
      - [120.0, 0.0, 0.0]
    limits: &dual_lim
      position: [[0.0, 3.14159265], [0.0, 150.0], [0.0, 91.0], [0.0, 3.14159265], [0.0, 212.0], [0.0, 170.0], [0.0, 150.0]]
      velocity: [0.2, 10.0, 10.0, 0.2, 10.0, 10.0, 10.0]
      acceleration: [0.1, 5.0, 5.0, 0.1, 5.0, 5.0, 5.0]
    baselines: [ruckig, toppra]
  - name: dual_manipulator_plain_quintic
    kind: fixed_time_p2p
    description: "Table 1 style: the same motion as a plain quintic with an arbitrary tm = 60 s (both arms)."
    joints: [theta1, d1, d2, theta2, d3, d4, d5]
    units: [rad, mm, mm, rad, mm, mm, mm]
    start: *dual_start
    end: *dual_end
    tm: 60.0
    limits:
      velocity: [0.2, 10.0, 10.0, 0.2, 10.0, 10.0, 10.0]
      acceleration: [0.1, 5.0, 5.0, 0.1, 5.0, 5.0, 5.0]
  # --- mixing_control (paper 000 §5; owner: mixing-control work, docs/reproduction/000_mixing.md)
  # Manipulator 1 of dual_manipulator (same states and limits), tracked by PV / PA / PVA mixing
  # control on the documented (theta1, d1, d2) arm of optitraj/robots/power_cable.py.
  - name: mixing_control
    kind: mixing_control
    description: "§5: PV / PA / PVA mixing control tracking manipulator 1's min-time motion (nominal, initial error, +20 % payload)."
    joints: [theta1, d1, d2]
    units: [rad, mm, mm]
    start: [[0.7853982, 0.05, 0.0], [20.0, 3.0, 0.0], [10.0, 2.0, 0.0]]
    end: [[1.5, 0.0, 0.0], [120.0, 0.0, 0.0], [80.0, 0.0, 0.0]]
    limits:
      position: [[0.0, 3.14159265], [0.0, 150.0], [0.0, 91.0]]
      velocity: [0.2, 10.0, 10.0]
      acceleration: [0.1, 5.0, 5.0]
    variants: [pv, pa, pva]
    bandwidth: 10.0
    pva_x: 2.0
    initial_error: [0.01, 2.0, -2.0]
    payload_factor: 1.2
