# Paper 002 §5.3 / Tables 4-5: Cartesian-space planning of the PUMA560 between two end-effector
# poses E and F (the paper does not give them; these are ours, reachable and away from
# singularities: cond(J) ~ 8 at E and ~ 9 at F). The end effector follows the straight line
# E -> F and turns about the fixed axis of R_E^T R_F; one rest-to-rest time law s(t) (quintic or
# septic, zero velocity/acceleration/jerk at both ends, 10 s) drives both. Joint angles come from
# numeric IK on a dense grid; velocities/accelerations exactly from the twist at each sample.
#
# Poses: E = FK(0.2, -0.6, 0.4, 0.3, -0.8, 0.1) and F = FK(1.0, -0.2, -0.3, -0.4, -1.2, 0.7)
# rounded to the digits below (rad; R = Rz(yaw) Ry(pitch) Rx(roll)). q_seed selects the branch.
# Limits: joint ranges of the real PUMA560 (Corke); velocity/acceleration limits are our
# documented choice (the paper gives none): 1 rad/s and 1 rad/s^2 on every joint.
name: puma560_polynomial_cartesian
description: "Paper 002 Table 5: quintic vs septic time law in Cartesian space, 6-joint averages."
reproduction: docs/reproduction/002.md   # where every difference from the paper is explained
cases:
  - name: quintic
    kind: cartesian
    paper: {mean_peak_velocity: 0.2130, mean_peak_acceleration: 0.0656}   # Table 5 (their E, F)
    start: {xyz: [0.4827, -0.0553, 0.1753], rpy: [0.2538, 0.9707, 0.7605]}
    end: {xyz: [0.4764, 0.4642, 0.2834], rpy: [1.7605, 1.0517, 2.3629]}
    q_seed: [0.2, -0.6, 0.4, 0.3, -0.8, 0.1]
    duration: 10.0
    degree: 5
    samples: 2001
    limits: {velocity: 1.0, acceleration: 1.0}
  - name: septic
    kind: cartesian
    paper: {mean_peak_velocity: 0.2485, mean_peak_acceleration: 0.0853}   # Table 5 (their E, F)
    start: {xyz: [0.4827, -0.0553, 0.1753], rpy: [0.2538, 0.9707, 0.7605]}
    end: {xyz: [0.4764, 0.4642, 0.2834], rpy: [1.7605, 1.0517, 2.3629]}
    q_seed: [0.2, -0.6, 0.4, 0.3, -0.8, 0.1]
    duration: 10.0
    degree: 7
    samples: 2001
    limits: {velocity: 1.0, acceleration: 1.0}
