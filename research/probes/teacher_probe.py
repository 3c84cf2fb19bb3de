"""Constant gains on single-friction probe walls (not training or held-out walls): which
(k_l, k_a) keep contact through the slide, and at what tilt and pitch-rate RMS.
The teacher's schedule is read off this table: at each friction the lowest tilt among the
gains that hold contact without a pitch limit cycle.

    python research/probes/teacher_probe.py MUS KLS KAS SEEDS
    python research/probes/teacher_probe.py 0.1,0.3,0.5,0.7 0,0.05,0.1,0.2 0.6,0.8,1.0 3
"""
from __future__ import annotations

import itertools
import sys

import numpy as np

from vicdata.config import SimConfig
from vicdata.evaluation.metrics import episode_metrics
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import parse_surfaces


class PerEpisodeConstant:
    """A constant-gain policy with one (k_l, k_a) per episode of the batch."""
    name = "per-episode constant"

    def __init__(self, gains):
        self.gains = np.asarray(gains, dtype=float)

    def act(self, observation):
        return self.gains.copy()


def main(mus, kls, kas, n_seeds: int) -> None:
    cfg = SimConfig()
    seeds = list(range(100, 100 + n_seeds))
    combos = list(itertools.product(mus, kls, kas, seeds))
    walls = {m: parse_surfaces(f"name: probe-{m}\npatches:\n- {{length: 3.0, friction: {m}}}\n")[0] for m in mus}
    res = run_batch([walls[c[0]] for c in combos], [c[3] for c in combos],
                    PerEpisodeConstant([[c[1], c[2]] for c in combos]), cfg)
    rows: dict[tuple, list] = {}
    for c, r in zip(combos, res):
        tab = step_table(r.steps, cfg)
        m = episode_metrics(tab, r.steps, r.terminated, cfg.task.slide_start_s, cfg.task.contact_start_s,
                            cfg.task.control_dt)
        m["pitch"] = float(tab["pitch_deg"][tab["time"] > cfg.task.slide_start_s + 1.5].abs().mean())
        rows.setdefault(c[:3], []).append(m)
    print(f"{n_seeds} episodes each (seeds {seeds[0]}-{seeds[-1]}), physics dt {cfg.task.physics_dt * 1e3:g} ms")
    print(" mu   k_l  k_a | lost [s] losses |pitch| [deg] rate RMS [deg/s] F_n CV  return unstable")
    for k, ms in rows.items():
        a = {q: float(np.mean([m[q] for m in ms])) for q in ("contact_loss_s", "contact_losses", "pitch",
                                                           "pitch_rate_rms_dps", "normal_force_cv", "reward", "unstable")}
        print(f"{k[0]:.2f} {k[1]:.2f} {k[2]:.2f} | {a['contact_loss_s']:7.3f} {a['contact_losses']:6.1f} "
              f"{a['pitch']:12.2f} {a['pitch_rate_rms_dps']:16.1f} {a['normal_force_cv']:6.2f} {a['reward']:7.0f} "
              f"{a['unstable']:.2f}")


if __name__ == "__main__":
    args = sys.argv[1:] or ["0.1,0.3,0.5,0.7", "0,0.05,0.1,0.2", "0.6,0.8,1.0", "3"]
    main(*[[float(x) for x in a.split(",")] for a in args[:3]], int(args[3]))
