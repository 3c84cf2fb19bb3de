"""Teacher variants against the nine constant gains on *validation* walls: fresh procedural walls
drawn from the training families' specs (training frictions and step heights, new terrain seeds
300-399; no held-out wall, friction or step height), fresh episode seeds. Prints, per family,
contact loss, tilt and the return with each reward term, and the paired return difference of
every controller against its closest constant (the teacher is tuned here, never on the held-out
suites).

    python research/probes/teacher_validation.py [N_WALLS] [VARIANT ...]
    python research/probes/teacher_validation.py 8 teacher "hold_force_n=3/k_a_step=0.4" models/bc-force-all

A variant is ``teacher`` (the defaults), parameters of HandcraftedTeacher written
``key=value/key=v1,v2,v3``, or a model directory. VICDATA_VAL_CACHE=FILE.parquet keeps finished
episodes across runs (the constants are run once; rows scored with other reward weights are
dropped; a changed model needs a new path); VICDATA_VAL_FAMILIES=val-step limits families.
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys
from pathlib import Path
from multiprocessing import Pool

import numpy as np
import pandas as pd

from vicdata.config import RewardConfig, SimConfig
from vicdata.control.reward import TERMS
from vicdata.evaluation.metrics import episode_metrics
from vicdata.evaluation.paired import paired, verdict, dominated_by
from vicdata.evaluation.metrics import TRACKING
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.teacher import HandcraftedTeacher
from vicdata.policies.factory import parse_policy
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.surfaces import parse_surfaces

FAMILIES = {
    "val-flat": "kind: flat\n  frictions: [0.05, 0.15, 0.25, 0.45, 0.55, 0.62]\n  patch_length: [0.3, 0.8]",
    "val-step": "kind: step\n  frictions: [0.15, 0.25, 0.45]\n  steps: [0.01, 0.02]\n  patch_length: [0.6, 1.0]",
    "val-rock": "kind: rock\n  frictions: [0.1, 0.15, 0.45, 0.6, 0.75, 0.9]\n  friction_switch_s: 4.0\n"
                "  offset_std: 0.01\n  tilt_deg_std: 5.0",
    "val-flat-hi": "kind: flat\n  frictions: [0.45, 0.55, 0.62]\n  patch_length: [0.3, 0.8]",
    "val-step-down": "kind: step\n  frictions: [0.15, 0.25, 0.45]\n  steps: [0.01, 0.02, -0.01]\n"
                     "  patch_length: [0.6, 1.0]",
}
"""``val-flat-hi`` (not in the default families): flat walls of the training
frictions' upper half only, the regime where a student's k_l can run away in its own loop
(``VICDATA_VAL_FAMILIES=val-flat-hi``). ``val-step-down`` (not in the default
families): steps down as well as up (1 and 2 cm up, 1 cm down; training has 1 and 2 cm up only,
heldout-step 0.5 / 1.5 cm up and 0.75 cm down): where the wall falls away the tool must follow
it, which a k_l that reads no force cannot do in time (added after the held-out run of
``bc-memory-all`` showed it; no held-out height)."""
FAMILY_DEFAULT = ("val-flat", "val-step", "val-rock")
VARIANTS = {
    "teacher": {},
}
"""Named variants (``teacher``: today's defaults); any other name is read as parameters."""
LEVELS = {"low": 0.0, "mid": 0.5, "high": 1.0}
CONSTS = [f"const {a} {b}" for a in LEVELS for b in LEVELS]
"""The nine constant gains every variant is compared with (``policy`` flies each)."""
REWARD_KEY = json.dumps(dataclasses.asdict(RewardConfig()), sort_keys=True)


def walls(family: str, n: int):
    """The first n walls of the package's ``val-*`` suite (n <= 8), or n generated the same way."""
    if n <= 8 and family in FAMILY_DEFAULT:
        from vicdata.surfaces import load_surfaces
        return load_surfaces(family)[:n]
    text = "\n---\n".join(f"name: {family}-{i}\nprocedural:\n  {FAMILIES[family]}\n  seed: {300 + i}\n  length: 3.0"
                          for i in range(n))
    return parse_surfaces(text, family)


def variant(name: str) -> dict:
    """A named variant, or teacher parameters written ``k_l_knots=0,0,0/hold_force_n=1``."""
    if name in VARIANTS or Path(name).is_dir():
        return VARIANTS[name]
    teacher = HandcraftedTeacher.from_spec(name)
    return {k: v for k, v in teacher.params().items() if v != getattr(HandcraftedTeacher(), k)}


def policy(name: str):
    if name.startswith("const "):
        _, kl, ka = name.split()
        return ConstantPolicy(LEVELS[kl], LEVELS[ka])
    if Path(name).is_dir():
        return parse_policy(name)
    return HandcraftedTeacher(**variant(name))


def episodes(pol, family: str, n: int, label: str) -> list[dict]:
    """One row of metrics and summed reward terms per validation wall of ``family`` (the first
    ``n``, episode seeds 7000+) flown by the policy object ``pol``, labelled ``label``."""
    cfg = SimConfig()
    ws = walls(family, n)
    res = run_batch(ws, [7000 + i for i in range(n)], pol, cfg, nthread=1)
    rows = []
    for i, r in enumerate(res):
        tab = step_table(r.steps, cfg)
        m = episode_metrics(tab, r.steps, r.terminated, cfg.task.slide_start_s, cfg.task.contact_start_s,
                            cfg.task.control_dt)
        m.update({t: float(np.sum(r.steps[t])) for t in TERMS})
        m.update(policy=label, surface_family=family, surface=ws[i].name, episode=i, reward_cfg=REWARD_KEY)
        rows.append(m)
    return rows


def job(args):
    name, family, n = args
    return episodes(policy(name), family, n, name)


def main(n: int, variants: list[str]) -> pd.DataFrame:
    consts = CONSTS
    cache = Path(os.environ.get("VICDATA_VAL_CACHE", "")) if os.environ.get("VICDATA_VAL_CACHE") else None
    done = pd.read_parquet(cache) if cache is not None and cache.exists() else pd.DataFrame()
    if len(done):                                  # episodes scored with other reward weights are stale
        done = done[done.get("reward_cfg", pd.Series("", index=done.index)) == REWARD_KEY]
    have = set(zip(done.policy, done.surface_family)) if len(done) else set()
    fams = os.environ.get("VICDATA_VAL_FAMILIES", ",".join(FAMILY_DEFAULT)).split(",")
    jobs = [(p, f, n) for f in fams for p in variants + consts if (p, f) not in have]
    with Pool(2) as pool:
        t = pd.concat([done, pd.DataFrame([r for rows in pool.map(job, jobs) for r in rows])], ignore_index=True)
    if cache is not None:
        t.to_parquet(cache)
    t = t[t.policy.isin(variants + consts) & (t.episode < n) & t.surface_family.isin(fams)]
    cols = ["contact_loss_s", "contact_losses", "high_friction_pitch_deg", "position_rmse_m",
            "attitude_rmse_deg", "pitch_rate_rms_dps", "reward", *TERMS]
    pd.set_option("display.width", 250)
    for fam, s in t.groupby("surface_family"):
        print(f"\n== {fam}: {n} walls, one episode each")
        print(s.groupby("policy")[cols].mean().round(3).to_string())
        mid = s[s.policy == "const mid mid"].high_friction_pitch_deg.mean()
        for v in variants:
            worst = min(consts, key=lambda c: paired(s, v, c, "reward").mean)
            d = paired(s, v, worst, "reward")
            dom = dominated_by(s, v, TRACKING, consts)
            print(f"  {v}: tilt {s[s.policy == v].high_friction_pitch_deg.mean() / mid:.2f}x mid/mid; return vs "
                  f"{worst}: {d.mean:+.1f} ± {d.half:.1f} [{verdict(d, True, 'higher', 'lower')}]; "
                  f"dominated by {dom or 'none'}")
    return t


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]) if a else 8, a[1:] or ["teacher"])
