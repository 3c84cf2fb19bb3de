"""Force-torque sensor processing, batch-first: tool-gravity compensation and projection of the
measured wrench into the contact frame T.

MuJoCo's ``force``/``torque`` sensors at the pole root report the wrench the
vehicle body exerts on the pole, in the sensor frame (= body axes). With the
pole quasi-static, the wall's force on the tool is F_c = -F_s - m_tool g, and
its moment about the sensor is tau_c = -tau_s - r_tool x (m_tool g).

The contact frame T is the surface frame known to the vehicle from its map:
x the surface normal pointing into the wall, y lateral, z the sliding direction
(up). For the study's vertical wall T is the world frame. Reported:
``normal`` = force pressing the tool onto the wall (>= 0 in contact) and
``friction`` = tangential force resisting the upward slide (>= 0 while sliding up),
so friction / normal = mu while sliding.
"""
from __future__ import annotations

import numpy as np

from vicdata.control.rotations import quat_to_mat, rotate
from vicdata.control.impedance import GRAVITY

def tool_params(vehicle) -> dict[str, float]:
    """Mass outboard of the F/T sensor and the distance of its centre from the sensor."""
    return {"tool_mass": vehicle.tool_mass, "tool_arm": vehicle.pole_length - vehicle.sensor_offset}


WORLD_T = np.eye(3)
"""Rows: the contact frame's axes in world coordinates (normal, lateral, sliding)."""


RATIO_MIN_NORMAL = 0.3
"""Normal force [N] below which the friction ratio F_par / F_perp reads 0 (not pressing)."""
RATIO_LIMIT = 1.5
"""|F_par / F_perp| is clipped here (Coulomb bounds it by mu; impacts do not)."""


def free_flight_load(quat: np.ndarray, tool_mass: float, tool_arm: float) -> np.ndarray:
    """(B, 6) what the sensor reads with nothing touching the tool (quasi-static): the force and
    moment that hold the tool's weight, in body axes, for body attitudes ``quat`` (B, 4) in a
    frame whose z is up."""
    R = quat_to_mat(quat)
    tool_weight = tool_mass * np.einsum("bji,j->bi", R, np.array([0.0, 0.0, -GRAVITY]))   # body axes
    arm = np.zeros_like(tool_weight)
    arm[:, 0] = tool_arm
    return -np.concatenate([tool_weight, np.cross(arm, tool_weight)], 1)


def contact_frame_wrench(wrench: np.ndarray, quat: np.ndarray, tool_mass: float,
                         tool_arm: float, frame: np.ndarray = WORLD_T) -> dict[str, np.ndarray]:
    """Sensor-frame F/T readings (B, 6) and body attitude (B, 4) -> contact-frame quantities.

    :param tool_arm: distance from the sensor to the tool's centre of mass along body x [m].
    :returns: ``normal`` (B,), ``friction`` (B,), ``lateral`` (B,), ``ratio`` (B,) = friction /
        normal while pressing (a sliding contact's friction coefficient), ``force`` (B, 3) and
        ``moment`` (B, 3): the wall's force on the tool and its moment about the sensor, in T.
    """
    R = quat_to_mat(quat)
    contact_body = -(wrench[:, :6] - free_flight_load(quat, tool_mass, tool_arm))
    force_body, moment_body = contact_body[:, :3], contact_body[:, 3:]
    force = rotate(R, force_body) @ frame.T
    moment = rotate(R, moment_body) @ frame.T
    normal, friction = -force[:, 0], -force[:, 2]
    pressing = normal > RATIO_MIN_NORMAL
    ratio = np.where(pressing, friction / np.where(pressing, normal, 1.0), 0.0)
    return {"normal": normal, "friction": friction, "lateral": force[:, 1],
            "ratio": np.clip(ratio, -RATIO_LIMIT, RATIO_LIMIT), "force": force, "moment": moment}
