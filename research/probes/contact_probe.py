"""Where a student loses contact, and what its teacher would have commanded there
(research/flat-wall-run-away.md, research/look-ahead-on-rock.md).

    python research/probes/contact_probe.py FAMILY POLICY ...   # FAMILY: val-rock, val-step-down, ...

Flies each policy on the 16 validation walls of FAMILY (the walls and episode seeds of
``research/probes/teacher_validation.py``) in its own loop while the handcrafted teacher labels the
same observations (it reads them, it does not fly). Prints, over the slide (t >= 4.5 s), the
policy's k_l action and the teacher's label (normalised, 0..1), the same in the 0.3 s before
each contact loss (the true contact force falling to 0.2 N or below) and during the losses,
the time lost and the mean normal force; then, over the sliding phase of the contact metrics
(t >= ``slide_start_s``, the window of ``contact_loss_s``), the time lost and the mean true contact
force on slippery (mu < 0.4) and on grippy ground.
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
BEFORE_S = 0.3
GRIPPY_MU = 0.4
"""Friction from which ground counts as grippy (the high-friction tilt's threshold)."""
N_WALLS = 16


class Labelled:
    """The policy flies; the teacher's action on the same observation is recorded."""

    def __init__(self, name: str):
        self.flown, self.teacher, self.labels = policy(name), policy("teacher"), []

    def act(self, obs):
        self.labels.append(np.asarray(self.teacher.act(obs)).copy())
        return self.flown.act(obs)


def probe(name: str, family: str, cfg: SimConfig) -> dict:
    ws = walls(family, N_WALLS)
    flier = Labelled(name)
    res = run_batch(ws, [7000 + i for i in range(N_WALLS)], flier, cfg, nthread=1)
    labels = np.stack(flier.labels, 1)[..., 0]                       # (B, T) teacher's k_l
    before = int(round(BEFORE_S / cfg.task.control_dt))
    out = {k: [] for k in ("own", "label", "own_before", "label_before", "own_lost", "label_lost",
                           "lost_s", "force_n", "lost_slippery_s", "lost_grippy_s", "force_slippery_n",
                           "force_grippy_n")}
    for i, r in enumerate(res):
        tab = step_table(r.steps, cfg)
        own, label = tab.action_k_l.to_numpy(), labels[i, :len(tab)]
        slide = tab.time.to_numpy() >= SLIDE_S
        lost = (tab.contact_force_n.to_numpy() <= 0.2) & slide
        out["own"].append(own[slide].mean())
        out["label"].append(label[slide].mean())
        out["force_n"].append(tab.force_normal.to_numpy()[slide].mean())
        out["lost_s"].append(lost.sum() * cfg.task.control_dt)
        if lost.any():
            out["own_lost"].append(own[lost].mean())
            out["label_lost"].append(label[lost].mean())
        sliding = tab.time.to_numpy() >= cfg.task.slide_start_s
        off = (tab.contact_force_n.to_numpy() <= 0.2) & sliding
        for band, mask in (("slippery", tab.friction_true.to_numpy() < GRIPPY_MU),
                           ("grippy", tab.friction_true.to_numpy() >= GRIPPY_MU)):
            out[f"lost_{band}_s"].append((off & mask).sum() * cfg.task.control_dt)
            if (sliding & mask).any():
                out[f"force_{band}_n"].append(tab.contact_force_n.to_numpy()[sliding & mask].mean())
        for k in np.flatnonzero(lost[1:] & ~lost[:-1]) + 1:
            out["own_before"].append(own[max(0, k - before):k].mean())
            out["label_before"].append(label[max(0, k - before):k].mean())
    summary = {k: float(np.mean(v)) if v else float("nan") for k, v in out.items()}
    summary["losses"] = len(out["own_before"])
    return summary


def main(family: str, names: list[str]) -> None:
    cfg = SimConfig()
    for name in names:
        s = probe(name, family, cfg)
        print(f"{name} on {family}: k_l action over the slide {s['own']:.3f} (teacher's label {s['label']:.3f}); "
              f"{s['losses']} contact losses, {BEFORE_S} s before them {s['own_before']:.3f} "
              f"(label {s['label_before']:.3f}), during them {s['own_lost']:.3f} (label {s['label_lost']:.3f}); "
              f"lost {s['lost_s']:.3f} s per episode; normal force {s['force_n']:.2f} N")
        print(f"  sliding phase: lost {s['lost_slippery_s']:.3f} s on slippery ground (mu < {GRIPPY_MU}) and "
              f"{s['lost_grippy_s']:.3f} s on grippy ground per episode; true contact force "
              f"{s['force_slippery_n']:.2f} / {s['force_grippy_n']:.2f} N")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
