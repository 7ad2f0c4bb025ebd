name: t
cases:
  - name: a
    kind: wayponts
    times: [0, 1]
