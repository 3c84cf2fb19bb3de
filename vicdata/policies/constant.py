"""Constant-gain baseline."""
from __future__ import annotations

import math

import numpy as np

from vicdata.policies.base import PolicyError, batch_size


class ConstantPolicy:
    """Always the same normalised gains; ``ConstantPolicy(0.5, 0.5)`` is the mid-gain baseline."""

    def __init__(self, k_l: float, k_a: float):
        for name, v in (("KL", k_l), ("KA", k_a)):
            if not math.isfinite(v) or not 0.0 <= v <= 1.0:
                raise PolicyError(f"constant policy: {name}={v!r} is outside [0, 1] "
                                  "(the policy's own action scale)")
        self.gains = np.array([k_l, k_a], dtype=np.float64)
        self.name = f"constant:{k_l:g},{k_a:g}"

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        return np.tile(self.gains, (batch_size(observation), 1))
