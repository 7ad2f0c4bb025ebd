name: t
cases: &c [*c]
