name: t
cases:
  - name: c
    kind: cartesian
    start: {xyz: [0.5, 0, 0.2], rpy: [0, 0, 0]}
    end: {xyz: [0.5, 0.2, 0.2], rpy: [0, 0, 0]}
    duration: 0
    degree: 6
    q_seed: [0, 0, 0]
