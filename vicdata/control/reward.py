"""The fine-tuning reward, batch-first, with each term reported."""
from __future__ import annotations

import numpy as np

from vicdata.config import RewardConfig

_EPS = 1e-6
TERMS = ("r_attitude", "r_position", "r_distance", "r_rate", "r_action", "r_contact")
"""The reward's terms, in the order they are reported."""


def reward_terms(att_err: np.ndarray, pos_err: np.ndarray, gap: np.ndarray, omega: np.ndarray,
                 action: np.ndarray, prev_action: np.ndarray, cfg: RewardConfig,
                 contact_force: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Each penalty of r = -l_R|e_R|^2 - l_p|e_p|^2 - l_d d^2 - l_w|w|^2 - l_a|a/|a| - a_/|a_||^2
    - l_c (max(0, F_min - F)/F_min)^2.

    ``gap`` (B,) is the tip-surface distance along the normal, d (0 in contact); ``pos_err`` is
    the tangential tracking error (the reference sits ``penetration`` behind the wall by design,
    so the normal component is left to d). ``contact_force`` (B,) is the true tip-wall normal
    force F, NaN where contact is not commanded (no penalty there); the last term prices the
    study's second criterion, a contact force kept positive: it costs l_c per control period
    with the tool off the wall and nothing above F_min, so chattering costs more than holding on.
    Returns the signed contributions (B,) and their sum under ``"reward"``."""
    def unit(a):
        return a / (np.sqrt((a * a).sum(-1, keepdims=True)) + _EPS)
    d = np.maximum(gap, 0.0)
    turn = unit(action) - unit(prev_action)
    terms = {
        "r_attitude": -cfg.attitude * (att_err * att_err).sum(-1),
        "r_position": -cfg.position * (pos_err * pos_err).sum(-1),
        "r_distance": -cfg.distance * d * d,
        "r_rate": -cfg.rate * (omega * omega).sum(-1),
        "r_action": -cfg.action * (turn * turn).sum(-1),
    }
    if contact_force is None:
        short = np.zeros(len(d))
    else:
        f = np.asarray(contact_force, dtype=float)
        short = np.where(np.isfinite(f), np.minimum(np.maximum((cfg.contact_floor_n - f) / cfg.contact_floor_n,
                                                               0.0), 1.0), 0.0)
    terms["r_contact"] = -cfg.contact * short * short
    terms["reward"] = sum(terms.values())
    return terms
