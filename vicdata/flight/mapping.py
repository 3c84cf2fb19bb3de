"""The ingest mapping: which topic holds which signal, the F/T mounting, frame conventions.

A YAML file, every key optional (the default layout below applies):

```yaml
topics:                      # role -> topic; roles: odometry, imu, wrench, reference, gains, surface
  odometry: /vicdata/odometry      # nav_msgs/Odometry: pose in header.frame_id, twist in the body
  imu: /vicdata/imu                # sensor_msgs/Imu
  wrench: /vicdata/wrench          # geometry_msgs/WrenchStamped (the F/T sensor)
  reference: /vicdata/reference    # geometry_msgs/PoseStamped: the body reference pose
  gains: /vicdata/gains            # std_msgs/Float64MultiArray [k_l, k_a], normalised to [0, 1]
  surface: /vicdata/surface        # geometry_msgs/PoseStamped: the wall frame (x normal into the
                                   #   wall, z up the sliding path) from motion capture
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
twist_frame: body            # body (ROS convention) or world
time: header                 # header stamps, or log (recorder time)
fps: 100
dropout_factor: 3.0          # a gap longer than this many nominal periods is a dropout
contact_threshold: 0.5       # normal force [N] that marks contact
approach_s: 2.0              # frames kept before contact onset
tool: {tool_mass: 0.005, tool_arm: 0.45, pole_length: 0.6, tip_radius: 0.02}
```
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

from vicdata import documents
from vicdata.config import ControllerConfig, VehicleConfig
from vicdata.errors import VicdataError

ROLES = ("odometry", "imu", "wrench", "reference", "gains", "surface")
REQUIRED_ROLES = ("odometry", "imu", "wrench")
DATATYPES = {"odometry": "nav_msgs/Odometry", "imu": "sensor_msgs/Imu",
             "wrench": "geometry_msgs/WrenchStamped", "reference": "geometry_msgs/PoseStamped",
             "gains": "std_msgs/Float64MultiArray", "surface": "geometry_msgs/PoseStamped"}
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


@dataclass(frozen=True)
class SurfaceMount:
    rpy_deg: Vec3 = (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class GainRanges:
    k_l: Range = ControllerConfig.k_l_range
    k_a: Range = ControllerConfig.k_a_range


@dataclass(frozen=True)
class Tool:
    """The tool on the F/T sensor (by default the simulated vehicle's)."""

    tool_mass: float = VehicleConfig.tool_mass
    """Mass outboard of the sensor [kg]."""
    tool_arm: float = 0.45
    """Distance of its centre from the sensor [m]."""
    pole_length: float = VehicleConfig.pole_length
    tip_radius: float = VehicleConfig.tip_radius


@dataclass(frozen=True)
class Mapping:
    """The keys of a mapping file and their defaults (the module docstring says what each means)."""

    topics: Topics = field(default_factory=Topics)
    ft_mount: FtMount = field(default_factory=FtMount)
    ft_sign: Literal[1, -1] = 1
    ft_tare: Any = "auto"
    """Checked by ``_tare``."""
    surface_mount: SurfaceMount = field(default_factory=SurfaceMount)
    gains_units: Literal["normalised", "physical"] = "normalised"
    gain_ranges: GainRanges = field(default_factory=GainRanges)
    twist_frame: Literal["body", "world"] = "body"
    time: Literal["header", "log"] = "header"
    fps: int | float = 100
    dropout_factor: float = 3.0
    contact_threshold: float = 0.5
    approach_s: float = 2.0
    tool: Tool = field(default_factory=Tool)


DEFAULT = documents.to_data(Mapping())
"""The default mapping as the plain data ``load_mapping`` returns."""


def _tare(value, source: str):
    """``ft_tare``: ``auto``, ``none`` or ``{window_s: [t0, t1]}`` with 0 <= t0 < t1."""
    if value in ("auto", "none"):
        return value
    if isinstance(value, dict) and set(value) == {"window_s"}:
        w = value["window_s"]
        if (isinstance(w, list) and len(w) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        for v in w) and 0 <= w[0] < w[1]):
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
    out = documents.to_data(documents.from_dict(Mapping, raw or {}, str(path), error=MappingError))
    out["ft_tare"] = _tare(out["ft_tare"], str(path))
    for gain, (lo, hi) in out["gain_ranges"].items():
        if not 0 <= lo < hi:
            raise MappingError(f"{path}: gain_ranges.{gain}: expected [low, high] with 0 <= low < high, "
                               f"got {[lo, hi]}")
    return out
