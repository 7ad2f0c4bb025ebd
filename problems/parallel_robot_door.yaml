# Paper 001 (6-DOF 6-RSS high-speed parallel robot, B-spline door-type pick-and-place).
# Geometry (ours; the paper gives none), see optitraj/robots/rss_parallel.py: a = 0.35 m,
# b = 0.20 m, l1 = 0.35 m, l2 = 1.10 m, motors at 120k +- 5 deg, platform joints at
# 120k +- 55 deg; masses: platform 1.5 kg + load 0.5 kg, I_A = I_arm + n^2 I_gear = 0.03 +
# 10^2 * 2e-4 kg m^2, arm 1.0 kg (centre 0.15 m), slave arm 0.4 kg.
# Path (Table 3 as printed): b_a = 0.7 m, h_a = 0.025 m, T_total = 0.25 s, bottom at z0 = -1.0 m;
# p1/p5 10 mm below the top (our choice of blend) with Table 4's rotations; the no-rotation
# cases at the end use a blend chosen from a sweep (see there).
# Limits (eq. 19, ours): v <= 31.4 rad/s (3000 rpm / 10), a <= 2000 rad/s^2, tau <= 400 N m,
# joints in [-80, 110] deg, |alpha|,|beta|,|gamma| <= 40 deg (the paper's +-30 deg is already
# exceeded by its own no-opt septic spline: -35.2 deg, see docs/reproduction/001.md).
name: parallel_robot_door
description: "Paper 001 Tables 5-8: 5/7-degree B-spline door path, jerk/deformation allocation."
reproduction: docs/reproduction/001.md   # where every difference from the paper is explained
cases:
  # paper: blocks hold T1/T2, kappa_dz and CHANGES against no-opt (those of Tables 6-7 derived
  # from the printed maxima, e.g. Table 6 k5 jerk 1.12e7 / 1.63e7 - 1 = -31.3 %), never absolute
  # v/a/j/torque: the robots differ (the paper's no-opt max jerk 1.63e7 deg/s^3 is above every
  # geometry of benchmarks/door_geometry_scan.py), see docs/reproduction/001.md.
  - {name: k5_no_opt, kind: door_bspline, degree: 5, objective: none}
  - {name: k7_no_opt, kind: door_bspline, degree: 7, objective: none}
  - {name: k3_no_opt, kind: door_bspline, degree: 3, objective: none}
  - {name: k5_min_jerk, kind: door_bspline, degree: 5, objective: min_jerk,
     paper: {T1_s: 0.028, T2_s: 0.097, max_j_change_pct: -66.4, max_tau_change_pct: -36.4, kappa_dz_mm: 11.4}}
  - {name: k7_min_jerk, kind: door_bspline, degree: 7, objective: min_jerk,
     paper: {T1_s: 0.028, T2_s: 0.097, max_j_change_pct: -77.3, max_tau_change_pct: -37.6, kappa_dz_mm: 11.9}}
  - {name: k5_min_jerk_free, kind: door_bspline, degree: 5, objective: min_jerk, allocation: free}
  - {name: k5_min_deformation, kind: door_bspline, degree: 5, objective: min_deformation,
     paper: {T1_s: 0.054, T2_s: 0.071, max_j_change_pct: -31.3, max_tau_change_pct: -20.1}}
  - {name: k7_min_deformation, kind: door_bspline, degree: 7, objective: min_deformation,
     paper: {max_j_change_pct: 31.0, max_tau_change_pct: 28.6}}
  - {name: k5_comprehensive, kind: door_bspline, degree: 5, objective: comprehensive, xi_def: 1.0e+5,
     paper: {T1_s: 0.029, T2_s: 0.096, max_j_change_pct: -69.8, max_tau_change_pct: -62.9, kappa_dz_mm: 10}}
  - {name: k7_comprehensive, kind: door_bspline, degree: 7, objective: comprehensive, xi_def: 1.0e+5,
     paper: {max_j_change_pct: -78.7, max_tau_change_pct: -61.2, kappa_dz_mm: 10}}
  # Table 8: the sweep; the returned trajectory is the paper's chosen xi (6e5 for k5, 5e5 k7),
  # whose reductions vs no_opt the paper reports as -69.4 % / -72.3 % jerk, -51.4 / -38.9 % torque.
  - {name: k5_xi_sweep, kind: door_bspline, degree: 5, objective: comprehensive, xi_report: 6.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     paper: {max_j_change_pct: -69.4, max_tau_change_pct: -51.4, kappa_dz_mm: 2.4}}
  - {name: k7_xi_sweep, kind: door_bspline, degree: 7, objective: comprehensive, xi_report: 5.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     paper: {max_j_change_pct: -72.3, max_tau_change_pct: -38.9, kappa_dz_mm: 2.9}}
  - {name: k5_joint_space, kind: door_bspline, degree: 5, space: joint}
  - {name: k7_joint_space, kind: door_bspline, degree: 7, space: joint}
  # Baseline: TOPP-RA on the k5 no-opt operating-space path with the same joint v/a limits.
  # (The septic path's 3-fold zero derivative at the ends makes TOPP-RA report 'not
  # controllable', so only the quintic path is used.)
  - {name: k5_toppra, kind: door_bspline, method: bspline_toppra, degree: 5}
  # The no-rotation reading (docs/reproduction/001.md): Table 4 set to 0 and p1/p5 20 mm below
  # the top (5 mm above p0/p6). The blend is not given by the paper; 20 mm is CHOSEN from the
  # blend sweep (benchmarks/door_blend_sweep.py, 5-24 mm) as the swept value whose min-jerk T1
  # is closest to the paper's T1 = 0.028 s for k5 and k7 together: a geometric parameter
  # calibrated to the paper's optimal time only, never to a jerk or torque number.
  # metrics.*_change_pct compare with the no-opt allocation (T1, T2) of the same path/degree.
  - {name: k5_no_opt_no_rotation, kind: door_bspline, degree: 5,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k5_min_jerk_no_rotation, kind: door_bspline, degree: 5, objective: min_jerk,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]},
     paper: {T1_s: 0.028, T2_s: 0.097, max_j_change_pct: -66.4, max_tau_change_pct: -36.4, kappa_dz_mm: 11.4}}
  - {name: k7_no_opt_no_rotation, kind: door_bspline, degree: 7,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k7_min_jerk_no_rotation, kind: door_bspline, degree: 7, objective: min_jerk,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]},
     paper: {T1_s: 0.028, T2_s: 0.097, max_j_change_pct: -77.3, max_tau_change_pct: -37.6, kappa_dz_mm: 11.9}}
  # Tables 6 and 8 under the same reading (kappa_def as in use: see docs, "kappa_def readings").
  - {name: k5_min_deformation_no_rotation, kind: door_bspline, degree: 5, objective: min_deformation,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]},
     paper: {T1_s: 0.054, T2_s: 0.071, max_j_change_pct: -31.3, max_tau_change_pct: -20.1}}
  - {name: k7_min_deformation_no_rotation, kind: door_bspline, degree: 7, objective: min_deformation,
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]}}
  - {name: k5_xi_sweep_no_rotation, kind: door_bspline, degree: 5, objective: comprehensive, xi_report: 6.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]},
     paper: {max_j_change_pct: -69.4, max_tau_change_pct: -51.4, kappa_dz_mm: 2.4}}
  - {name: k7_xi_sweep_no_rotation, kind: door_bspline, degree: 7, objective: comprehensive, xi_report: 5.0e+5,
     xi_def: [1.0e+5, 2.0e+5, 3.0e+5, 4.0e+5, 5.0e+5, 6.0e+5, 7.0e+5, 8.0e+5, 9.0e+5, 1.0e+6],
     path: {blend: 0.02, rotations_deg: [[0, 0, 0, 0, 0], [0, 0, 0, 0, 0], [0, 0, 0, 0, 0]]},
     paper: {max_j_change_pct: -72.3, max_tau_change_pct: -38.9, kappa_dz_mm: 2.9}}
