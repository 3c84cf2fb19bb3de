"""The handcrafted privileged teacher (DESIGN §2)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _ramp(x, lo, hi):
    return np.minimum(np.maximum((x - lo) / (hi - lo), 0.0), 1.0)


@dataclass(frozen=True)
class HandcraftedTeacher:
    """Gains from the privileged friction, contact state and surface ahead of the tip.

    Rule (normalised gains, 0 = K_min, 1 = K_max), applied in this order:

    * friction schedule (in contact): piecewise linear in mu, the true friction at the contact
      point, through ``k_l_knots`` / ``k_a_knots`` at ``mu_knots`` (constant outside). High
      friction lowers the normal stiffness (less normal force, hence less friction torque
      l mu F_perp) and raises the pitch stiffness (resists the torque that remains). Low friction
      keeps k_a moderate: the stiffest pitch gain is beyond the free-flight delay bound and only
      the friction of a high-mu contact damps it.
    * uneven surface: ``k_l`` is raised by ``k_l_rough * clip(r / rough_scale, 0, 1)``, r the
      height range of the surface within the look-ahead: on uneven ground a stiffer normal gain
      keeps the tip on the wall, while a flat wall needs none whatever its friction.
    * free flight (tip gap > ``contact_gap``, i.e. during the approach or after losing contact):
      ``k_a = k_a_free`` (inside the delay bound) and ``k_l = k_l_free`` (a stiff normal gain
      brings the tip back to the wall quickly).
    * receding surface: if the surface ahead (privileged height map) falls away from the tool by
      more than ``recede`` the tip would lose contact; ``k_l`` is raised to at least
      ``k_l_recede`` to follow it.
    * steps: if the surface ahead rises by more than ``step_rise`` towards the vehicle, become
      compliant along the normal (``k_l = 0``) and set the pitch stiffness to ``k_a_step``
      until the step is passed, so that the tip is not rammed into the edge.

    The defaults come from a cross-entropy search over these parameters on the training suites
    only (``benchmarks/teacher_search.py``: train-flat, train-step, train-rock), maximising the
    worst margin, family by family, of the return over the nine grid constants, with a penalty
    where a constant dominates in (position RMSE, attitude RMSE, time out of contact); rounded.
    """

    mu_knots: tuple[float, float, float] = (0.1, 0.4, 0.7)
    k_l_knots: tuple[float, float, float] = (0.05, 0.0, 0.0)
    """Normal stiffness at the friction knots."""
    k_a_knots: tuple[float, float, float] = (0.36, 0.37, 0.98)
    """Pitch stiffness at the friction knots."""
    k_l_rough: float = 0.11
    rough_scale: float = 0.0047
    """Height range [m] of the surface ahead at which ``k_l_rough`` is fully added."""
    k_l_free: float = 0.24
    k_a_free: float = 0.37
    contact_gap: float = 0.002
    """Gap [m] above which the tip counts as off the wall for this rule."""
    k_l_recede: float = 0.31
    recede: float = 0.0053
    """Fall-away [m] of the surface within the look-ahead that triggers ``k_l_recede``."""
    step_rise: float = 0.0038
    k_a_step: float = 0.26
    name: str = "teacher"

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        mu = np.asarray(observation["privileged_friction"])[:, 0]
        m, kl, ka = self.mu_knots, self.k_l_knots, self.k_a_knots
        s1, s2 = _ramp(mu, m[0], m[1]), _ramp(mu, m[1], m[2])
        k_l = kl[0] + (kl[1] - kl[0]) * s1 + (kl[2] - kl[1]) * s2
        k_a = ka[0] + (ka[1] - ka[0]) * s1 + (ka[2] - ka[1]) * s2
        heights = np.asarray(observation["privileged_heights"])
        rough = _ramp(heights.max(axis=1) - heights.min(axis=1), 0.0, self.rough_scale)
        k_l = np.minimum(k_l + self.k_l_rough * rough, 1.0)
        free = np.asarray(observation["privileged_gap"])[:, 0] > self.contact_gap
        k_l = np.where(free, self.k_l_free, k_l)
        k_a = np.where(free, self.k_a_free, k_a)
        k_l = np.where(heights.min(axis=1) < -self.recede, np.maximum(k_l, self.k_l_recede), k_l)
        step = heights.max(axis=1) > self.step_rise
        k_l = np.where(step, 0.0, k_l)
        k_a = np.where(step, self.k_a_step, k_a)
        return np.stack([k_l, k_a], -1)
