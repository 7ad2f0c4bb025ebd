# Paper 002 (Luo et al., PUMA560), §5.2 / Tables 2-3: one joint through path points A, B, C, D
# with zero velocity, acceleration and jerk at every path point, interpolated by cubic,
# quintic, septic and mixed 5-7-5 / 5-3-5 polynomials. Peaks are exact (continuous time).
#
# Limits: the joint range is PUMA560 joint 2 of Table 1 (-225..45 deg) shifted to contain the
# motion: the paper does not say which joint it studies, so we take joint 1's range
# (-160..160 deg). The paper gives no velocity/acceleration limits; we state 1.0 rad/s and
# 2.0 rad/s^2 (documented choices, comfortably above every profile's exact peak) so that the
# certificate has something to check.
name: puma560_polynomial_joint
description: "Paper 002 Table 2: single-joint polynomial interpolation study (A-B-C-D, 10 s)."
reproduction: docs/reproduction/002.md   # where every difference from the paper is explained
cases:
  - name: cubic
    kind: waypoints
    paper: {max_peak_velocity: 0.6525, max_peak_acceleration: 1.3037}   # Table 3
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 3
    limits: &lim
      position: [-2.7925268, 2.7925268]   # -160..160 deg
      velocity: 1.0
      acceleration: 2.0
  - name: quintic
    kind: waypoints
    paper: {max_peak_velocity: 0.8156, max_peak_acceleration: 1.2528}   # Table 3
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 5
    limits: *lim
  - name: septic
    kind: waypoints
    paper: {max_peak_velocity: 0.9516, max_peak_acceleration: 1.6303}   # Table 3
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: 7
    limits: *lim
  - name: mixed_575
    kind: waypoints
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: [5, 7, 5]
    limits: *lim
  - name: mixed_535
    kind: waypoints
    joints: [theta]
    times: [0, 4, 6, 10]
    positions: [0, 0.87, 1.74, 2.27]
    degrees: [5, 3, 5]
    limits: *lim
