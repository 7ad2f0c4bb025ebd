name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 1, 1.000000000000001, 2]
    positions: [0, 1, 1, 0]
