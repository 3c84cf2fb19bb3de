"""ROS 2 message definitions written into MCAP schemas, and dict builders for them.

Definitions list the standard fields of each interface with their dependencies appended
after a line of ``=`` and a ``MSG: pkg/Type`` line, as ``mcap_ros2`` expects
(``builtin_interfaces/Time`` is built in)."""
from __future__ import annotations

import numpy as np

_SEP = "=" * 80
_DEPS = {
    "std_msgs/Header": "builtin_interfaces/Time stamp\nstring frame_id",
    "geometry_msgs/Vector3": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Point": "float64 x\nfloat64 y\nfloat64 z",
    "geometry_msgs/Quaternion": "float64 x\nfloat64 y\nfloat64 z\nfloat64 w",
    "geometry_msgs/Pose": "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation",
    "geometry_msgs/Twist": "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular",
    "geometry_msgs/Wrench": "geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque",
    "geometry_msgs/PoseWithCovariance": "geometry_msgs/Pose pose\nfloat64[36] covariance",
    "geometry_msgs/TwistWithCovariance": "geometry_msgs/Twist twist\nfloat64[36] covariance",
    "std_msgs/MultiArrayDimension": "string label\nuint32 size\nuint32 stride",
    "std_msgs/MultiArrayLayout": "std_msgs/MultiArrayDimension[] dim\nuint32 data_offset",
}
_TOP = {
    "nav_msgs/Odometry": ("std_msgs/Header header\nstring child_frame_id\n"
                          "geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist"),
    "geometry_msgs/WrenchStamped": "std_msgs/Header header\ngeometry_msgs/Wrench wrench",
    "sensor_msgs/Imu": ("std_msgs/Header header\ngeometry_msgs/Quaternion orientation\n"
                        "float64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\n"
                        "float64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\n"
                        "float64[9] linear_acceleration_covariance"),
    "geometry_msgs/PoseStamped": "std_msgs/Header header\ngeometry_msgs/Pose pose",
    "std_msgs/Float64MultiArray": "std_msgs/MultiArrayLayout layout\nfloat64[] data",
    "sensor_msgs/Image": ("std_msgs/Header header\nuint32 height\nuint32 width\nstring encoding\n"
                          "uint8 is_bigendian\nuint32 step\nuint8[] data"),
}


CHUNK_SIZE = 128 * 1024
"""MCAP chunk size of the files vicdata writes: a damaged file loses at most one chunk."""


def ros2_type(name: str) -> str:
    """A message type in the ROS 2 form ``pkg/msg/Type`` (what rosbag2 and ``ros2`` tools name
    it), from either form (``pkg/Type`` is the ROS 1 form some recorders write)."""
    parts = name.split("/")
    return f"{parts[0]}/msg/{parts[1]}" if len(parts) == 2 else name


def ros1_type(name: str) -> str:
    """``pkg/Type`` from either form."""
    parts = name.split("/")
    return f"{parts[0]}/{parts[2]}" if len(parts) == 3 and parts[1] == "msg" else name


def msgdef(datatype: str) -> str:
    """Full definition text of ``datatype`` (either form) with every dependency appended."""
    text = _TOP[ros1_type(datatype)]
    needed, queue = [], [text]
    while queue:
        for line in queue.pop().splitlines():
            typ = line.split()[0].split("[")[0]
            if typ in _DEPS and typ not in needed:
                needed.append(typ)
                queue.append(_DEPS[typ])
    return text + "".join(f"\n{_SEP}\nMSG: {t}\n{_DEPS[t]}" for t in needed)


def stamp(t) -> dict:
    """A ROS time from integer nanoseconds (exact) or float seconds."""
    ns = int(t) if isinstance(t, (int, np.integer)) else int(round(t * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def header(t: float, frame: str) -> dict:
    return {"stamp": stamp(t), "frame_id": frame}


def vec(v) -> dict:
    return {"x": float(v[0]), "y": float(v[1]), "z": float(v[2])}


def quat(q_wxyz) -> dict:
    return {"x": float(q_wxyz[1]), "y": float(q_wxyz[2]), "z": float(q_wxyz[3]), "w": float(q_wxyz[0])}


def odometry(t, position, q, v_body, w_body, frame="world", child="body") -> dict:
    return {"header": header(t, frame), "child_frame_id": child,
            "pose": {"pose": {"position": vec(position), "orientation": quat(q)}, "covariance": [0.0] * 36},
            "twist": {"twist": {"linear": vec(v_body), "angular": vec(w_body)}, "covariance": [0.0] * 36}}


def wrench(t, w, frame="ft_sensor") -> dict:
    return {"header": header(t, frame), "wrench": {"force": vec(w[:3]), "torque": vec(w[3:6])}}


def imu(t, gyro, accel, q=None, frame="body") -> dict:
    cov = [0.0] * 9
    ocov = [0.0] * 9 if q is not None else [-1.0] + [0.0] * 8
    return {"header": header(t, frame), "orientation": quat(q if q is not None else [1, 0, 0, 0]),
            "orientation_covariance": ocov, "angular_velocity": vec(gyro), "angular_velocity_covariance": cov,
            "linear_acceleration": vec(accel), "linear_acceleration_covariance": cov}


def pose_stamped(t, position, q, frame="world") -> dict:
    return {"header": header(t, frame), "pose": {"position": vec(position), "orientation": quat(q)}}


def float_array(values, labels) -> dict:
    return {"layout": {"dim": [{"label": ",".join(labels), "size": len(values), "stride": len(values)}],
                       "data_offset": 0}, "data": [float(v) for v in values]}


def to_ns(s) -> int:
    return s.sec * 1_000_000_000 + s.nanosec


def q_wxyz(q) -> np.ndarray:
    return np.array([q.w, q.x, q.y, q.z])
