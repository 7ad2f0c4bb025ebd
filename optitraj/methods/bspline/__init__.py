"""Paper 001: k-degree B-splines on the 6-RSS door path; jerk, deformation and comprehensive indices."""
