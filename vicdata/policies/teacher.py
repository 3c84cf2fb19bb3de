"""The handcrafted privileged teacher (DESIGN §2)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vicdata.config import ContactConfig, ControllerConfig, TaskConfig


def _ramp(x, lo, hi):
    return np.minimum(np.maximum((x - lo) / (hi - lo), 0.0), 1.0)


@dataclass(frozen=True)
class HandcraftedTeacher:
    """Gains from the privileged friction, contact state and surface ahead of the tip.

    Rule (normalised gains, 0 = K_min, 1 = K_max), applied in this order. The study's task
    has three criteria (track, keep the contact force positive, stay stable): the rule meets
    the second first and spends what is left on the lowest tilt (issue 11).

    * friction schedule (in contact): piecewise linear in mu, the true friction at the contact
      point, through ``k_l_knots`` / ``k_a_knots`` at ``mu_knots`` (constant outside). High
      friction lowers the normal stiffness (less normal force, hence less friction torque
      l mu F_perp) and raises the pitch stiffness as far as stability allows: the stiffest
      pitch gain is beyond the free-flight delay bound and only the friction of a high-mu
      contact damps it (on a low-friction wall k_a 0.8 already limit-cycles).
    * contact floor: ``k_l`` never drops below the stiffness whose steady normal force is
      ``hold_force_n`` (F = k_l delta in series with the tip's compliance). Chosen from
      single-friction probe walls while the press still carried its rate (k_l 0 lost contact
      ~0.55 s per slide, 0.1 ~0.1 s, 0.2 none); with the quasi-static press the same probe
      (``benchmarks/teacher_probe.log``) holds contact at k_l 0 wherever k_a is below its limit
      cycle, so on flat walls the floor now costs tilt for nothing — to be re-tuned (issue 11).
    * uneven surface: ``k_l`` is raised by ``k_l_rough * clip(r / rough_scale, 0, 1)``, r the
      height range of the surface within the look-ahead.
    * free flight (tip gap > ``contact_gap``, i.e. during the approach or after losing contact):
      ``k_a = k_a_free`` (inside the delay bound) and ``k_l = k_l_free``.
    * receding surface: if the surface ahead falls away by more than ``recede`` the tip would
      lose contact; ``k_l`` is raised to at least ``k_l_recede`` to follow it.
    * steps: if the surface ahead rises by more than ``step_rise`` towards the vehicle, ``k_l``
      drops to the contact floor (compliant, but still pressing) and the pitch stiffness to
      ``k_a_step`` until the step is passed, so that the tip is not rammed into the edge.

    The friction schedule and the floor come from a grid of constant gains on single-friction
    probe walls (mu 0.1 / 0.3 / 0.5 / 0.7, fresh seeds; none of them a held-out wall): at each
    friction the lowest tilt among the gains that kept contact through the slide and whose
    pitch-rate RMS stayed under 3 deg/s. The terrain parameters are those of the session-3
    search on the training suites (``benchmarks/teacher_search.py``), except ``k_l_recede``
    (0.31 -> 0.5), ``k_a_step`` (0.26 -> 0.4) and ``step_rise`` (3.8 -> 8 mm: rock-like ground
    rises by more than 3.8 mm within 10 cm everywhere), re-chosen on train-rock (fresh seeds) for
    contact first, then tilt. A feedback term on the true contact force (raise k_l when it
    drops) was tried and changed nothing measurable: the 2 Hz gain filter is slower than a
    stick-slip hop, so the floor has to be there before the hop.
    """

    mu_knots: tuple[float, float, float] = (0.1, 0.4, 0.7)
    k_l_knots: tuple[float, float, float] = (0.2, 0.2, 0.2)
    """Normal stiffness at the friction knots (the contact floor lifts it where lower)."""
    k_a_knots: tuple[float, float, float] = (0.6, 0.7, 1.0)
    """Pitch stiffness at the friction knots."""
    hold_force_n: float = 3.0
    """Steady normal force [N] that the contact floor guarantees on a flat wall."""
    k_l_range: tuple[float, float] = ControllerConfig.k_l_range
    """The controller's k_l range [N/m], to turn forces into gains (the config's default)."""
    penetration: float = TaskConfig.penetration
    """delta [m] (the config's default)."""
    contact_stiffness: float = ContactConfig.stiffness
    """Nominal tip contact stiffness [N/m] (the config's default)."""
    k_l_rough: float = 0.11
    rough_scale: float = 0.0047
    """Height range [m] of the surface ahead at which ``k_l_rough`` is fully added."""
    k_l_free: float = 0.24
    k_a_free: float = 0.37
    contact_gap: float = 0.002
    """Gap [m] above which the tip counts as off the wall for this rule."""
    k_l_recede: float = 0.5
    recede: float = 0.0053
    """Fall-away [m] of the surface within the look-ahead that triggers ``k_l_recede``."""
    step_rise: float = 0.008
    k_a_step: float = 0.4
    name: str = "teacher"

    def contact_floor(self) -> float:
        """The normalised k_l whose steady normal force on a flat wall is ``hold_force_n``:
        k delta k_c / (k + k_c) = F  ->  k = F k_c / (delta k_c - F)."""
        f, kc = self.hold_force_n, self.contact_stiffness
        k = f * kc / (self.penetration * kc - f)
        lo, hi = self.k_l_range
        return float(np.clip((k - lo) / (hi - lo), 0.0, 1.0))

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        mu = np.asarray(observation["privileged_friction"])[:, 0]
        m, kl, ka = self.mu_knots, self.k_l_knots, self.k_a_knots
        s1, s2 = _ramp(mu, m[0], m[1]), _ramp(mu, m[1], m[2])
        k_l = kl[0] + (kl[1] - kl[0]) * s1 + (kl[2] - kl[1]) * s2
        k_a = ka[0] + (ka[1] - ka[0]) * s1 + (ka[2] - ka[1]) * s2
        floor = self.contact_floor()
        k_l = np.maximum(k_l, floor)
        heights = np.asarray(observation["privileged_heights"])
        rough = _ramp(heights.max(axis=1) - heights.min(axis=1), 0.0, self.rough_scale)
        k_l = np.minimum(k_l + self.k_l_rough * rough, 1.0)
        free = np.asarray(observation["privileged_gap"])[:, 0] > self.contact_gap
        k_l = np.where(free, self.k_l_free, k_l)
        k_a = np.where(free, self.k_a_free, k_a)
        k_l = np.where(heights.min(axis=1) < -self.recede, np.maximum(k_l, self.k_l_recede), k_l)
        step = heights.max(axis=1) > self.step_rise
        k_l = np.where(step, floor, k_l)
        k_a = np.where(step, self.k_a_step, k_a)
        return np.stack([k_l, k_a], -1)
