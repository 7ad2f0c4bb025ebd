name: t
cases: []
