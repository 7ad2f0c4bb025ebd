name: t
cases:
  - name: mixed
    kind: min_time_p2p
    start: [[0.0, 0.0, 0.0], 5]
    end: [[1.0, 0.0, 0.0]]
    limits: {velocity: 1.0, acceleration: 1.0}
  - name: nested_flat
    kind: door_bspline
    degree: 5
    path: {blend: 0.02, rotations_deg: [0, 0, 0, 0, 0]}
  - name: aliased
    kind: waypoints
    times: &bad [0, .nan, 2]
    positions: *bad
    degrees: 5
