# Beyond the papers (issue 8): minimum-time, jerk-limited motion through waypoints with full
# boundary states. Every waypoint is passed exactly; limits hold at every instant (exact
# certificate); the start state has nonzero velocity and acceleration.
#
# 7-joint example: position and velocity limits of a Franka Panda (rad, rad/s); acceleration and
# jerk limits are our documented choice, well below the Panda's datasheet, so that the jerk limit
# shapes the motion: a = 4 rad/s^2, j = 20 rad/s^3 on every joint.
# PUMA560 example: joint waypoints from numeric IK of 4 Cartesian poses (docs/waypoints.md).
# Limits hold by construction (default `bounds: bernstein`, `subdivisions: 1`, `accuracy: fast`:
# Bernstein control points of every piece bounded, one IPOPT solve to a loose tolerance, then the
# knot states for its durations by one LP per joint; fallback: the tight solve, then
# `bounds: grid`); every answer is certified exactly. `accuracy: tight` solves IPOPT to 1e-8;
# `subdivisions: 2` bounds 2 sub-intervals per piece (slower, ~0.3 % shorter motions).
name: waypoints_min_time
description: "Minimum-time motion through waypoints with full boundary states and v/a/j limits."
cases:
  - name: seven_dof_min_time
    kind: waypoints_min_time
    positions:
      - [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
      - [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9]
      - [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6]
      - [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2]
      - [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2]
      - [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]
    start_velocity: [0.3, 0.2, 0.0, 0.1, 0.0, 0.1, 0.2]
    start_acceleration: [0.5, 0.0, -0.2, 0.0, 0.3, 0.0, 0.0]
    limits: &panda
      position: [[-2.8973, 2.8973], [-1.7628, 1.7628], [-2.8973, 2.8973], [-3.0718, -0.0698],
                 [-2.8973, 2.8973], [-0.0175, 3.7525], [-2.8973, 2.8973]]
      velocity: [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
      acceleration: 4.0
      jerk: 20.0
  - name: seven_dof_septic
    description: "Same, with C3 septic pieces (jerk continuous at every knot)."
    kind: waypoints_min_time
    degree: 7
    positions:
      - [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
      - [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9]
      - [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6]
      - [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2]
      - [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2]
      - [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]
    start_velocity: [0.3, 0.2, 0.0, 0.1, 0.0, 0.1, 0.2]
    start_acceleration: [0.5, 0.0, -0.2, 0.0, 0.3, 0.0, 0.0]
    limits: *panda
  - name: seven_dof_tradeoff
    description: "A point on the time-vs-smoothness curve: minimize T + w * kappa_jerk^2."
    kind: waypoints_min_time
    objective: time_jerk
    jerk_weight: 0.01
    positions:
      - [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
      - [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9]
      - [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6]
      - [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2]
      - [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2]
      - [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]
    start_velocity: [0.3, 0.2, 0.0, 0.1, 0.0, 0.1, 0.2]
    start_acceleration: [0.5, 0.0, -0.2, 0.0, 0.3, 0.0, 0.0]
    limits: *panda
  - name: seven_dof_rest_ipopt
    description: "At rest at both ends, so that the baselines below can take the same input."
    kind: waypoints_min_time
    positions: &rest_path
      - [0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.7]
      - [0.4, -0.1, 0.2, -1.7, 0.2, 2.0, 0.9]
      - [0.8, 0.2, 0.1, -1.4, 0.5, 2.3, 0.6]
      - [0.5, 0.5, -0.3, -1.1, 0.3, 2.1, 0.2]
      - [0.1, 0.3, -0.6, -1.5, -0.1, 1.7, -0.2]
      - [-0.3, 0.0, -0.4, -2.1, -0.3, 1.5, 0.1]
    limits: *panda
  - name: seven_dof_rest_ruckig_chain
    kind: waypoints_min_time
    method: ruckig_chain
    positions: *rest_path
    limits: *panda
  - name: seven_dof_rest_chain
    kind: waypoints_min_time
    method: min_time_rest_chain
    positions: *rest_path
    limits: *panda
  - name: puma560_cartesian_waypoints
    kind: waypoints_min_time
    from_poses:
      robot: puma560
      q_seed: [0.2, -0.6, 0.4, 0.3, -0.8, 0.1]
      poses:
        - {xyz: [0.4827, -0.0553, 0.1753], rpy: [0.2538, 0.9707, 0.7605]}
        - {xyz: [0.5000, 0.1500, 0.2500], rpy: [0.8000, 1.0000, 1.4000]}
        - {xyz: [0.4200, 0.3000, 0.3200], rpy: [1.3000, 0.9000, 1.9000]}
        - {xyz: [0.4764, 0.4642, 0.2834], rpy: [1.7605, 1.0517, 2.3629]}
    limits: {velocity: 1.0, acceleration: 2.0, jerk: 10.0}
