"""The ingest mapping: which topic holds which signal, the F/T mounting, frame conventions.

A YAML file, every key optional (the default layout below applies):

```yaml
topics:                      # role -> topic; roles: odometry, imu, wrench, reference, gains, surface
  odometry: /vicdata/odometry      # nav_msgs/msg/Odometry: pose in header.frame_id, twist in the body
  imu: /vicdata/imu                # sensor_msgs/msg/Imu
  wrench: /vicdata/wrench          # geometry_msgs/msg/WrenchStamped (the F/T sensor)
  reference: /vicdata/reference    # geometry_msgs/msg/PoseStamped: the body reference pose
  gains: /vicdata/gains            # std_msgs/msg/Float64MultiArray [k_l, k_a], normalised to [0, 1]
  surface: /vicdata/surface        # geometry_msgs/msg/PoseStamped: the wall frame (x normal into the
                                   #   wall, z up the sliding path) from motion capture
body_frame: flu              # flu (x forward, y left, z up: ROS) | frd (x forward, y right, z down:
                             #   PX4): the frame of the odometry child, the twist, the IMU, ft_mount
                             #   and tool.tip
world_frame: enu             # enu (ROS) | ned (PX4): the frame of the odometry, reference and surface
                             #   poses; an NED log is read as its ENU twin (x_enu = y_ned,
                             #   y_enu = x_ned, z_enu = -z_ned), so without a surface topic the wall
                             #   frame is the ENU frame (x east, into the wall; z up)
ft_mount: {rpy_deg: [0, 0, 0], translation: [0, 0, 0]}   # sensor frame -> body axes at the pole root
ft_sign: 1                   # +1: the reading is the force the body exerts on the tool (vicdata's)
ft_tare: auto                # auto | none | {window_s: [t0, t1]}: the F/T bias, estimated in free
                             #   flight (auto: the quiet stretch before the first approach; t0, t1
                             #   in seconds from the log's first message) and removed before
                             #   projection; the contact threshold rises above the noise it shows
surface_mount: {rpy_deg: [0, 0, 0]}   # rotation from the surface-pose topic's frame to the wall
                             #   frame (R_world_wall = R_world_surface @ R(rpy), R = Rz Ry Rx);
                             #   without a surface topic it turns the odometry frame
gains_units: normalised      # normalised ([0, 1]) | physical (k_l in N/m, k_a in N m/rad)
gain_ranges: {k_l: [20, 150], k_a: [10, 24]}   # physical -> normalised (the sim controller's ranges)
gains_constant: null         # [k_l, k_a] in gains_units: the gains of a rig that logs none (constant
                             #   gains from its controller config), stored in every frame
twist_frame: body            # body (ROS convention) or world
time: header                 # header stamps, or log (recorder time)
fps: 100
dropout_factor: 3.0          # a gap longer than this many nominal periods is a dropout
contact_threshold: 0.5       # normal force [N] that marks contact
approach_s: 2.0              # frames kept before contact onset
tool: {tool_mass: 0.005, tool_arm: 0.45, pole_length: 0.6, tip_radius: 0.02, tip: null}
                             # tip: [x, y, z], the ball centre in the body frame [m]; null: the
                             #   simulated vehicle's geometry, pole_length along body x
```
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

import numpy as np

from vicdata import documents
from vicdata.config import ControllerConfig, RangeError, VehicleConfig, check_fields, ordered, relocate
from vicdata.errors import VicdataError
from vicdata.flight.frames import body_to_flu

ROLES = ("odometry", "imu", "wrench", "reference", "gains", "surface")
REQUIRED_ROLES = ("odometry", "imu", "wrench")
DATATYPES = {"odometry": "nav_msgs/msg/Odometry", "imu": "sensor_msgs/msg/Imu",
             "wrench": "geometry_msgs/msg/WrenchStamped", "reference": "geometry_msgs/msg/PoseStamped",
             "gains": "std_msgs/msg/Float64MultiArray", "surface": "geometry_msgs/msg/PoseStamped"}
"""Each role's message type, in the ROS 2 form; logs that name it ``pkg/Type`` are read too."""
Vec3 = tuple[float, float, float]
Range = tuple[float, float]


@dataclass(frozen=True)
class Topics:
    """Role -> topic (see ``ROLES`` and ``DATATYPES``)."""

    odometry: str = "/vicdata/odometry"
    imu: str = "/vicdata/imu"
    wrench: str = "/vicdata/wrench"
    reference: str = "/vicdata/reference"
    gains: str = "/vicdata/gains"
    surface: str = "/vicdata/surface"


@dataclass(frozen=True)
class FtMount:
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)
    translation: Vec3 = (0.0, 0.0, 0.0)
    """The sensor's origin from the pole root [m]."""

    ranges: ClassVar[dict[str, str]] = dict(rpy_deg="[-360, 360]", translation="[-10, 10]")
    """Each numeric key's range (:func:`vicdata.config.parse_range`), checked when the mapping is read."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class SurfaceMount:
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)

    ranges: ClassVar[dict[str, str]] = dict(rpy_deg="[-360, 360]")
    """Each numeric key's range (:func:`vicdata.config.parse_range`), checked when the mapping is read."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class GainRanges:
    k_l: Range = ControllerConfig.k_l_range
    k_a: Range = ControllerConfig.k_a_range

    ranges: ClassVar[dict[str, str]] = dict(k_l="[0, 100000]", k_a="[0, 100000]")
    """Each numeric key's range (:func:`vicdata.config.parse_range`), checked when the mapping is
    read, and low < high."""

    def __post_init__(self):
        check_fields(self)
        ordered(self, "k_l", strict=True)
        ordered(self, "k_a", strict=True)


