# Paper 004 (lightweight manipulator, §3 and §5): real-time replanning A -> B -> C -> D with
# minimum-bending cubic Bezier curves (position) and spherical Bezier curves (orientation),
# poses of Table 2 and velocities of Table 3; then the two active-compliance experiments of §5.2.
#
# Choices the paper does not state (see docs/reproduction/004.md):
# - k_min = 0.35 s: B->C has V_B = -V_C, so eq. (3) gives k = 0 and the clamp (eq. 5) decides
#   the curve; with k = 0.1 s no time law exists within 2 m/s^2 (the end curvature needs
#   ~ 0.155/k^2 m/s^2), 0.35 s gives a margin.
# - Cartesian limits 1 m/s and 2 m/s^2 per axis (the arm's 5 m/s of Table 1 is a peak value).
# - Angular limits 1 rad/s, 2 rad/s^2; deceleration angles of eq. (8) with 2 rad/s^2 and
#   10 rad/s^3; alpha = 5 (alpha = 1 gives handles of 0.028 rad: no orientation time law
#   within the angular limits exists on A->B; alpha = 3 fails on B->C).
name: lightweight_arm_bezier
description: "Paper 004: Bezier replanning A-B-C-D (Tables 2-3) and active compliance (§5.2)."
reproduction: docs/reproduction/004.md   # where every difference from the paper is explained
cases:
  - name: replan_ABCD
    kind: bezier_replan
    description: "closed-form k (eq. 3, 5), natural Bezier timing where it fits the limits"
    k_min: 0.35
    limits: &lim {velocity: 1.0, acceleration: 2.0}
    angular: &ang {max_speed: 1.0, max_acceleration: 2.0, max_deceleration: 2.0, max_jerk: 10.0, alpha: 5.0}
    waypoints: &wps
      - {name: A, xyz: [0.3433, -0.226, 0.1583], rpy: [-2.121, 1.495, 2.527]}
      - {name: B, xyz: [0.3433, 0.1718, 0.1583], rpy: [-0.061, 1.112, -1.712], velocity: [0, 0.2, 0], omega: [-0.2, 0, 0]}
      - {name: C, xyz: [0.3433, 0.1721, 0.3905], rpy: [-2.958, 1.108, 1.704], velocity: [0, -0.2, 0], omega: [0, 0.2, 0]}
      - {name: D, xyz: [0.3433, -0.1239, 0.3905], rpy: [-2.121, 1.492, 2.527]}
  - name: replan_ABCD_toppra
    kind: bezier_replan
    description: "same curves, time-optimal TOPP-RA time law under the same limits"
    time_law: toppra
    k_min: 0.35
    limits: *lim
    angular: *ang
    waypoints: *wps
  - name: replan_ABCD_qp
    kind: bezier_replan
    method: bezier_qp
    description: "k from the CVXPY/Clarabel QP (must equal the closed form)"
    k_min: 0.35
    limits: *lim
    angular: *ang
    waypoints: *wps
  - name: replan_ABCD_two_k
    kind: bezier_replan
    method: bezier_qp
    handles: two
    description: "separate kA, kB (not in the paper), k >= k_min"
    k_min: 0.35
    limits: *lim
    angular: *ang
    waypoints: *wps
  # Jerk-limited closed-form time law (beyond the paper: it states no jerk limit), same
  # curves as replan_ABCD plus 10 m/s^3 per axis; angular max_acceleration/max_jerk bound
  # |dw/dt| and |d2w/dt2| (norms). v, a and j hold exactly inside every segment; NOT certified
  # as a whole: the paper's curves are only C1 at a target the motion passes through, so the
  # acceleration jumps there (an impulse of jerk; docs/reproduction/004.md section 5b).
  - name: replan_ABCD_jerk
    kind: bezier_replan
    description: "closed-form k, jerk-limited double-S law on the path (v, a, j per axis)"
    time_law: jerk
    known_limitation: "the paper's curves are only C1 at a target the motion passes through: the acceleration jumps there (an impulse of jerk), so the jerk limit holds inside every segment but not across B and C"
    k_min: 0.35
    limits: &limj {velocity: 1.0, acceleration: 2.0, jerk: 10.0}
    angular: *ang
    waypoints: *wps
  - name: random_targets_jerk
    kind: bezier_replan
    description: "six random targets (seeded, moving through the inner four), jerk-limited law"
    time_law: jerk
    known_limitation: "the paper's curves are only C1 at a target the motion passes through: the acceleration jumps at the four inner targets (an impulse of jerk), so the jerk limit holds inside every segment only"
    k_min: 0.35
    limits: *limj
    angular: *ang
    waypoints:
      - {name: R0, xyz: [0.3396, 0.1304, 0.1685], rpy: [-0.8346, 0.9395, 0.1279]}
      - {name: R1, xyz: [0.6690, -0.2848, 0.4428], rpy: [0.3452, 0.2504, 0.2752], velocity: [0.0013, 0.0011, -0.0511], omega: [0.1257, -0.0411, -0.0099]}
      - {name: R2, xyz: [0.4650, 0.0297, 0.2326], rpy: [0.7606, -0.2068, 0.7470], velocity: [0.0589, 0.0005, -0.0340], omega: [0.0224, -0.0476, -0.0002]}
      - {name: R3, xyz: [0.2144, -0.0632, 0.4216], rpy: [0.4005, -0.5715, -0.5510], velocity: [-0.1143, -0.1125, -0.0278], omega: [0.0246, -0.0375, 0.0735]}
      - {name: R4, xyz: [0.6649, 0.2646, 0.5595], rpy: [0.4401, 0.3031, 0.1485], velocity: [-0.0649, -0.1312, -0.0716], omega: [-0.0865, 0.1020, -0.0858]}
      - {name: R5, xyz: [0.5522, 0.1262, 0.0933], rpy: [-0.4953, 0.3438, 0.3707]}
  # §5.2, fig. 13: a line with X and Y displacement meets a foam obstacle (spring wall) in Y.
  - name: compliance_obstacle
    kind: compliance_sim
    description: "F_min = 2.5 N; the arm stops and backs off in Y, keeps following X"
    line_from: [0.30, -0.10, 0.30]
    line_to: [0.50, 0.20, 0.30]
    t_start: 0.5
    move_time: 3.0
    duration: 5.0
    wall: {axis: y, position: 0.05, side: above, stiffness: 1000.0, damping: 5.0}
    admittance: &adm {f_min: 2.5, k_hi: 150.0, k_lo: 50.0, f_sat: 20.0, tau_b: 0.5, v_max: 0.3, a_max: 1.5}
  # §5.2, fig. 14: moving along -Z, pushed along +Z by an operator from 2.4 s to 3.6 s.
  - name: compliance_push
    kind: compliance_sim
    description: "operator push 15 N along +Z for 2.4-3.6 s; yields, then catches up"
    line_from: [0.40, 0.00, 0.50]
    line_to: [0.40, 0.00, 0.20]
    t_start: 0.5
    move_time: 6.0
    duration: 8.0
    push: {axis: z, force: 15.0, t_on: 2.4, t_off: 3.6, ramp: 0.1}
    admittance: *adm
