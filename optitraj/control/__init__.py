"""Tracking-controller simulation (computed torque, PID, mixing control, compliance)."""
