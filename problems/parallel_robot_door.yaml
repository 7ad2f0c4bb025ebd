# Paper 001 (6-DOF 6-RSS high-speed parallel robot, B-spline door-type pick-and-place).
# Geometry (ours; the paper gives none), see optitraj/robots/rss_parallel.py: a = 0.35 m,
# b = 0.20 m, l1 = 0.35 m, l2 = 1.10 m, motors at 120k +- 5 deg, platform joints at
# 120k +- 55 deg; masses: platform 1.5 kg + load 0.5 kg, I_A = I_arm + n^2 I_gear = 0.03 +
# 10^2 * 2e-4 kg m^2, arm 1.0 kg (centre 0.15 m), slave arm 0.4 kg.
# Path (Table 3 as printed): b_a = 0.7 m, h_a = 0.025 m, T_total = 0.25 s, bottom at z0 = -1.0 m;
# p1/p5 10 mm below the top (our choice of blend). Rotations: Table 4.
# Limits (eq. 19, ours): v <= 31.4 rad/s (3000 rpm / 10), a <= 2000 rad/s^2, tau <= 400 N m,
# joints in [-80, 110] deg, |alpha|,|beta|,|gamma| <= 40 deg (the paper's +-30 deg is already
# exceeded by its own no-opt septic spline: -35.2 deg, see docs/reproduction/001.md).
name: parallel_robot_door
description: "Paper 001 Tables 5-8: 5/7-degree B-spline door path, jerk/deformation allocation."
cases:
  - {name: k5_no_opt, kind: door_bspline, degree: 5, objective: none,
     paper: {max_v_deg_s: 2760, max_a_deg_s2: 2.32e+5, max_j_deg_s3: 1.63e+7, max_tau_Nm: 97.89}}
  - {name: k7_no_opt, kind: door_bspline, degree: 7, objective: none,
     paper: {max_v_deg_s: 2740, max_a_deg_s2: 1.89e+5, max_j_deg_s3: 1.87e+7, max_tau_Nm: 103.37}}
  - {name: k3_no_opt, kind: door_bspline, degree: 3, objective: none}
  - {name: k5_min_jerk, kind: door_bspline, degree: 5, objective: min_jerk,
     paper: {T1_s: 0.028, T2_s: 0.097, max_v_deg_s: 1730, max_a_deg_s2: 7.76e+4, max_j_deg_s3: 5.48e+6, max_tau_Nm: 35.62,
             max_j_change_pct: -66.4, max_tau_change_pct: -36.4, kappa_dz_mm: 11.4}}
  - {name: k7_min_jerk, kind: door_bspline, degree: 7, objective: min_jerk,
     paper: {T1_s: 0.028, T2_s: 0.097, max_v_deg_s: 1890, max_a_deg_s2: 7.74e+4, max_j_deg_s3: 4.25e+6, max_tau_Nm: 38.84,
             max_j_change_pct: -77.3, max_tau_change_pct: -37.6, kappa_dz_mm: 11.9}}
  - {name: k5_min_jerk_free, kind: door_bspline, degree: 5, objective: min_jerk, allocation: free}
  - {name: k5_min_deformation, kind: door_bspline, degree: 5, objective: min_deformation,
     paper: {T1_s: 0.054, T2_s: 0.071, max_v_deg_s: 2530, max_a_deg_s2: 1.79e+5, max_j_deg_s3: 1.12e+7, max_tau_Nm: 78.19}}
  - {name: k7_min_deformation, kind: door_bspline, degree: 7, objective: min_deformation,
     paper: {max_v_deg_s: 3220, max_a_deg_s2: 3.28e+5, max_j_deg_s3: 2.45e+7, max_tau_Nm: 132.97}}
  - {name: k5_comprehensive, kind: door_bspline, degree: 5, objective: comprehensive, xi_def: 1.0e+5,
     paper: {T1_s: 0.029, T2_s: 0.096, max_v_deg_s: 1750, max_a_deg_s2: 7.80e+4, max_j_deg_s3: 4.93e+6, max_tau_Nm: 36.28, kappa_dz_mm: 10}}
  - {name: k7_comprehensive, kind: door_bspline, degree: 7, objective: comprehensive, xi_def: 1.0e+5,
     paper: {max_v_deg_s: 1930, max_a_deg_s2: 7.81e+4, max_j_deg_s3: 3.98e+6, max_tau_Nm: 40.15, kappa_dz_mm: 10}}
  # Table 8: the sweep; the returned trajectory is the paper's chosen xi (6e+5 for k5, 5e+5 k7),
  # whose reductions vs no_opt the paper reports as -69.4 % / -72.3 % jerk, -51.4 / -38.9 % torque.
  - {name: k5_xi_sweep, kind: door_bspline, degree: 5, objective: comprehensive, xi_report: 6.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     paper: {max_j_change_pct: -69.4, max_tau_change_pct: -51.4, max_j_deg_s3: 4.99e+6, kappa_dz_mm: 2.4}}
  - {name: k7_xi_sweep, kind: door_bspline, degree: 7, objective: comprehensive, xi_report: 5.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     paper: {max_j_change_pct: -72.3, max_tau_change_pct: -38.9, max_j_deg_s3: 5.13e+6, kappa_dz_mm: 2.9}}
  - {name: k5_joint_space, kind: door_bspline, degree: 5, space: joint}
  - {name: k7_joint_space, kind: door_bspline, degree: 7, space: joint}
  # Baseline: TOPP-RA on the k5 no-opt operating-space path with the same joint v/a limits.
  # (The septic path's 3-fold zero derivative at the ends makes TOPP-RA report 'not
  # controllable', so only the quintic path is used.)
  - {name: k5_toppra, kind: door_bspline, method: bspline_toppra, degree: 5}
  # Beyond the paper: the same study without platform rotations (Table 4 -> 0), which shows
  # the paper's direction (shorter T1, less torque, visible z deformation).
  - {name: k5_no_opt_no_rotation, kind: door_bspline, degree: 5,
     path: {rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k5_min_jerk_no_rotation, kind: door_bspline, degree: 5, objective: min_jerk,
     path: {rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k7_no_opt_no_rotation, kind: door_bspline, degree: 7,
     path: {rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k7_min_jerk_no_rotation, kind: door_bspline, degree: 7, objective: min_jerk,
     path: {rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
