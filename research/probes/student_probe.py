"""Where a student's imitation goes wrong on a validation flat wall (research/flat-wall-run-away.md).

    python research/probes/student_probe.py MODEL_DIR [WALL]      # WALL: index into val-flat (default 2)

Runs the student twice on the wall and seed of ``research/probes/teacher_validation.py``: as a shadow
in the teacher's loop (the teacher flies, the student only reads the same observations) and in
its own loop. Prints k_l and the normal force over the slide (t >= 4.5 s) for both, then, at the
student's own states of 8-14 s, each input put back at its value on the teacher's states (and
the converse): what moves the student's gain between the two loops.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from teacher_validation import policy, walls  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.sim.batched import run_batch  # noqa: E402
from vicdata.sim.table import step_table  # noqa: E402

SLIDE_S = 4.5
WINDOW = slice(800, 1400)
"""Control steps 8-14 s: the steady slide the input swap reads."""


def fly(model: str, wall, seed: int, shadow: bool, cfg: SimConfig):
    """(step table, (T, F) features the student read, (T,) its normalised k_l)."""
    student, feats, k_l = policy(model), [], []
    teacher = policy("teacher")

    class Probe:
        def act(self, obs):
            gains, x = student.step(obs)
            feats.append(x[0].copy())
            k_l.append(float(gains[0, 0]))
            return teacher.act(obs) if shadow else gains

    res = run_batch([wall], [seed], Probe(), cfg, nthread=1)[0]
    return step_table(res.steps, cfg), np.array(feats), np.array(k_l), student


def main(model: str, index: int = 2) -> None:
    cfg = SimConfig()
    wall, seed = walls("val-flat", 8)[index], 7000 + index
    lo, hi = cfg.controller.k_l_range
    t_sh, x_sh, k_sh, student = fly(model, wall, seed, True, cfg)
    t_own, x_own, k_own, _ = fly(model, wall, seed, False, cfg)
    on = t_sh.time.values >= SLIDE_S
    own = t_own.time.values >= SLIDE_S
    print(f"{wall.name} (seed {seed}), t >= {SLIDE_S} s:")
    print(f"  teacher:                 k_l {t_sh.k_l[on].mean():6.1f} N/m, normal force {t_sh.contact_force_n[on].mean():.2f} N")
    print(f"  student, teacher's loop: k_l {lo + (hi - lo) * k_sh[:len(on)][on].mean():6.1f} N/m (what it would command)")
    print(f"  student, its own loop:   k_l {t_own.k_l[own].mean():6.1f} N/m, normal force {t_own.contact_force_n[own].mean():.2f} N")
    a, b = x_own[WINDOW], x_sh[WINDOW]

    def k(x):
        return lo + (hi - lo) * student.predict(x)[:, 0].mean()

    print(f"\nnetwork k_l (before its output filter) at 8-14 s: own states {k(a):.1f}, teacher's states {k(b):.1f} N/m")
    for j, name in enumerate(student.pipeline.names):
        mine = a.copy()
        mine[:, j] = (a[:, j] - a[:, j].mean()) / max(a[:, j].std(), 1e-12) * b[:, j].std() + b[:, j].mean()
        theirs = b.copy()
        theirs[:, j] = a[:, j]
        print(f"  {name:24s} own {a[:, j].mean():9.4f} teacher's {b[:, j].mean():9.4f}   own states with the "
              f"teacher's: {k(mine):6.1f}   teacher's states with its own: {k(theirs):6.1f}")


if __name__ == "__main__":
    args = sys.argv[1:]
    if not args:
        sys.exit(__doc__)
    main(args[0], int(args[1]) if len(args) > 1 else 2)
