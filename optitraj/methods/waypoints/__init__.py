"""Beyond the papers: minimum-time jerk-limited motion through waypoints with full boundary states."""
