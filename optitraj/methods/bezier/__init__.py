"""Paper 004: minimum-bending cubic Bezier, spherical Bezier orientation, real-time replanning,
active compliance."""
