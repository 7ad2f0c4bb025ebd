"""The methods: one package per method family, the folder name is the concept.

=================  =====================================================================
``min_time``       paper 000: minimum motion time with no overshoot and global limits
                   (exact windows, exact fast path, CasADi/IPOPT twin, fixed-time kinds)
``mixing``         paper 000 section 5: position-velocity-acceleration mixing control
``bspline``        paper 001: 3/5/7-degree B-splines on the door path, jerk/deformation
                   indices over the time allocation
``interpolation``  paper 002: cubic/quintic/septic and mixed polynomials, joint and Cartesian
``scara``          paper 003: synchronized minimum-time quintics, multipoint, tracking
``bezier``         paper 004: minimum-bending Bezier, spherical Bezier, replanning, compliance
``waypoints``      beyond the papers: minimum-time jerk-limited motion through waypoints
``path_timing``    beyond the papers: time-optimal following of a fixed path (TOPP-RA's
                   problem), optional jerk limit, certified exactly
=================  =====================================================================

Every module here registers its planners and case kinds when imported;
:func:`optitraj.planners.load_planners` imports them all. Methods never import the baselines
or the report layer: comparisons are composed in :mod:`optitraj.comparison` and
:mod:`optitraj.bench`, figures are drawn by :mod:`optitraj.report`.
"""
