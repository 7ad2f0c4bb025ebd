"""Adapters to external tools (core, layer 0): one module per tool, used by methods and
baselines alike (TOPP-RA: :mod:`.toppra`)."""
