"""Benchmark suite: every applicable method on the SAME inputs, certified the same way."""

from .run import run_suite
from .suite import Suite, load_suite

__all__ = ["Suite", "load_suite", "run_suite"]
