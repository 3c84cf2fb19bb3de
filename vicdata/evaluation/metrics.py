"""Per-episode metrics, computed from the rollout table of an episode.

All tracking metrics are over the sliding phase (after the slide starts), where the gains act:

* ``position_rmse_m``: RMS tangential tracking error (sliding + lateral directions);
* ``normal_rmse_m``: RMS signed tip-to-surface distance along the normal (0 while the tip is
  held on the wall; the reference sits δ behind it by design, so this is how contact is kept);
* ``attitude_rmse_deg``: RMS attitude error (rotation angle);
* ``high_friction_pitch_deg``: mean |pitch| on patches with friction >= ``HIGH_FRICTION``;
* ``out_of_contact_s``: time with the tip's geometric gap above ``in_contact_gap`` (1 mm,
  ``ContactConfig``) once contact is commanded;
* ``contact_loss_s``: time in the contact phase — the slide, through which the study asks the
  contact force to stay positive — with the true tip-wall contact force (simulator truth, mean
  over each control period) <= ``CONTACT_FLOOR_N``;
  ``contact_losses``: the number of separate such intervals. Sub-millimetre hops that the 1 mm
  gap cannot see show here;
* ``pitch_rate_rms_dps``: RMS pitch rate while sliding; ``normal_force_mean_n`` and
  ``normal_force_cv`` (std / mean): the true contact force while sliding;
* ``peak_pitch_rate_dps``; ``gain_smoothness``: mean |change of the applied normalised gains|
  per second; ``reward``: the episode's return (``RewardConfig``); ``reward_action``: its
  action-change term ``r_action`` summed over the episode (0 for a constant controller; NaN when
  the per-step records have no reward terms); ``unstable``: terminated early.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from vicdata.config import ContactConfig
from scipy import stats

HIGH_FRICTION = 0.4
CONTACT_FLOOR_N = 0.2
"""A control period whose true contact force is at most this has lost contact [N]."""
METRICS = ("position_rmse_m", "normal_rmse_m", "attitude_rmse_deg", "high_friction_pitch_deg",
           "out_of_contact_s", "contact_loss_s", "contact_losses", "pitch_rate_rms_dps",
           "normal_force_mean_n", "normal_force_cv", "peak_pitch_rate_dps", "gain_smoothness",
           "reward", "reward_action", "unstable")


def lost_contact(force: np.ndarray, phase: np.ndarray) -> np.ndarray:
    """(T,) True where the contact force is at or below the floor inside ``phase``."""
    return (np.asarray(force) <= CONTACT_FLOOR_N) & np.asarray(phase, dtype=bool)


def count_intervals(mask: np.ndarray) -> int:
    """Number of separate runs of True in ``mask``."""
    m = np.asarray(mask, dtype=np.int8)
    return int(((np.diff(m, prepend=0)) == 1).sum())


def episode_metrics(table: pd.DataFrame, steps: dict, terminated: bool, slide_start_s: float,
                    contact_start_s: float, dt: float,
                    in_contact_gap: float = ContactConfig.in_contact_gap) -> dict:
    """The metrics above of one episode from its rollout table and per-step records;
    ``in_contact_gap``: the simulation's ``contact.in_contact_gap``."""
    t = table["time"].to_numpy()
    slide = t >= slide_start_s
    contact_phase = t >= contact_start_s
    e_tan = np.hypot(table["position_error_m"].to_numpy(), table["lateral_error_m"].to_numpy())
    att = np.rad2deg(np.linalg.norm(steps["attitude_error"], axis=1))
    gap = table["gap_m"].to_numpy()
    high = slide & (table["friction_true"].to_numpy() >= HIGH_FRICTION)
    gains = steps["gains"]
    force = table["contact_force_n"].to_numpy()
    lost = lost_contact(force, slide)
    f_slide = force[slide]

    def rms(x):
        return float(np.sqrt(np.mean(x ** 2))) if len(x) else float("nan")

    return {
        "position_rmse_m": rms(e_tan[slide]),
        "normal_rmse_m": rms(gap[slide]),
        "attitude_rmse_deg": rms(att[slide]),
        "high_friction_pitch_deg": float(np.abs(table["pitch_deg"].to_numpy()[high]).mean()) if high.any() else float("nan"),
        "out_of_contact_s": float(((gap > in_contact_gap) & contact_phase).sum() * dt),
        "contact_loss_s": float(lost.sum() * dt),
        "contact_losses": count_intervals(lost),
        "pitch_rate_rms_dps": rms(table["pitch_rate_dps"].to_numpy()[slide]),
        "normal_force_mean_n": float(f_slide.mean()) if len(f_slide) else float("nan"),
        "normal_force_cv": float(f_slide.std() / f_slide.mean()) if len(f_slide) and f_slide.mean() > 0 else float("nan"),
        "peak_pitch_rate_dps": float(np.abs(table["pitch_rate_dps"].to_numpy()).max()) if len(t) else float("nan"),
        "gain_smoothness": float(np.abs(np.diff(gains, axis=0)).sum(1).mean() / dt) if len(gains) > 1 else 0.0,
        "reward": float(table["reward"].sum()) if "reward" in table else float("nan"),
        "reward_action": float(np.sum(steps["r_action"])) if "r_action" in steps else float("nan"),
        "unstable": bool(terminated),
        "steps": int(len(t)),
    }


def mean_ci(x: np.ndarray) -> tuple[float, float]:
    """Mean and the half-width of a 95 % interval (normal approximation, t for small n)."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return float("nan"), float("nan")
    if len(x) == 1:
        return float(x[0]), float("nan")
    half = stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
    return float(x.mean()), float(half)


TRACKING = ("position_rmse_m", "attitude_rmse_deg", "contact_loss_s")
"""The three metrics of the study's "lower left of every constant gain" (all lower is better)."""
