name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 1]
    times: [0, 2]
    positions: [0, 1]
