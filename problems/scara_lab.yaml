# Paper 003 (MoCom Laboratory N.3, SCARA): trajectory generation (§1) and joint control (§2).
#
# Positions and limits are in degrees (units: deg); every result is reported in SI (rad, s).
# The SCARA model (optitraj/robots/scara.py) and the controller bandwidth are our documented
# choices: the report prints neither. See docs/reproduction/003.md for every difference.
name: scara_lab
description: "Paper 003: min-time synchronized quintic, multi-point motion, PID and computed torque."
reproduction: docs/reproduction/003.md   # where every difference from the paper is explained
# source: ../shared/papers/003_scara_lab_trajectory_and_control.txt
cases:
  # §1.2: q_i -> q_f, closed-form minimum time; joint 1's velocity limit binds (T = 3.525 s).
  - name: p2p_min_time
    kind: sync_min_time
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: &lim
      velocity: [50, 40]         # deg/s
      acceleration: [100, 60]    # deg/s^2
  # §1.4 case 1: stop at q2, two minimum-time quintics.
  - name: multipoint_stop
    kind: multipoint_stop
    units: deg
    joints: [q1, q2]
    points: [[130, 130], [50, 90], [6, 60]]
    limits: *lim
  # §1.4 case 2: one degree-6 polynomial per joint through q2 at t1; T and t1 by IPOPT.
  - name: multipoint_no_stop
    kind: multipoint_no_stop
    units: deg
    joints: [q1, q2]
    points: [[130, 130], [50, 90], [6, 60]]
    limits: *lim
  # §2.1 / §2.2: track the p2p_min_time motion (continuous controller, exact model, as the
  # report assumes). BW = 20 rad/s (omega = 10 rad/s) is our choice.
  - name: pid
    kind: tracking
    controller: pid
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    error_limit_rad: 0.01
  - name: computed_torque
    kind: tracking
    controller: computed_torque
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    error_limit_rad: 0.01
  # Beyond the report: a digital controller (torque held for 1 ms, 1 kHz sampling)...
  - name: pid_zoh
    kind: tracking
    controller: pid
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    zoh_rate_hz: 1000
  - name: computed_torque_zoh
    kind: tracking
    controller: computed_torque
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    zoh_rate_hz: 1000
  # ... and a plant the controller does not know exactly: +2 kg payload at the tool, link-2
  # mass +20 %, friction +50 % (the controller keeps the nominal model and gains).
  - name: pid_mismatch
    kind: tracking
    controller: pid
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    plant_mismatch: &mis {payload: 2.0, m2: 1.2, Fv1: 1.5, Fv2: 1.5}
  - name: computed_torque_mismatch
    kind: tracking
    controller: computed_torque
    units: deg
    joints: [q1, q2]
    q_start: [100, 100]
    q_end: [6, 60]
    limits: *lim
    bandwidth: 20.0
    plant_mismatch: *mis
