# optitraj benchmark suite: every applicable method on the SAME inputs, certified the same way.
#   optitraj bench benchmarks/suite.yaml -o results/bench          (full; minutes, progress bar)
#   optitraj bench benchmarks/suite.yaml -o results/bench --quick  (README main job, CI)
name: optitraj-suite
repeats: 3
specs:
  - spec: problems/puma560_polynomial_joint.yaml
families:
  - name: waypoints_7dof
    generator: waypoints
    joints: 7
    sizes: [3, 5, 10, 20, 50]
    per_size: 4
    seed: 7
  - name: p2p_random
    generator: point_to_point
    sizes: [1, 2, 3, 4, 5, 6, 7]
    per_size: 4
    seed: 3
quick:
  specs: [problems/puma560_polynomial_joint.yaml]
  families:
    waypoints_7dof: {sizes: [3, 6], per_size: 2}
    p2p_random: {sizes: [1, 3], per_size: 2}
