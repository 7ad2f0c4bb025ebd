"""Curve constructors (fitting); the representation lives in :mod:`optitraj.trajectory`."""

from .piecewise import waypoint_polynomial
from .polynomial import (
    boundary_polynomial,
    max_normalized_derivatives,
    min_time_rest_to_rest,
    normalized_coefficients,
    rest_to_rest_peak_factors,
)

__all__ = [
    "boundary_polynomial",
    "normalized_coefficients",
    "max_normalized_derivatives",
    "min_time_rest_to_rest",
    "rest_to_rest_peak_factors",
    "waypoint_polynomial",
]
