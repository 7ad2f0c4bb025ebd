name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 1]
    positions: [[0, 0], [1, 1]]
    limits:
      position: [-1, 1, -2, 2]
  - name: b
    kind: waypoints
    times: [0, 1]
    positions: [[0, 0], [1, 1]]
    limits:
      position: [[-1, 1], [-2, 2, 3]]
