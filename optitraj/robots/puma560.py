"""PUMA 560 kinematic model from paper 002 (Luo et al.), Table 1.

Convention finding
------------------
Table 1 is captioned "improved (modified) D-H parameters" with columns
``alpha_{i-1}, a_{i-1}, d_i, theta_i``, but its numbers are exactly Peter Corke's
*standard*-DH Puma 560 (MATLAB RTB ``mdl_puma560``; Python ``rtb.models.DH.Puma560``
minus its pedestal). Verified with roboticstoolbox-python 1.5.0 on random configs:

* standard reading (``RevoluteDH``) == ``Puma560().fkine`` after removing the pedestal
  ``Tz(0.67183)``: max |dT| ~ 4e-16;
* the same table shifted one row (true MDH: ``alpha_{i-1}, a_{i-1}`` = the standard
  ``alpha, a`` of the previous row) gives the identical robot (max |dT| ~ 4e-16);
* the literal MDH reading (``RevoluteMDH`` on the printed rows, see
  :func:`puma560_literal_mdh`) is a different robot: ``alpha_0 = 90 deg`` tips joint 1
  horizontal, ``alpha_1 = 0`` makes joint 2 parallel to joint 1, and ``alpha_5 = a_5 =
  d_6 = 0`` makes the joint-6 axis coincide with joint 5, so its Jacobian has rank 5 in
  every configuration. Over 10^4 random in-limit configs its end pose differs from the
  standard reading by max-abs-entry 0.19..1.9 (median 1.41) and end position by
  0.009..1.59 m (median 0.81 m).

The paper's own link matrices (eq. 2) encode yet another table (Craig-style MDH,
``alpha_{i-1} = 0, -90, 0, -90, 90, -90`` deg, ``d2`` in link 2), consistent with neither
reading. Only the standard reading of Table 1 is the real PUMA 560; :func:`puma560`
uses it.

Joint limits
------------
* Joint 6 is printed as ``-226~266`` deg; Corke's (Wang & Chen 1991) range is
  ``-266~266``. We read it as a typo and use +-266 deg.
* The printed joint-2 (``-225~45``) and joint-3 (``-45~225``) ranges are the *swap* of
  Corke's (``-45~225`` and ``-225~45``). With the printed ones the paper's own theta
  column :data:`NOMINAL_Q` (q3 = -90 deg) and Corke's ready pose ``qr`` (q2 = 90 deg)
  are out of limits, and the shoulder range is centred on the arm pointing down into
  the pedestal. So the printed 2/3 ranges are probably also swapped by mistake.
  :func:`puma560` keeps the printed ranges by default (``joint_limits="paper"``) and
  offers ``joint_limits="corke"``.

The theta column ``[90, 0, -90, 0, 0, 0]`` deg is a nominal configuration, not a joint
offset (offsets are zero, as in Corke's model).
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .dh import DHChain

FloatArray = NDArray[np.float64]

#: Values exactly as printed in Table 1 of paper 002 (degrees and metres).
PAPER_TABLE1: dict[str, tuple] = {
    "alpha_deg": (90.0, 0.0, -90.0, 90.0, -90.0, 0.0),
    "a_m": (0.0, 0.43180, 0.02030, 0.0, 0.0, 0.0),
    "d_m": (0.0, 0.0, 0.15005, 0.43180, 0.0, 0.0),
    "theta_deg": (90.0, 0.0, -90.0, 0.0, 0.0, 0.0),
    "range_deg": ((-160, 160), (-225, 45), (-45, 225), (-110, 170), (-100, 100), (-226, 266)),
}

#: Joint ranges [deg] used by Corke's RTB model (Wang & Chen 1991).
CORKE_RANGE_DEG = ((-160, 160), (-45, 225), (-225, 45), (-110, 170), (-100, 100), (-266, 266))

#: Mounting surface to shoulder axis [m] (26.45 in), the d1 of ``rtb.models.DH.Puma560``.
PEDESTAL_HEIGHT = 26.45 * 0.0254

#: Table 1 theta column as a configuration [rad]. Outside the printed limits (q3 = -90 deg
#: vs -45..225); inside Corke's.
NOMINAL_Q: FloatArray = np.deg2rad(PAPER_TABLE1["theta_deg"])
NOMINAL_Q.flags.writeable = False


def _paper_qlim_rad() -> FloatArray:
    rng = np.array(PAPER_TABLE1["range_deg"], dtype=float)
    rng[5, 0] = -266.0  # Why: printed -226 is a typo for Corke's symmetric +-266.
    return np.deg2rad(rng)


def puma560(
    *, joint_limits: Literal["paper", "corke"] = "paper", pedestal: bool = False
) -> DHChain:
    """The real PUMA 560: Table 1 read in the standard DH convention.

    Parameters
    ----------
    joint_limits : {"paper", "corke"}
        ``"paper"``: Table 1 ranges (joint-6 typo fixed to +-266 deg). ``"corke"``: RTB
        ranges (joint 2/3 ranges swapped relative to the paper).
    pedestal : bool
        If True, set ``d1 = PEDESTAL_HEIGHT`` to match ``rtb.models.DH.Puma560`` exactly
        (Table 1 and MATLAB RTB have ``d1 = 0``).

    Returns
    -------
    DHChain
        n = 6, convention ``"standard"``, zero offsets.
    """
    if joint_limits == "paper":
        qlim = _paper_qlim_rad()
    elif joint_limits == "corke":
        qlim = np.deg2rad(np.array(CORKE_RANGE_DEG, dtype=float))
    else:
        raise ValueError(f"joint_limits must be 'paper' or 'corke', got {joint_limits!r}")
    d = np.array(PAPER_TABLE1["d_m"])
    if pedestal:
        d[0] = PEDESTAL_HEIGHT
    return DHChain(
        alpha=np.deg2rad(PAPER_TABLE1["alpha_deg"]),
        a=np.array(PAPER_TABLE1["a_m"]),
        d=d,
        offset=np.zeros(6),
        qlim=qlim,
        convention="standard",
        name="PUMA560",
    )


def puma560_literal_mdh() -> DHChain:
    """Table 1 read literally as modified DH (``alpha_{i-1}, a_{i-1}, d_i``).

    For documentation/comparison only: this is *not* a PUMA 560 (joint 2 is parallel to
    joint 1). Limits as in :func:`puma560` with ``joint_limits="paper"``.

    Returns
    -------
    DHChain
    """
    return DHChain(
        alpha=np.deg2rad(PAPER_TABLE1["alpha_deg"]),
        a=np.array(PAPER_TABLE1["a_m"]),
        d=np.array(PAPER_TABLE1["d_m"]),
        offset=np.zeros(6),
        qlim=_paper_qlim_rad(),
        convention="modified",
        name="PUMA560-table1-literal-MDH",
    )


def pose_from_xyz_rpy(xyz: ArrayLike, rpy: ArrayLike) -> FloatArray:
    """Homogeneous transform from position and ZYX roll-pitch-yaw angles.

    ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` with ``rpy = (roll, pitch, yaw)`` [rad]
    (same as spatialmath ``rpy2r(rpy, order="zyx")``).

    Parameters
    ----------
    xyz, rpy : array_like, shape (3,) or (N, 3)

    Returns
    -------
    ndarray, shape (4, 4) or (N, 4, 4)
    """
    xyz, rpy = np.asarray(xyz, dtype=float), np.asarray(rpy, dtype=float)
    if xyz.shape[-1:] != (3,) or rpy.shape != xyz.shape or xyz.ndim > 2:
        raise ValueError(f"xyz, rpy must both be (3,) or (N, 3); got {xyz.shape}, {rpy.shape}")
    if not (np.all(np.isfinite(xyz)) and np.all(np.isfinite(rpy))):
        raise ValueError("xyz/rpy contain NaN or inf")
    (cr, cp, cy), (sr, sp, sy) = np.cos(np.moveaxis(rpy, -1, 0)), np.sin(np.moveaxis(rpy, -1, 0))
    T = np.zeros(xyz.shape[:-1] + (4, 4))
    T[..., 0, :3] = np.stack([cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr], axis=-1)
    T[..., 1, :3] = np.stack([sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr], axis=-1)
    T[..., 2, :3] = np.stack([-sp, cp * sr, cp * cr], axis=-1)
    T[..., :3, 3] = xyz
    T[..., 3, 3] = 1.0
    return T


def xyz_rpy_from_pose(T: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Inverse of :func:`pose_from_xyz_rpy`.

    Returns ``pitch`` in [-pi/2, pi/2], ``roll``/``yaw`` in (-pi, pi]. At gimbal lock
    (``|pitch| = pi/2``, detected as ``cos(pitch) < 1e-10``) roll is set to 0 and the
    whole rotation about z is put in yaw.

    Parameters
    ----------
    T : array_like, shape (4, 4) or (N, 4, 4)

    Returns
    -------
    xyz, rpy : ndarray, shape (3,) or (N, 3)
    """
    T = np.asarray(T, dtype=float)
    if T.shape[-2:] != (4, 4) or T.ndim > 3:
        raise ValueError(f"T must have shape (4, 4) or (N, 4, 4), got {T.shape}")
    if not np.all(np.isfinite(T)):
        raise ValueError("T contains NaN or inf")
    R = T[..., :3, :3]
    cp = np.hypot(R[..., 0, 0], R[..., 1, 0])
    pitch = np.arctan2(-R[..., 2, 0], cp)
    lock = cp < 1e-10
    roll = np.where(lock, 0.0, np.arctan2(R[..., 2, 1], R[..., 2, 2]))
    yaw_lock = np.arctan2(-R[..., 0, 1], R[..., 1, 1])
    yaw = np.where(lock, yaw_lock, np.arctan2(R[..., 1, 0], R[..., 0, 0]))
    return T[..., :3, 3].copy(), np.stack([roll, pitch, yaw], axis=-1)


#: Corke's PUMA 560 dynamic parameters, as carried by roboticstoolbox-python 1.5.0
#: ``rtb.models.DH.Puma560()`` (``roboticstoolbox/models/DH/Puma560.py``), from P. Corke and
#: B. Armstrong-Helouvry, "A search for consensus among model parameters reported for the
#: PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613. Per link: mass [kg], centre of mass
#: in the link frame [m], inertia about the centre of mass ``[Ixx, Iyy, Izz, Ixy, Iyz, Ixz]``
#: [kg m^2], motor inertia ``Jm`` [kg m^2] and gear ratio ``G``. (m1 = 0: Armstrong found no
#: value, it does not enter tau1.) The toolbox's friction (B, Tc) is not used here.
PUMA560_DYNAMICS: dict[str, tuple] = {
    "mass": (0.0, 17.4, 4.8, 0.82, 0.34, 0.09),
    "com": ((0, 0, 0), (-0.3638, 0.006, 0.2275), (-0.0203, -0.0141, 0.070),
            (0, 0.019, 0), (0, 0, 0), (0, 0, 0.032)),
    "inertia": ((0, 0.35, 0, 0, 0, 0), (0.13, 0.524, 0.539, 0, 0, 0),
                (0.066, 0.086, 0.0125, 0, 0, 0), (1.8e-3, 1.3e-3, 1.8e-3, 0, 0, 0),
                (0.3e-3, 0.4e-3, 0.3e-3, 0, 0, 0), (0.15e-3, 0.15e-3, 0.04e-3, 0, 0, 0)),
    "Jm": (200e-6, 200e-6, 200e-6, 33e-6, 33e-6, 33e-6),
    "G": (-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686),
}


def puma560_dynamics(*, armature: bool = True, gravity: float = 9.81):
    """The PUMA 560 (standard DH, Table 1 / Corke) with Corke's dynamic parameters.

    Parameters
    ----------
    armature : bool
        Include the reflected motor inertia ``Jm G^2`` (as roboticstoolbox's ``rne`` does).
    gravity : float
        Magnitude of gravity along -z of the base [m/s^2] (the toolbox's default 9.81).

    Returns
    -------
    optitraj.robots.rne.DHDynamics
        No friction (see :mod:`optitraj.robots.rne`). The pedestal height does not change
        joint torques, so ``d1 = 0`` as in :func:`puma560`.
    """
    from .rne import DHDynamics

    kin = puma560()
    P = PUMA560_DYNAMICS
    inertia = np.zeros((6, 3, 3))
    for i, (xx, yy, zz, xy, yz, xz) in enumerate(P["inertia"]):
        inertia[i] = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]
    arm = np.array(P["Jm"]) * np.array(P["G"]) ** 2 if armature else np.zeros(6)
    return DHDynamics(alpha=kin.alpha, a=kin.a, d=kin.d, offset=kin.offset,
                      mass=np.array(P["mass"]), com=np.array(P["com"], float), inertia=inertia,
                      armature=arm, gravity=np.array([0.0, 0.0, -gravity]), name="PUMA560")
