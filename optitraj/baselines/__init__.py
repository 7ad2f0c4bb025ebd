"""Baselines (TOPP-RA, Ruckig) behind the same planner interface; auto-registered."""
