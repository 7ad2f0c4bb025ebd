# A Franka Panda following a joint-space path under torque limits, with its dynamics from its
# URDF (example-robot-data's panda.urdf, read by Pinocchio: RNEA, no friction, no rotor
# inertia; the two finger joints are not chosen and are held closed).
#
# - Joint names, position and velocity limits (2.175 x4, 2.61 x3 rad/s) come from the URDF;
#   result.metrics.limit_sources says which value came from where.
# - Acceleration and jerk: the FER datasheet's per-joint values (15, 7.5, 10, 12.5, 15, 20,
#   20 rad/s^2; 7500, 3750, 5000, 6250, 7500, 10000, 10000 rad/s^3).
# - Torque: the URDF's efforts (87 x4, 12 x3 N m) except joints 2 and 4, lowered to 55 and
#   40 N m (our choice) so that torque binds at the optimum; gravity alone needs up to 43 N m
#   on joint 2 along this path. Torque is certified by sampled inverse dynamics (every 1 ms),
#   the other limits exactly.
# - The path: a cubic spline through 10 joint waypoints (our choice, inside the URDF's
#   position limits), over the normalized chord length; the jerk case takes every other one
#   (a 12-piece NLP, ~4 s: the bundled specs are solved by the test suite).
name: panda_path
cases:
  - name: panda_torque
    kind: path_min_time
    robot: {model: panda}
    positions:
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
    limits:
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
      torque: [87, 55, 87, 40, 12, 12, 12]
    baselines: [toppra_path_min_time]
  - name: panda_torque_jerk
    kind: path_min_time
    robot: {model: panda}
    positions:  # every other waypoint of panda_torque (a cheaper NLP: 12 time pieces)
      - [0.0, -0.6, 0.0, -2.2, 0.0, 1.6, 0.8]
      - [0.3, -0.4, 0.2, -2.0, 0.2, 1.8, 0.6]
      - [0.6, -0.1, 0.3, -1.8, 0.3, 2.0, 0.4]
      - [0.9, 0.2, 0.2, -1.6, 0.2, 2.2, 0.2]
      - [1.1, 0.4, 0.0, -1.4, 0.0, 2.3, 0.0]
    limits:
      acceleration: [15, 7.5, 10, 12.5, 15, 20, 20]
      jerk: [7500, 3750, 5000, 6250, 7500, 10000, 10000]
      torque: [87, 55, 87, 40, 12, 12, 12]
