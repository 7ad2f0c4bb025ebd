name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 1
