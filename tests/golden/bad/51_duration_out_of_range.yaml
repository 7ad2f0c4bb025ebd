name: t
cases:
  - name: tiny
    kind: fixed_time_p2p
    tm: 1.0e-300
    start: [[0.0]]
    end: [[1.0]]
  - name: huge
    kind: fixed_time_p2p
    tm: 1.0e+300
    start: [[0.0]]
    end: [[1.0]]
