"""First-order low-pass, one definition for online (step by step) and offline (vectorised).

    y_0 = x_0,   y_k = y_{k-1} + alpha (x_k - y_{k-1}),   alpha = 1 - exp(-2 pi f_c / fps)

the exact zero-order-hold discretisation of tau y' = x - y with tau = 1 / (2 pi f_c): DC gain 1
and, for a unit step, y_k = 1 - (1 - alpha)^(k+1) after the first sample."""
from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter


def alpha(cutoff_hz: float, fps: float) -> float:
    if cutoff_hz <= 0:
        return 1.0
    return 1.0 - math.exp(-2.0 * math.pi * cutoff_hz / fps)


def step(previous: np.ndarray | None, x: np.ndarray, a: float) -> np.ndarray:
    """One online update; ``previous`` None starts the filter at ``x``."""
    if previous is None:
        return np.array(x, dtype=np.float64, copy=True)
    return previous + a * (x - previous)


def filter_offline(x: np.ndarray, a: float) -> np.ndarray:
    """The same filter over a whole episode x (T, ...) along axis 0."""
    x = np.asarray(x, dtype=np.float64)
    if a >= 1.0 or len(x) == 0:
        return x.copy()
    zi = (1.0 - a) * x[:1]
    y, _ = lfilter([a], [1.0, -(1.0 - a)], x, axis=0, zi=zi)
    return y
