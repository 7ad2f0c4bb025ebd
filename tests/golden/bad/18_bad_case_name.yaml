name: t
cases:
  - name: "bad name/with slash"
    kind: waypoints
    times: [0, 1]
    positions: [0, 1]
