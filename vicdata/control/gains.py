"""Safety layers on the policy output: low-pass, then slew-rate limit, then bounds."""
from __future__ import annotations

import math

import numpy as np

from vicdata.config import ControllerConfig


def lowpass_alpha(cutoff_hz: float, dt: float) -> float:
    """Coefficient of the discrete first-order low-pass y += alpha (u - y).

    Exact discretisation of tau y' = u - y with tau = 1 / (2 pi f_c) under a
    zero-order hold: alpha = 1 - exp(-dt / tau). ``cutoff_hz <= 0`` disables it."""
    if cutoff_hz <= 0:
        return 1.0
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz * dt)


def filter_gains(previous: np.ndarray, command: np.ndarray, cfg: ControllerConfig,
                 dt: float) -> np.ndarray:
    """Next applied normalised gains (B, 2) from the previous applied ones and the command."""
    command = np.where(np.isfinite(command), command, previous)   # a NaN command holds the gains
    command = np.minimum(np.maximum(command, 0.0), 1.0)
    change = lowpass_alpha(cfg.gain_cutoff_hz, dt) * (command - previous)
    step = cfg.gain_slew_per_s * dt
    return previous + np.minimum(np.maximum(change, -step), step)
