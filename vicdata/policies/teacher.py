"""The handcrafted privileged teacher (DESIGN §2)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class HandcraftedTeacher:
    """Gains from the privileged friction and the surface ahead of the tip.

    Rule (normalised gains, 0 = K_min, 1 = K_max):

    * friction schedule: ``s = clip((mu - mu_low) / (mu_high - mu_low), 0, 1)`` with mu the
      true friction at the contact point; ``k_l = k_l_low + (k_l_high - k_l_low) s`` and
      ``k_a = k_a_low + (k_a_high - k_a_low) s``; defaults: k_l 0.5 -> 0.1, k_a 0.5 -> 1.
      Low friction keeps the mid gains; high friction lowers the normal stiffness (less normal
      force, hence less friction torque l mu F_perp) and raises the pitch stiffness (resists the
      torque that remains). Starting from mid rather than from (k_l max, k_a min) keeps k_a far
      above the buckling stiffness l F_perp at low friction.
    * steps: if the surface ahead (within the look-ahead of the privileged height map) rises
      by more than ``step_rise`` towards the vehicle, become compliant along the normal
      (``k_l = 0``) and stiff in pitch (``k_a = 1``) until the step is passed, so that the
      tip is not rammed into the edge and the pitch kick of the edge is resisted.
    """

    mu_low: float = 0.1
    mu_high: float = 0.6
    k_l_low: float = 0.5
    """Normal stiffness at low friction."""
    k_l_high: float = 0.1
    """Normal stiffness at high friction: not the minimum, whose 1.4 N contact hops."""
    k_a_low: float = 0.5
    k_a_high: float = 1.0
    step_rise: float = 0.004
    name: str = "teacher"

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        mu = np.asarray(observation["privileged_friction"])[:, 0]
        s = np.minimum(np.maximum((mu - self.mu_low) / (self.mu_high - self.mu_low), 0.0), 1.0)
        k_l = self.k_l_low + (self.k_l_high - self.k_l_low) * s
        k_a = self.k_a_low + (self.k_a_high - self.k_a_low) * s
        rise = np.asarray(observation["privileged_heights"]).max(axis=1)
        step = rise > self.step_rise
        k_l = np.where(step, 0.0, k_l)
        k_a = np.where(step, 1.0, k_a)
        return np.stack([k_l, k_a], -1)
