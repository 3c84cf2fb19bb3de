"""How much an instant recovery reflex could save where the tool leaves the wall.

    python research/probes/recovery_reflex.py FAMILY GAP_M K_L POLICY ...
    python research/probes/recovery_reflex.py val-step-down 0.002 0.8 teacher models/bc-force-all

Flies each policy on the 16 validation walls of FAMILY (the walls and episode seeds of
``research/probes/teacher_validation.py``) twice: as it is, and with an ideal, privileged reflex on
top — whenever the true tip gap exceeds GAP_M while sliding, the commanded k_l is at least K_L
(normalised), from the first period in which it does. The reflex is the upper bound of anything a
reactive student could do after the tool has left the wall: the command still passes the
controller's 2 Hz gain filter. Prints contact loss, the d^2 (distance) and contact reward terms
and the paired difference the reflex makes.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

sys.path.insert(0, str(Path(__file__).parent))
from teacher_validation import episodes, policy  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.evaluation.paired import paired  # noqa: E402

N_WALLS = 16


class Reflex:
    """``inner`` with k_l raised to at least ``k_l`` wherever the true gap exceeds ``gap`` after ``t0``."""

    def __init__(self, inner, gap: float, k_l: float, t0: float):
        self.inner, self.gap, self.k_l, self.t0 = inner, gap, k_l, t0
        self.name = f"{inner.name} + reflex"

    def act(self, obs):
        a = np.array(self.inner.act(obs), dtype=float)
        t = np.asarray(obs["time"]).reshape(-1)
        off = (np.asarray(obs["privileged_gap"])[:, 0] > self.gap) & (t > self.t0)
        a[:, 0] = np.where(off, np.maximum(a[:, 0], self.k_l), a[:, 0])
        return a


def main(family: str, gap: float, k_l: float, names: list[str]) -> pd.DataFrame:
    t0 = SimConfig().task.slide_start_s
    rows = []
    for name in names:
        rows += episodes(policy(name), family, N_WALLS, name)
        rows += episodes(Reflex(policy(name), gap, k_l, t0), family, N_WALLS, f"{name} + reflex")
    t = pd.DataFrame(rows)
    cols = ["contact_loss_s", "contact_losses", "high_friction_pitch_deg", "reward", "r_distance", "r_contact", "r_action"]
    pd.set_option("display.width", 200)
    print(t.groupby("policy")[cols].mean().round(3).to_string())
    for name in names:
        d, c = (paired(t, f"{name} + reflex", name, k) for k in ("reward", "contact_loss_s"))
        print(f"{name}: the reflex changes the return by {d.mean:+.1f} ± {d.half:.1f}, contact lost by "
              f"{c.mean:+.3f} ± {c.half:.3f} s (paired, n = {c.n})")
    return t


if __name__ == "__main__":
    a = sys.argv[1:]
    if len(a) < 4:
        sys.exit(__doc__)
    main(a[0], float(a[1]), float(a[2]), a[3:])
