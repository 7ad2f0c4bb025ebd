# A Franka Emika Panda (FER) at its datasheet limits: path following, waypoints and
# point-to-point motion, each beside TOPP-RA / Ruckig / COPP on the same inputs.
#
# - Robot: example-robot-data's panda.urdf (Pinocchio's RNEA: rigid links, no friction, no rotor
#   inertia); the arm's seven joints, the two finger joints held closed. Position limits come
#   from the URDF (result.metrics.limit_sources says which value came from where).
# - Limits: the FER datasheet, per joint: velocity 2.175 x4, 2.61 x3 rad/s; acceleration 15,
#   7.5, 10, 12.5, 15, 20, 20 rad/s^2; jerk 7500, 3750, 5000, 6250, 7500, 10000, 10000 rad/s^3;
#   torque 87 x4, 12 x3 N m. The datasheet's torque rate (1000 N m/s) is NOT enforced: no
#   planner here models dtau/dt.
# - Certificates: velocity, acceleration, jerk and position exactly over continuous time;
#   torque on samples (every 1 ms, Pinocchio's RNEA). path_min_time plans with the torque rows;
#   the waypoint and point-to-point planners do not model torque, so for them the sampled torque
#   check says whether the motion is within the robot's efforts.
# - Baselines: TOPP-RA and COPP (TOPP2-RA without jerk, TOPP3-SOCP with a station before each
#   knot) on the same spline path and grid; Ruckig (community) state to state; each reported
#   in the case's metrics.baselines and certified by the same check.
# - The waypoints are our choice (inside the URDF's position limits); so are the poses of the
#   Cartesian case (the frame panda_hand, reached by Pinocchio IK from q_seed).
name: franka_panda
description: "Franka Panda at its datasheet limits: path with torque (+ jerk), waypoints, point to point, Cartesian poses; TOPP-RA / Ruckig / COPP on the same inputs."
cases:
  - name: path_torque
    kind: path_min_time
    description: "A 10-waypoint joint path under torque limits; TOPP-RA and COPP TOPP2-RA on the same spline and grid."
    robot: {model: panda}
    positions: &path10
      - [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
      - [0.15, -0.5, 0.1, -2.1, 0.1, 1.7, 0.7]
      - [0.3, -0.4, 0.2, -2.0, 0.2, 1.8, 0.6]
      - [0.45, -0.25, 0.25, -1.9, 0.25, 1.9, 0.5]
      - [0.6, -0.1, 0.3, -1.8, 0.3, 2.0, 0.4]
      - [0.75, 0.05, 0.25, -1.7, 0.25, 2.1, 0.3]
      - [0.9, 0.2, 0.2, -1.6, 0.2, 2.2, 0.2]
      - [1.0, 0.3, 0.1, -1.5, 0.1, 2.25, 0.1]
      - [1.1, 0.4, 0.0, -1.4, 0.0, 2.3, 0.0]
      - [1.2, 0.45, -0.1, -1.35, -0.1, 2.3, -0.1]
    limits: &fer_no_jerk
      velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
      torque: [87, 87, 87, 87, 12, 12, 12]
    baselines: [toppra_path_min_time, copp_path_min_time]
  - name: path_torque_jerk
    kind: path_min_time
    description: "The same path's every other waypoint under torque and jerk limits; COPP TOPP3-SOCP beside it."
    robot: {model: panda}
    positions:
      - [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
      - [0.3, -0.4, 0.2, -2.0, 0.2, 1.8, 0.6]
      - [0.6, -0.1, 0.3, -1.8, 0.3, 2.0, 0.4]
      - [0.9, 0.2, 0.2, -1.6, 0.2, 2.2, 0.2]
      - [1.1, 0.4, 0.0, -1.4, 0.0, 2.3, 0.0]
    limits: &fer
      velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
      jerk: [7500, 3750, 5000, 6250, 7500, 10000, 10000]
      torque: [87, 87, 87, 87, 12, 12, 12]
    baselines: [copp_path_jerk]
  - name: waypoints
    kind: waypoints_min_time
    description: "Through 5 waypoints at rest at both ends, jerk-limited (ours: free knots, Bernstein bounds); Ruckig chained (rest at each), TOPP-RA and COPP TOPP3 along a cubic spline through them."
    robot: {model: panda}
    positions:
      - [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
      - [0.4, -0.3, 0.3, -1.9, 0.3, 1.9, 0.4]
      - [0.9, 0.2, 0.2, -1.6, 0.2, 2.2, 0.2]
      - [0.5, 0.0, -0.2, -2.0, -0.3, 1.8, 0.6]
      - [0.0, -0.4, 0.0, -2.4, 0.0, 1.5, 1.0]
    limits: &fer_kin
      velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
      jerk: [7500, 3750, 5000, 6250, 7500, 10000, 10000]
    baselines: [ruckig_chain, toppra_path, copp_waypoints]
  - name: point_to_point
    kind: min_time_p2p
    description: "Rest to rest, jerk-limited: paper 000's single quintic per joint (no overshoot) vs Ruckig's time-optimal profile."
    method: min_time_fast
    robot: {model: panda}
    start: [[0.0], [-0.6], [0.0], [-2.2], [0.0], [1.6], [0.8]]
    end: [[1.0], [0.3], [0.5], [-1.5], [0.4], [2.2], [0.0]]
    limits: *fer_kin
    baselines: [ruckig]
  - name: point_to_point_no_jerk
    kind: min_time_p2p
    description: "The same motion without the jerk limit: TOPP-RA re-times the quintic's path."
    method: min_time_fast
    robot: {model: panda}
    start: [[0.0], [-0.6], [0.0], [-2.2], [0.0], [1.6], [0.8]]
    end: [[1.0], [0.3], [0.5], [-1.5], [0.4], [2.2], [0.0]]
    limits:
      velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
    baselines: [ruckig, toppra]
  - name: cartesian_poses
    kind: waypoints_min_time
    description: "Three hand poses -> Pinocchio IK (damped least squares, from q_seed) -> joint waypoints -> the same planner; Cartesian deviation sampled."
    robot: {model: panda}
    from_poses:
      frame: panda_hand
      q_seed: [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
      poses:
        - {xyz: [0.4, 0.0, 0.5], rpy: [180, 0, 0], rpy_unit: deg}
        - {xyz: [0.5, 0.1, 0.45], rpy: [180, 0, 20], rpy_unit: deg}
        - {xyz: [0.5, 0.25, 0.35], rpy: [180, 10, 45], rpy_unit: deg}
    limits: *fer_kin
