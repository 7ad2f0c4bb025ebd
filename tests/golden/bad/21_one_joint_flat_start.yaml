name: t
cases:
  - name: a
    kind: min_time_p2p
    start: [0.0, 0.4, 0.0]
    end: [[1.0, 0.0, 0.0]]
    limits: {velocity: 1.0}
