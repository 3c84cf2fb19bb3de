"""The per-step table of one simulated episode: what the rollout command writes, and what the
evaluation's metrics, the plots and the tests read."""
from __future__ import annotations

import numpy as np
import pandas as pd

from vicdata.config import SimConfig
from vicdata.control.impedance import physical_gains
from vicdata.features.contact import contact_frame_wrench, tool_params


def step_table(steps: dict[str, np.ndarray], cfg: SimConfig) -> pd.DataFrame:
    """Per-step records (T, ...) of one episode -> the rollout table (one row per control step).

    ``in_contact`` is geometric: the ball's gap to the surface below ``cfg.contact.in_contact_gap``
    (1 mm); ``contact_force_n`` is the true tip-wall normal force (simulator truth, mean over the
    control period)."""
    veh = cfg.vehicle
    cw = contact_frame_wrench(steps["wrench"], steps["quaternion"], **tool_params(veh))
    rpy = np.rad2deg(steps["attitude_rpy"])
    gains = physical_gains(steps["gains"], cfg.controller)
    table = {
        "time": steps["time"][:, 0],
        "s_tip": steps["tip_position"][:, 2] - cfg.task.start_height,
        "roll_deg": rpy[:, 0], "pitch_deg": rpy[:, 1], "yaw_deg": rpy[:, 2],
        "pitch_rate_dps": np.rad2deg(steps["angular_velocity"][:, 1]),
        "pitch_error_deg": np.rad2deg(steps["attitude_error"][:, 1]),
        "position_error_m": steps["position_error"][:, 2],
        "normal_error_m": steps["position_error"][:, 0],
        "lateral_error_m": steps["position_error"][:, 1],
        "k_l": gains[:, 0], "k_a": gains[:, 1],
        "action_k_l": steps["action"][:, 0], "action_k_a": steps["action"][:, 1],
        "force_normal": cw["normal"], "force_friction": cw["friction"],
        "friction_true": steps["privileged_friction"][:, 0],
        "gap_m": steps["privileged_gap"][:, 0],
        "in_contact": steps["privileged_gap"][:, 0] < cfg.contact.in_contact_gap,
        "contact_force_n": steps["privileged_contact_force"][:, 0],
    }
    if "reward" in steps:
        table["reward"] = steps["reward"]
    return pd.DataFrame(table)
