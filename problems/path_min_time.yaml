# Time-optimal path following (TOPP-RA's problem) with and without a jerk limit, certified
# exactly: only the time law s(t) is planned, q(t) = p(s(t)) follows the geometric path with
# zero deviation by construction, and the certificate checks v/a/j over continuous time.
#
# - seven_dof_*: a cubic spline through 7-joint waypoints over the normalized chord length,
#   exactly the path TOPP-RA's SplineInterpolator builds (scipy CubicSpline, not-a-knot).
#   Velocity limits of a Franka Panda; acceleration 4 rad/s^2 and jerk 20 rad/s^3 on every
#   joint are our documented choice (well below the datasheet, so that they shape the motion).
#   The no-jerk case also runs TOPP-RA on the same path and limits (metrics.baselines).
# - bezier_BC_jerk: paper 004's B -> C position curve (Tables 2-3, k = 0.35 s, the curve of
#   problems/lightweight_arm_bezier.yaml) under 1 m/s, 2 m/s^2 and a 10 m/s^3 jerk limit (our
#   choice); the path speed at both ends gives the paper's 0.2 m/s at B and C
#   (|dP/ds| = 3 k 0.2 = 0.21 m, so ds/dt = 0.2 / 0.21).
# - puma560_torque: a PUMA560 joint path (4 waypoints) under velocity, acceleration AND joint
#   torque limits; torque from our own recursive Newton-Euler with Corke's PUMA560 dynamic
#   parameters (those of roboticstoolbox-python's rtb.models.DH.Puma560(), armature inertia
#   included, no friction). The v/a/torque values are our choice, low enough that torque binds
#   on joints 1 and 2 at the optimum (the torque ratio there is 1 - 1e-6); position limits are
#   Corke's (Wang & Chen 1991). Torque is certified by sampled inverse dynamics (every 1 ms),
#   the other limits exactly. TOPP-RA runs on the same path with JointTorqueConstraint on the
#   same inverse dynamics. puma560_torque_jerk: the same path and limits plus a jerk limit
#   (our choice), solved by the jerk-limited NLP with the torque at its collocation points.
# - door_bspline_*: paper 001's door-type pick-and-place pose path (x, y, z, alpha, beta, gamma
#   of the 6-RSS platform; m and rad) as a B-spline: the quintic through the five key poses of
#   problems/parallel_robot_door.yaml case k5_no_opt (T1 = 0.06 s, T2 = 0.065 s, knots at
#   t_i / T, zero end derivatives), control points from optitraj.curves.bspline.interpolate
#   (10 significant digits). Only the time law along this fixed path is re-planned, under
#   pose-space limits of our choice (2 m/s, 40 m/s^2, 1000 m/s^3 on x, y, z; 20 rad/s,
#   400 rad/s^2, 1e4 rad/s^3 on the angles): not the paper's joint-space limits of eq. 19.
name: path_min_time
description: "Time-optimal path following with and without jerk limits, certified exactly; TOPP-RA on the same path."
cases:
  - name: seven_dof_no_jerk
    kind: path_min_time
    positions: &wps
      - [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
      - [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9]
      - [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6]
      - [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2]
      - [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2]
      - [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]
    limits:
      position: &panda_pos [[-2.8973, 2.8973], [-1.7628, 1.7628], [-2.8973, 2.8973], [-3.0718, -0.0698],
                            [-2.8973, 2.8973], [-0.0175, 3.7525], [-2.8973, 2.8973]]
      velocity: &panda_vel [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: 4.0
    baselines: [toppra_path_min_time]
  - name: seven_dof_jerk
    kind: path_min_time
    positions: *wps
    limits:
      position: *panda_pos
      velocity: *panda_vel
      acceleration: 4.0
      jerk: 20.0
  - name: bezier_BC_jerk
    kind: path_min_time
    units: m
    bezier:
      - [0.3433, 0.1718, 0.1583]
      - [0.3433, 0.2418, 0.1583]
      - [0.3433, 0.2421, 0.3905]
      - [0.3433, 0.1721, 0.3905]
    start_path_velocity: 0.952381
    end_path_velocity: 0.952381
    limits: {velocity: 1.0, acceleration: 2.0, jerk: 10.0}
  - name: puma560_torque
    kind: path_min_time
    robot: puma560
    positions: &puma_path
      - [0.0, 0.6, -2.6, 0.0, 0.4, 0.0]
      - [0.6, 0.9, -2.2, 0.5, 0.8, 0.6]
      - [1.2, 0.5, -2.8, 1.0, 0.3, 1.2]
      - [1.8, 0.7, -2.4, 0.6, 0.6, 0.6]
    limits: &puma_limits
      position: [[-2.7925, 2.7925], [-0.7854, 3.927], [-3.927, 0.7854], [-1.9199, 2.9671],
                 [-1.7453, 1.7453], [-4.6426, 4.6426]]
      velocity: [2.5, 2.5, 2.5, 5.0, 5.0, 5.0]
      acceleration: [20.0, 20.0, 20.0, 40.0, 40.0, 40.0]
      torque: [40.0, 80.0, 30.0, 5.0, 5.0, 5.0]
    torque_check_resolution_s: 0.001
    baselines: [toppra_path_min_time]
  - name: puma560_torque_jerk
    kind: path_min_time
    robot: puma560
    positions: *puma_path
    limits:
      <<: *puma_limits
      jerk: [200.0, 200.0, 200.0, 800.0, 800.0, 800.0]
  - name: door_bspline_no_jerk
    kind: path_min_time
    units: m
    joints: [x, y, z, alpha, beta, gamma]
    bspline: &door
      degree: 5
      knots: [0, 0, 0, 0, 0, 0, 0.24, 0.5, 0.76, 1, 1, 1, 1, 1, 1]
      control_points:
        - [-0.35, 0.0, -1.0, -0.3490658504, 0.436332313, -0.0872664626]
        - [-0.35, 0.0, -1.0, -0.3490658504, 0.436332313, -0.0872664626]
        - [-0.35, 0.0, -1.0, -0.3490658504, 0.436332313, -0.0872664626]
        - [-0.4564044743, 0.0, -0.9670014897, 0.7386190005, -1.057070287, -1.494116336]
        - [1.023507195e-16, 0.0, -0.9821262174, -0.1856813408, 0.2933673816, 2.071346504]
        - [0.4564044743, 0.0, -0.9670014897, -1.082177227, -0.8294632393, -1.380329008]
        - [0.35, 0.0, -1.0, 0.1745329252, 0.0872664626, 0.3490658504]
        - [0.35, 0.0, -1.0, 0.1745329252, 0.0872664626, 0.3490658504]
        - [0.35, 0.0, -1.0, 0.1745329252, 0.0872664626, 0.3490658504]
    limits: &door_va
      velocity: [2.0, 2.0, 2.0, 20.0, 20.0, 20.0]
      acceleration: [40.0, 40.0, 40.0, 400.0, 400.0, 400.0]
    baselines: [toppra_path_min_time]
  - name: door_bspline_jerk
    kind: path_min_time
    units: m
    joints: [x, y, z, alpha, beta, gamma]
    bspline: *door
    pieces_per_segment: 2  # see docs/path_timing.md: with 3, IPOPT's outcome here hinges on 1e-16 in a control point
    limits:
      <<: *door_va
      jerk: [1000.0, 1000.0, 1000.0, 10000.0, 10000.0, 10000.0]
