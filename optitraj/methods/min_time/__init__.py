"""Paper 000: minimum motion time with no-overshoot and global position/velocity/acceleration
(and jerk) constraints; the exact fast path (:mod:`.fastpath`) and the CasADi/IPOPT twin."""

from .cases import MinTimeCase, P2PFields
from .fast import MinTimeFast, min_time_fast
from .ipopt import MinTimeIpopt, min_time_ipopt

__all__ = ["MinTimeCase", "MinTimeFast", "MinTimeIpopt", "P2PFields", "min_time_fast",
           "min_time_ipopt"]
