"""Kinematic and dynamic robot models: one module per robot, plus URDF robots.

- :mod:`.rne`, :mod:`.puma560`, :mod:`.scara`, ...: our own models of the papers' robots;
- :mod:`.urdf`: any URDF (or an example-robot-data model): actuated joints, names, limits;
- :mod:`.pinocchio_dynamics`: the one adapter to Pinocchio (RNEA, path coefficients).

Nothing is imported here: Pinocchio loads only when a URDF robot is used.
"""
