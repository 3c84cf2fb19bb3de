"""Frame conventions of flight logs, turned into vicdata's: ENU world, FLU body (ROS REP 103).

PX4-based rigs publish odometry in NED (x north, y east, z down) with an FRD body (x forward,
y right, z down). Every role's values are turned into the ENU/FLU twin of the same motion right
after they are read, so everything after (the wall frame, the F/T projection, the checks) sees
one convention:

- world NED -> ENU: ``W = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]`` (x_enu = y_ned, y_enu = x_ned,
  z_enu = -z_ned), applied to positions, world-frame velocities and the world side of every
  orientation;
- body FRD -> FLU: ``B = diag(1, -1, -1)`` (a half turn about x), applied to body-frame
  velocities and rates, the IMU, the F/T mount and the tool tip, and to the body side of the
  odometry and reference orientations (``R_enu_flu = W R_ned_frd B``).

Both are their own inverse.
"""
from __future__ import annotations

import numpy as np

from vicdata.control.rotations import quat_mul

NED_TO_ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
FRD_TO_FLU = np.diag([1.0, -1.0, -1.0])
BODY_FRAMES = {"flu": np.eye(3), "frd": FRD_TO_FLU}
WORLD_FRAMES = {"enu": np.eye(3), "ned": NED_TO_ENU}
_QUATS = {"enu": None, "flu": None,
          "ned": np.array([0.0, np.sqrt(0.5), np.sqrt(0.5), 0.0]),   # a half turn about (x + y) / sqrt 2
          "frd": np.array([0.0, 1.0, 0.0, 0.0])}                      # a half turn about x


def body_to_flu(mapping: dict) -> np.ndarray:
    return BODY_FRAMES[mapping.get("body_frame", "flu")]


def world_to_enu(mapping: dict) -> np.ndarray:
    return WORLD_FRAMES[mapping.get("world_frame", "enu")]


def turn_orientation(q: np.ndarray, world: str, body: str | None) -> np.ndarray:
    """(N, 4) orientations R_world_body (w, x, y, z) -> R_enu_flu = W R B (``body`` None: the
    frame turned is not a body, e.g. a surface pose)."""
    qw, qb = _QUATS[world], _QUATS[body] if body else None
    if qw is not None:
        q = quat_mul(np.broadcast_to(qw, q.shape), q)
    if qb is not None:
        q = quat_mul(q, np.broadcast_to(qb, q.shape))
    return q


def to_enu_flu(role: str, vals: np.ndarray, mapping: dict, twist_frame: str = "body") -> np.ndarray:
    """One role's extracted values (``vicdata.flight.ingest._extract``'s columns) in ENU/FLU."""
    world, body = mapping.get("world_frame", "enu"), mapping.get("body_frame", "flu")
    if world == "enu" and body == "flu":
        return vals
    W, B = WORLD_FRAMES[world], BODY_FRAMES[body]
    v = vals.copy()
    if role == "odometry":                     # position, quaternion, linear, angular
        v[:, :3] = vals[:, :3] @ W.T
        v[:, 3:7] = turn_orientation(vals[:, 3:7], world, body)
        T = B if twist_frame == "body" else W
        v[:, 7:10], v[:, 10:13] = vals[:, 7:10] @ T.T, vals[:, 10:13] @ T.T
    elif role == "imu":                        # gyro, accel in the body
        v[:, :3], v[:, 3:6] = vals[:, :3] @ B.T, vals[:, 3:6] @ B.T
    elif role == "reference":                  # a body pose
        v[:, :3] = vals[:, :3] @ W.T
        v[:, 3:7] = turn_orientation(vals[:, 3:7], world, body)
    elif role == "surface":                    # the surface frame's pose: its own frame, not a body
        v[:, :3] = vals[:, :3] @ W.T
        v[:, 3:7] = turn_orientation(vals[:, 3:7], world, None)
    return v                                   # wrench: in the sensor's axes (ft_mount turns it); gains
