# optitraj benchmark suite: every applicable method on the SAME inputs, certified the same way.
#   make bench   (full suite; writes results/bench and regenerates docs/benchmarks.md)
#   optitraj bench benchmarks/suite.yaml -o results/bench          (full, progress bar)
#   optitraj bench benchmarks/suite.yaml -o results/bench --quick  (README main job, CI)
#   add --workers 2 (local processes) or --scheduler tcp://HOST:PORT (Dask) to scale out
name: optitraj-suite
repeats: 3
specs:
  - spec: problems/puma560_polynomial_joint.yaml
  - spec: problems/scara_lab.yaml
    cases: [p2p_min_time, multipoint_stop, multipoint_no_stop]
  - spec: problems/power_cable_min_time.yaml
    cases: [paper_case]
  - spec: problems/waypoints_min_time.yaml
    cases: [seven_dof_rest_ipopt]
    methods: [waypoints_ipopt, min_time_rest_chain, ruckig_chain, toppra_path]
families:
  # random point-to-point boundary states (moving start, rest at the end), 1..7 joints
  - name: p2p_random
    generator: point_to_point
    sizes: [1, 2, 3, 4, 5, 6, 7]
    per_size: 4
    seed: 3
    methods: [min_time_ipopt, min_time_fast, ruckig, toppra]
  # random 7-joint paths through 3..20 waypoints (issue 8 family), rest at both ends
  - name: waypoints_7dof
    generator: waypoints
    joints: 7
    sizes: [3, 5, 8, 12, 20]
    per_size: 3
    seed: 7
    repeats: 1
    methods: [waypoints_ipopt, min_time_rest_chain, ruckig_chain, toppra_path, copp_waypoints]
  # TOPP-RA's problem on random 7-joint spline paths (issue 17): our certified time-optimal law
  # vs TOPP-RA on the same path and v/a limits
  - name: path_7dof
    generator: path
    joints: 7
    sizes: [10, 20, 50]
    per_size: 3
    seed: 17
    methods: [path_topp, toppra_path_min_time, copp_path_min_time]
  # the same paths with the generated jerk limit: our jerk-limited law vs COPP's TOPP3, with a
  # station before each knot (meets its limits: the headline row) and on the plain grid
  - name: path_7dof_jerk
    generator: path
    joints: 7
    jerk: true
    sizes: [10, 20]
    per_size: 2
    seed: 17
    repeats: 1
    methods: [path_topp, copp_path_jerk, copp_path_jerk_plain]
  # random Bezier replanning targets (paper 004)
  - name: bezier_replan
    generator: bezier_replan
    sizes: [1]
    per_size: 20
    seed: 11
quick:
  specs: [problems/puma560_polynomial_joint.yaml]
  families:
    p2p_random: {sizes: [1, 3], per_size: 2}
    waypoints_7dof: {sizes: [3, 4], per_size: 1}
    bezier_replan: {per_size: 3}
    path_7dof: {sizes: [10], per_size: 1}
    path_7dof_jerk: {sizes: [10], per_size: 1}
