"""Paper 002: polynomial interpolation (cubic, quintic, septic, mixed) in joint and Cartesian space."""
