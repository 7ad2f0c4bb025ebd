name: !!int 1.5
cases: []
