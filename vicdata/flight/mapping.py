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
from pathlib import Path

import yaml

from vicdata.config import ControllerConfig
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
    "ft_tare": "auto",
    "surface_mount": {"rpy_deg": [0.0, 0.0, 0.0]},
    "gains_units": "normalised",
    "gain_ranges": {"k_l": list(map(float, ControllerConfig.k_l_range)),
                    "k_a": list(map(float, ControllerConfig.k_a_range))},
    "twist_frame": "body",
    "time": "header",
    "fps": 100,
    "dropout_factor": 3.0,
    "contact_threshold": 0.5,
    "approach_s": 2.0,
    "tool": {"tool_mass": 0.005, "tool_arm": 0.45, "pole_length": 0.6, "tip_radius": 0.02},
}
_CHOICES = {"twist_frame": ("body", "world"), "time": ("header", "log"), "ft_sign": (1, -1),
            "gains_units": ("normalised", "physical")}


def _tare(value, source: str):
    """``ft_tare``: ``auto``, ``none`` or ``{window_s: [t0, t1]}`` with 0 <= t0 < t1."""
    if value in ("auto", "none"):
        return value
    if isinstance(value, dict) and set(value) == {"window_s"}:
        w = value["window_s"]
        if (isinstance(w, list) and len(w) == 2 and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                                        for v in w) and 0 <= w[0] < w[1]):
            return {"window_s": [float(w[0]), float(w[1])]}
    raise MappingError(f"{source}: key 'ft_tare': expected auto, none or {{window_s: [t0, t1]}} with "
                       f"0 <= t0 < t1 [s], got {value!r}")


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
        if key == "ft_tare" and not where:
            out[key] = _tare(value, source)
            continue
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
    out = _merge(DEFAULT, raw or {}, "", str(path))
    for gain, (lo, hi) in out["gain_ranges"].items():
        if not 0 <= lo < hi:
            raise MappingError(f"{path}: key 'gain_ranges.{gain}': expected [low, high] with 0 <= low < high, "
                               f"got {[lo, hi]}")
    return out
