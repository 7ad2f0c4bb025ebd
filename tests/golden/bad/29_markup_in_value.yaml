name: '[/x] [bold]'
cases:
  - name: a
    kind: '[bold]x[/x]'
