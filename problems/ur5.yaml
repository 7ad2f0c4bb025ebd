# A Universal Robots UR5 (CB3) at its datasheet limits: path following with torque (+ jerk),
# waypoints and point-to-point motion, beside TOPP-RA / Ruckig / COPP on the same inputs.
#
# - Robot: example-robot-data's ur5_robot.urdf (Pinocchio's RNEA: rigid links, no friction);
#   its six joints; position limits from the URDF (+-2 pi, the elbow +-pi).
# - Limits: the datasheet's joint speed, 180 deg/s = pi rad/s for every joint (the URDF says
#   3.15 / 3.2 rad/s: the spec's value is used, and limit_sources says so); torque: the joint
#   sizes' rated torques, 150 N m (base, shoulder, elbow) and 28 N m (wrists), the URDF's
#   efforts. The datasheet gives no acceleration or jerk limit: 8 rad/s^2 and 400 rad/s^3 for
#   every joint are OUR choice (a brisk but ordinary industrial setting).
# - Certificates as in franka_panda.yaml: exact for velocity, acceleration, jerk, position;
#   torque on samples every 1 ms. Only path_min_time plans with torque.
name: ur5
description: "UR5 at its datasheet limits: path with torque (+ jerk), waypoints, point to point; TOPP-RA / Ruckig / COPP on the same inputs."
cases:
  - name: path_torque
    kind: path_min_time
    description: "A 6-waypoint joint path under torque limits; TOPP-RA and COPP TOPP2-RA on the same spline and grid."
    robot: {model: ur5}
    positions: &path6
      - [0.0, -1.6, 1.4, -1.4, -1.57, 0.0]
      - [0.3, -1.4, 1.2, -1.3, -1.4, 0.3]
      - [0.7, -1.1, 1.0, -1.5, -1.2, 0.6]
      - [1.1, -0.9, 0.7, -1.6, -1.0, 0.9]
      - [1.4, -1.0, 0.9, -1.4, -1.3, 1.2]
      - [1.6, -1.3, 1.3, -1.2, -1.57, 1.5]
    limits: &ur5_no_jerk
      velocity: 3.14159265
      acceleration: 8
      torque: [150, 150, 150, 28, 28, 28]
    baselines: [toppra_path_min_time, copp_path_min_time]
  - name: path_torque_jerk
    kind: path_min_time
    description: "The same path under torque and jerk limits; COPP TOPP3-SOCP beside it."
    robot: {model: ur5}
    positions: *path6
    limits: &ur5
      velocity: 3.14159265
      acceleration: 8
      jerk: 400
      torque: [150, 150, 150, 28, 28, 28]
    baselines: [copp_path_jerk]
  - name: waypoints
    kind: waypoints_min_time
    description: "Through 4 waypoints at rest at both ends, jerk-limited; Ruckig chained, TOPP-RA and COPP TOPP3 on a spline through them."
    robot: {model: ur5}
    positions:
      - [0.0, -1.6, 1.4, -1.4, -1.57, 0.0]
      - [0.8, -1.2, 1.0, -1.2, -1.2, 0.8]
      - [1.5, -1.0, 0.6, -1.8, -1.0, 1.6]
      - [0.6, -1.5, 1.2, -1.5, -1.5, 0.4]
    limits: &ur5_kin
      velocity: 3.14159265
      acceleration: 8
      jerk: 400
    baselines: [ruckig_chain, toppra_path, copp_waypoints]
  - name: point_to_point
    kind: min_time_p2p
    description: "Rest to rest, jerk-limited: paper 000's single quintic per joint vs Ruckig."
    method: min_time_fast
    robot: {model: ur5}
    start: [[0.0], [-1.6], [1.4], [-1.4], [-1.57], [0.0]]
    end: [[1.5], [-1.0], [0.6], [-1.8], [-1.0], [1.6]]
    limits: *ur5_kin
    baselines: [ruckig]
