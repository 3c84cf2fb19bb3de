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
from pathlib import Path

import yaml

from vicdata.errors import VicdataError

ROLES = ("odometry", "imu", "wrench", "reference", "gains", "surface")
REQUIRED_ROLES = ("odometry", "imu", "wrench")
DATATYPES = {"odometry": "nav_msgs/Odometry", "imu": "sensor_msgs/Imu",
             "wrench": "geometry_msgs/WrenchStamped", "reference": "geometry_msgs/PoseStamped",
             "gains": "std_msgs/Float64MultiArray", "surface": "geometry_msgs/PoseStamped"}
DEFAULT = {
    "topics": {r: f"/vicdata/{r}" for r in ROLES},
    "ft_mount": {"rpy_deg": [0.0, 0.0, 0.0], "translation": [0.0, 0.0, 0.0]},
    "ft_sign": 1,
    "twist_frame": "body",
    "time": "header",
    "fps": 100,
    "dropout_factor": 3.0,
    "contact_threshold": 0.5,
    "approach_s": 2.0,
    "tool": {"tool_mass": 0.005, "tool_arm": 0.45, "pole_length": 0.6, "tip_radius": 0.02},
}
_CHOICES = {"twist_frame": ("body", "world"), "time": ("header", "log"), "ft_sign": (1, -1)}


class MappingError(VicdataError):
    """An invalid mapping file; the message names the key."""


def _merge(default, given, where: str, source: str):
    if not isinstance(given, dict):
        raise MappingError(f"{source}: {where or 'mapping'}: expected a mapping, got {given!r}")
    out = copy.deepcopy(default)
    for key, value in given.items():
        path = f"{where}.{key}" if where else key
        if key not in default:
            raise MappingError(f"{source}: unknown key {path!r} (expected one of {sorted(default)})")
        d = default[key]
        if isinstance(d, dict):
            out[key] = _merge(d, value, path, source)
        elif isinstance(d, list):
            if not isinstance(value, list) or len(value) != len(d) or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
                raise MappingError(f"{source}: key {path!r}: expected a list of {len(d)} numbers, got {value!r}")
            out[key] = [float(v) for v in value]
        elif isinstance(d, str):
            if not isinstance(value, str):
                raise MappingError(f"{source}: key {path!r}: expected a string, got {value!r}")
            out[key] = value
        else:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise MappingError(f"{source}: key {path!r}: expected a number, got {value!r}")
            out[key] = type(d)(value) if isinstance(d, float) else value
        if key in _CHOICES and out[key] not in _CHOICES[key]:
            raise MappingError(f"{source}: key {path!r}: expected one of {_CHOICES[key]}, got {value!r}")
    return out


def load_mapping(path: str | Path | None = None) -> dict:
    """The default mapping, updated from ``path`` if given (strictly validated)."""
    if path is None:
        return copy.deepcopy(DEFAULT)
    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise MappingError(f"{path}: cannot read mapping ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise MappingError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    return _merge(DEFAULT, raw or {}, "", str(path))
