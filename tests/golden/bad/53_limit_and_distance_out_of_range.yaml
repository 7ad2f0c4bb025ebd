name: t
cases:
  - name: slow
    kind: min_time_p2p
    start: [[0.0]]
    end: [[1.0]]
    limits: {velocity: 1.0e-300}
  - name: far
    kind: min_time_p2p
    start: [[0.0]]
    end: [[1.0e+300]]
    limits: {velocity: 1.0}
  - name: instant
    kind: min_time_p2p
    start: [[0.0]]
    end: [[1.0]]
    limits: {velocity: 1.0e+300, acceleration: 1.0e+300}