@dataclass(frozen=True)
class Tool:
    """The tool on the F/T sensor (by default the simulated vehicle's)."""

    tool_mass: float = VehicleConfig.tool_mass
    """Mass outboard of the sensor [kg]."""
    tool_arm: float = 0.45
    """Distance of its centre from the sensor [m]."""
    pole_length: float = VehicleConfig.pole_length
    tip_radius: float = VehicleConfig.tip_radius
    tip: Vec3 | None = None
    """The ball centre in the body frame [m]; None: ``pole_length`` along body x."""

    ranges: ClassVar[dict[str, str]] = dict(tool_mass="[0, 100]", tool_arm="[0, 10]", pole_length="(0, 10]",
                                            tip_radius="[0, 1]", tip="[-10, 10]")
    """Each numeric key's range (:func:`vicdata.config.parse_range`), checked when the mapping is read."""

    def __post_init__(self):
        check_fields(self)


@dataclass(frozen=True)
class Mapping:
    """The keys of a mapping file and their defaults (the module docstring says what each means)."""

    topics: Topics = field(default_factory=Topics)
    body_frame: Literal["flu", "frd"] = "flu"
    world_frame: Literal["enu", "ned"] = "enu"
    ft_mount: FtMount = field(default_factory=FtMount)
    ft_sign: Literal[1, -1] = 1
    ft_tare: Any = "auto"
    """Checked by ``_tare``."""
    surface_mount: SurfaceMount = field(default_factory=SurfaceMount)
    gains_units: Literal["normalised", "physical"] = "normalised"
    gain_ranges: GainRanges = field(default_factory=GainRanges)
    gains_constant: Range | None = None
    twist_frame: Literal["body", "world"] = "body"
    time: Literal["header", "log"] = "header"
    fps: int | float = 100
    dropout_factor: float = 3.0
    contact_threshold: float = 0.5
    approach_s: float = 2.0
    tool: Tool = field(default_factory=Tool)

    ranges: ClassVar[dict[str, str]] = dict(fps="[1, 10000]", dropout_factor="(1, 1000]",
                                            contact_threshold="(0, 1000]", approach_s="[0, 3600]")
    """Each numeric key's range (:func:`vicdata.config.parse_range`), checked when the mapping is
    read (``gains_constant``: finite, in ``gains_units``, checked by ``load_mapping``)."""

    def __post_init__(self):
        check_fields(self)
        if self.fps != int(self.fps):
            raise RangeError(Mapping, "fps", f"expected a whole number of frames per second, got {self.fps:g}")


DEFAULT = documents.to_data(Mapping())
"""The default mapping as the plain data ``load_mapping`` returns."""


def _tare(value, source: str):
    """``ft_tare``: ``auto``, ``none`` or ``{window_s: [t0, t1]}`` with 0 <= t0 < t1."""
    if value in ("auto", "none"):
        return value
    if isinstance(value, dict) and set(value) == {"window_s"}:
        w = value["window_s"]
        if (isinstance(w, list) and len(w) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        and math.isfinite(v) for v in w) and 0 <= w[0] < w[1]):
            return {"window_s": [float(w[0]), float(w[1])]}
    raise MappingError(f"{source}: ft_tare: expected auto, none or {{window_s: [t0, t1]}} with "
                       f"0 <= t0 < t1 [s], got {value!r}")


class MappingError(VicdataError):
    """An invalid mapping file; the message names the key."""


def load_mapping(path: str | Path | None = None) -> dict:
    """The default mapping, updated from ``path`` if given (strictly validated), as plain data."""
    if path is None:
        return copy.deepcopy(DEFAULT)
    raw = documents.load(path, MappingError, "mapping")
    try:
        out = documents.to_data(documents.from_dict(Mapping, raw or {}, str(path), error=MappingError))
    except RangeError as exc:                  # a key outside its range (Mapping.ranges and its sections')
        raise relocate(exc, Mapping, str(path), "", MappingError) from None
    out["fps"] = int(out["fps"])
    out["ft_tare"] = _tare(out["ft_tare"], str(path))
    if out["gains_constant"] is not None:
        k = out["gains_constant"]
        if not all(map(math.isfinite, k)):
            raise MappingError(f"{path}: gains_constant: expected 2 finite numbers [k_l, k_a], got {list(k)}")
        if out["topics"]["gains"] != DEFAULT["topics"]["gains"] and "gains" in (raw or {}).get("topics", {}):
            raise MappingError(f"{path}: gains_constant: the mapping also names a gains topic "
                               f"({out['topics']['gains']}); give one of them")
    return out


def tip_body(mapping: dict) -> np.ndarray:
    """The tool tip (ball centre) in the FLU body frame [m]: ``tool.tip`` (given in ``body_frame``)
    or ``pole_length`` along body x."""
    tool = mapping["tool"]
    if tool.get("tip") is None:
        return np.array([tool["pole_length"], 0.0, 0.0])
    return body_to_flu(mapping) @ np.asarray(tool["tip"], dtype=float)
