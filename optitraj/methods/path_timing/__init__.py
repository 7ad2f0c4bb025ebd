"""Beyond the papers: time-optimal path following (TOPP-RA's problem) with an optional jerk limit, certified exactly."""
