name: t
cases:
  - name: a
    kind: waypoints
    positions: [0, 1]
