"""The dataset schema: which signals a vicdata dataset stores, under which LeRobot feature names.

Raw signals keep the simulator's observation keys: deployable ones as ``observation.<key>``,
privileged ones as ``privileged.<key>``; the student features computed by the feature pipeline
are ``observation.state`` and the teacher's action is ``action`` (LeRobot naming, so LeRobot
policies can train on the data too). Flight logs fill the same columns; what a flight cannot
know (``privileged.*``, ``teacher.action``) is absent there, never zero-filled.
"""
from __future__ import annotations

import numpy as np

from vicdata.data.provenance import SOURCE, SOURCE_FEATURE, source_columns
from vicdata.features.catalogue import feature_set
from vicdata.features.pipeline import FeaturePipeline
from vicdata.sim.episode import DEPLOYABLE_KEYS, PRIVILEGED_KEYS

_NAMES = {
    "position": ["x", "y", "z"], "tip_position": ["x", "y", "z"], "quaternion": ["w", "x", "y", "z"],
    "attitude_rpy": ["roll", "pitch", "yaw"], "linear_velocity": ["x", "y", "z"],
    "angular_velocity": ["x", "y", "z"], "imu_accel": ["x", "y", "z"], "imu_gyro": ["x", "y", "z"],
    "wrench": ["fx", "fy", "fz", "tx", "ty", "tz"], "reference_position": ["x", "y", "z"],
    "reference_velocity": ["x", "y", "z"], "position_error": ["x", "y", "z"],
    "attitude_error": ["x", "y", "z"], "gains": ["k_l", "k_a"], "normal": ["x", "y", "z"],
    "heights": ["ahead_0", "ahead_2cm", "ahead_5cm", "ahead_10cm"],
    "friction_ahead": ["ahead_0", "ahead_2cm", "ahead_5cm", "ahead_10cm"],
}
_DIMS = {"position": 3, "tip_position": 3, "quaternion": 4, "attitude_rpy": 3, "linear_velocity": 3,
         "angular_velocity": 3, "imu_accel": 3, "imu_gyro": 3, "wrench": 6, "reference_position": 3,
         "reference_velocity": 3, "position_error": 3, "attitude_error": 3, "gains": 2,
         "friction": 1, "normal": 3, "heights": 4, "gap": 1, "in_contact": 1, "contact_force": 1,
         "friction_ahead": 4}
BOOL_SIGNALS = {"privileged.in_contact", "next.done"}


def signal_columns() -> dict[str, str]:
    """Dataset column -> observation key, for every stored raw signal."""
    cols = {f"observation.{k}": k for k in DEPLOYABLE_KEYS if k != "time"}
    cols.update({f"privileged.{k[len('privileged_'):]}": k for k in PRIVILEGED_KEYS})
    return cols


SCHEMA_VERSION = 3
"""Version of what a generated dataset holds (2: with :data:`ENV_STATE` and ``vicdata.source``;
3: ``observation.reference_velocity`` is the time derivative of the position reference, as an
ingested flight's is, during the press too)."""
ENV_STATE = "observation.environment_state"
"""LeRobot's key for non-image observations of the environment (ACT, diffusion and TD-MPC need it
or an image): the ``environment-state`` feature set, deployable signals only."""


def env_state_pipeline(contact: dict | None = None, fps: float = 100.0):
    """The fixed pipeline of :data:`ENV_STATE`, projecting with the tool parameters ``contact``
    (a pipeline spec's ``contact``; default the simulated vehicle's)."""
    if contact is None:
        return FeaturePipeline.named("environment-state", fps)
    spec = feature_set("environment-state")
    spec["contact"] = dict(contact)
    return FeaturePipeline(spec, fps)


def env_state_feature() -> dict:
    names = [f["name"] for f in feature_set("environment-state")["features"]]
    return {"dtype": "float32", "shape": [len(names)], "names": names}


def sim_features(state_names: list[str]) -> dict[str, dict]:
    """LeRobot ``features`` of a simulated dataset (without the five default columns)."""
    feats = {
        "observation.state": {"dtype": "float32", "shape": [len(state_names)], "names": list(state_names)},
        ENV_STATE: env_state_feature(),
        "action": {"dtype": "float32", "shape": [2], "names": ["k_l", "k_a"]},
        SOURCE: dict(SOURCE_FEATURE),
    }
    for col, key in signal_columns().items():
        short = col.split(".", 1)[1]
        dtype = "bool" if col in BOOL_SIGNALS else "float32"
        feats[col] = {"dtype": dtype, "shape": [_DIMS[short]], "names": _NAMES.get(short)}
    feats["teacher.action"] = {"dtype": "float32", "shape": [2], "names": ["k_l", "k_a"]}
    feats["next.reward"] = {"dtype": "float32", "shape": [1], "names": None}
    feats["next.done"] = {"dtype": "bool", "shape": [1], "names": None}
    return feats


def episode_columns(steps: dict[str, np.ndarray], state: np.ndarray, env_state: np.ndarray,
                    source: tuple[int, int]) -> dict[str, np.ndarray]:
    """One simulated episode's per-step records (T, ...) -> dataset columns (T, D); ``source`` is
    (the writing run's key, the episode's index in it)."""
    t = len(state)
    out = {"observation.state": state, ENV_STATE: env_state, "action": steps["action"],
           SOURCE: source_columns(source[0], source[1], t)}
    for col, key in signal_columns().items():
        out[col] = steps[key]
    out["teacher.action"] = steps["action"]
    out["next.reward"] = steps["reward"]
    done = np.zeros(t, dtype=bool)
    if t:
        done[-1] = True
    out["next.done"] = done            # the last frame; provenance records whether it was unstable
    return out
