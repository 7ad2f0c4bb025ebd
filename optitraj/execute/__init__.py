"""Executors: local process pool (default) and Dask distributed, one interface."""
