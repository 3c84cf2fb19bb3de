"""The variable impedance law, batch-first.

    w_act = M a_ref - D e_v - K(pi) e_s + C v + g,   K(pi) = K_min + (K_max - K_min) diag(pi)

Only two stiffness entries are learned: the linear stiffness along the surface
normal k_l (task axis x, action 0) and the angular stiffness about pitch k_a
(body axis y, action 1); the others are fixed (``ControllerConfig``). With
M_des = M the closed loop per axis is m e'' + d e' + k e = w_ext, so the
damping is normalised by the mass/inertia, ``d = 2 zeta sqrt(k m)``: every axis
then has damping ratio zeta over the whole gain range (a plain 2 zeta sqrt(k)
would give zeta / sqrt(m) -- 0.38 zeta on translation, 4.7 zeta on pitch).

Frames: translation in the task frame, which for the vertical wall is the
world frame (x = surface normal into the wall, y lateral, z sliding, up);
rotation in the body frame (x roll, y pitch, z yaw). The force goes to the
free joint in world axes, the torque in body axes.
"""
from __future__ import annotations

import numpy as np

from vicdata.config import ControllerConfig
from vicdata.control.rotations import cross

GRAVITY = 9.81


def stiffness(pi: np.ndarray, cfg: ControllerConfig) -> tuple[np.ndarray, np.ndarray]:
    """Normalised gains pi (B, 2) in [0, 1] -> linear (B, 3) and angular (B, 3) stiffness."""
    b = pi.shape[0]
    pi = np.minimum(np.maximum(pi, 0.0), 1.0)
    k_lin = np.empty((b, 3))
    k_ang = np.empty((b, 3))
    k_lin[:, 0] = cfg.k_l_range[0] + (cfg.k_l_range[1] - cfg.k_l_range[0]) * pi[:, 0]
    k_lin[:, 1:] = cfg.k_lin_fixed
    k_ang[:, 1] = cfg.k_a_range[0] + (cfg.k_a_range[1] - cfg.k_a_range[0]) * pi[:, 1]
    k_ang[:, 0], k_ang[:, 2] = cfg.k_ang_fixed
    return k_lin, k_ang


def damping(k: np.ndarray, inertia: np.ndarray, zeta: float) -> np.ndarray:
    """D = 2 zeta sqrt(K M) per axis for stiffness k and mass/inertia of the same shape."""
    return 2.0 * zeta * np.sqrt(k * inertia)


def physical_gains(pi: np.ndarray, cfg: ControllerConfig) -> np.ndarray:
    """(B, 2) normalised -> (B, 2) physical (k_l [N/m], k_a [N m/rad])."""
    k_lin, k_ang = stiffness(pi, cfg)
    return np.stack([k_lin[:, 0], k_ang[:, 1]], -1)


def impedance_wrench(
    pi: np.ndarray,
    pos_err: np.ndarray, vel_err: np.ndarray, acc_ref: np.ndarray,
    att_err: np.ndarray, omega: np.ndarray,
    mass: np.ndarray, inertia: np.ndarray, cfg: ControllerConfig,
) -> np.ndarray:
    """Feedback wrench (B, 6): force (world) and torque (body), *without* gravity feed-forward.

    :param pi: normalised gains (B, 2), (k_l, k_a).
    :param pos_err: p - p_ref (B, 3), world.  :param vel_err: v - v_ref (B, 3), world.
    :param acc_ref: reference acceleration (B, 3), world.
    :param att_err: rotation vector of R_ref^T R (B, 3), body.  :param omega: body rate (B, 3).
    :param mass: the controller's model mass (B,).  :param inertia: its principal inertia (B, 3).
    """
    k_lin, k_ang = stiffness(pi, cfg)
    m = mass[:, None]
    out = np.empty((pi.shape[0], 6))
    out[:, :3] = m * acc_ref - damping(k_lin, m, cfg.zeta) * vel_err - k_lin * pos_err
    # C v = omega x I omega (the angular reference rate is zero)
    out[:, 3:] = (-damping(k_ang, inertia, cfg.zeta) * omega - k_ang * att_err
                  + cross(omega, inertia * omega))
    return out


def gravity_feedforward(mass: np.ndarray) -> np.ndarray:
    """g term of the law: (B, 6) hover wrench, added after saturation."""
    w = np.zeros((mass.shape[0], 6))
    w[:, 2] = mass * GRAVITY
    return w
