name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 2, 1]
    positions: [0, 1]
    degrees: 2
    limits: {velocity: 0, jerk: -3}
    extra: 1
