name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 4, 6, 10]
    positons: [0, 0.87, 1.74, 2.27]
