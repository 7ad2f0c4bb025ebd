name: t
cases:
  - name: a
    kind: path_min_time
    positions: [[0, 0], [1, 1]]
    limits: {velocity: 1, acceleration: 1, torque: 10}
  - name: b
    kind: path_min_time
    robot: puma560
    positions: [[0, 0], [1, 1]]
    limits: {velocity: 1, acceleration: 1, torque: [10, 10]}
