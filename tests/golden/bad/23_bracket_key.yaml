name: t
cases:
  - name: a
    kind: waypoints
    times: [0, 1]
    positions: [[0, 0], [1, 1]]
    limits: {"velocity[0]": 1}
