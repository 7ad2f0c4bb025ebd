name: "bad \ud800 name"
cases:
  - name: a
    kind: waypoints
    times: [0, 1]
    positions: [0, 1]
