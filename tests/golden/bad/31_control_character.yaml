name: ab
cases: []
