"""End-effector poses in a spec: shared by every case kind that takes Cartesian poses
(``cartesian`` interpolation, the ``from_poses`` waypoints of ``waypoints_min_time``), so no
method family imports another's model for them."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field

from .common import StrictModel

Vec3 = tuple[float, float, float]


class PoseSpec(StrictModel):
    """End-effector pose: position in m, orientation as roll-pitch-yaw (R = Rz(y) Ry(p) Rx(r))."""

    xyz: Vec3 = Field(description="Position [x, y, z] in m (robot base frame).")
    rpy: Vec3 = Field(description="Roll, pitch, yaw.")
    rpy_unit: Literal["rad", "deg"] = "rad"

    def matrix(self) -> np.ndarray:
        from ..robots.puma560 import pose_from_xyz_rpy

        rpy = np.deg2rad(self.rpy) if self.rpy_unit == "deg" else np.asarray(self.rpy)
        return pose_from_xyz_rpy(np.asarray(self.xyz, float), rpy)
