"""Contact physics you can trust: do the contact numbers converge with the time step,
and are the reward terms of the same order?

1. ``constant:0,1``, ``constant:0.3,1`` and the teacher on heldout-flat (episodes 0..N-1, the
   evaluation's seeds) at the default physics step and at half of it: contact_loss_s,
   contact_losses and pitch-rate RMS, and whether they agree within 20 % (or 1 % of the
   sliding time, whichever is larger).
2. The mean magnitude per control period of every reward term for the teacher and the nine
   grid constants on the training families, and the ratio of the largest to the smallest.

    python research/probes/contact_convergence.py [EPISODES]
"""
from __future__ import annotations

import sys
import time

import numpy as np

from vicdata.config import SimConfig
from vicdata.control.reward import TERMS
from vicdata.evaluation.metrics import episode_metrics
from vicdata.policies.factory import expand_policies, parse_policy
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import load_surfaces

KEYS = ("contact_loss_s", "contact_losses", "pitch_rate_rms_dps")


def episodes(n: int) -> list[int]:
    return [int(np.random.SeedSequence([0, e]).generate_state(1)[0]) for e in range(n)]


def contact_numbers(policy: str, suite: str, n: int, cfg: SimConfig) -> dict:
    surfaces = load_surfaces(suite)
    res = run_batch([surfaces[e % len(surfaces)] for e in range(n)], episodes(n), parse_policy(policy), cfg)
    ms = [episode_metrics(step_table(r.steps, cfg), r.steps, r.terminated, cfg.task.slide_start_s,
                          cfg.task.contact_start_s, cfg.task.control_dt) for r in res]
    return {k: float(np.nanmean([m[k] for m in ms])) for k in KEYS + ("high_friction_pitch_deg",)}


def term_magnitudes(policy: str, suites: list[str], n: int, cfg: SimConfig) -> dict:
    out = {k: [] for k in TERMS}
    for suite in suites:
        surfaces = load_surfaces(suite)
        res = run_batch([surfaces[e % len(surfaces)] for e in range(n)], episodes(n), parse_policy(policy), cfg)
        for r in res:
            for k in TERMS:
                out[k].append(float(np.abs(r.steps[k]).mean()))
    return {k: float(np.mean(v)) for k, v in out.items()}


def main(n: int = 4) -> None:
    cfg = SimConfig()
    half = cfg.replace(task=dict(physics_dt=cfg.task.physics_dt / 2))
    slide = cfg.task.duration_s - cfg.task.slide_start_s
    print(f"1. heldout-flat, {n} episodes each, physics dt {cfg.task.physics_dt * 1e3:g} ms vs "
          f"{half.task.physics_dt * 1e3:g} ms (contact {cfg.contact.stiffness:g} N/m, {cfg.contact.damping:g} N s/m)")
    ok = True
    for policy in ("constant:0,1", "constant:0.3,1", "teacher"):
        t0 = time.perf_counter()
        a = contact_numbers(policy, "heldout-flat", n, cfg)
        b = contact_numbers(policy, "heldout-flat", n, half)
        cells = []
        for k in KEYS:
            tol = max(0.2 * abs(a[k]), 0.01 * slide if k == "contact_loss_s" else 0.0)
            agree = abs(a[k] - b[k]) <= tol
            ok &= agree
            cells.append(f"{k} {a[k]:.3g} / {b[k]:.3g} ({'ok' if agree else 'DIFFERS'})")
        print(f"  {policy:15s} " + "; ".join(cells) + f"; tilt {a['high_friction_pitch_deg']:.2f} / "
              f"{b['high_friction_pitch_deg']:.2f} deg  [{time.perf_counter() - t0:.0f} s]")
    print(f"  converged: {ok}")
    suites = ["train-flat", "train-step", "train-rock"]
    print(f"2. mean |reward term| per control period, {n} episodes per training family")
    rows = {p: term_magnitudes(p, suites, n, cfg) for p in ["teacher"] + expand_policies(["grid"])}
    print("  " + "policy".ljust(18) + "".join(k.ljust(12) for k in TERMS))
    for p, r in rows.items():
        print("  " + p.ljust(18) + "".join(f"{r[k]:<12.4g}" for k in TERMS))
    mean = {k: float(np.mean([r[k] for r in rows.values()])) for k in TERMS}
    print("  " + "mean".ljust(18) + "".join(f"{mean[k]:<12.4g}" for k in TERMS))
    state = {k: v for k, v in mean.items() if k != "r_action"}
    print(f"  all ten, the five state terms: largest / smallest mean {max(state.values()) / min(state.values()):.1f}"
          " (target <= 10; r_action is 0 for a constant by construction)")
    t = rows["teacher"]
    print(f"  teacher, all six terms: largest / smallest {max(t.values()) / min(t.values()):.1f} (target <= 10)")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 4)
