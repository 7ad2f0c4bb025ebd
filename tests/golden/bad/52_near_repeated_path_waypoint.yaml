name: t
cases:
  - name: a
    kind: path_min_time
    positions: [[0, 0], [1, 1], [1.000000000000001, 1], [2, 0]]
    limits: {velocity: 1.0, acceleration: 1.0}
