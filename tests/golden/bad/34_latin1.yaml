name: café
cases: []
