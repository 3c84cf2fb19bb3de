"""BC vs BC + PPO vs direct RL at an equal environment-step budget (research/rl-fine-tuning.md).

For each training seed: BC + PPO fine-tunes the shipped BC student (``models/bc-force-all``) and
direct RL trains the same network from random weights with its own hyperparameters (larger
learning rate and clip range, unit action noise), both on the vector environment
(``--envs``) over the training families, for the same number of environment steps, and both
keep the checkpoint with the best mean return on the same fixed validation episodes
(``val-flat+val-step+val-rock``: the same selection rule for each). All three are then scored on
the same fixed held-out episodes (disjoint from every wall used for training or selection);
differences are paired per episode with their 95 % interval. Prints one JSON object as its last
line.

    python research/probes/finetune.py [ENV_STEPS] [SEEDS] [EPISODES]
"""
from __future__ import annotations

import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import numpy as np  # noqa: E402

from vicdata.evaluation.metrics import mean_ci  # noqa: E402
from vicdata.evaluation.selection import CriterionJudge
from vicdata.learn.finetune import FinetuneConfig, direct_rl, finetune, training_sim  # noqa: E402
from vicdata.policies.student import Student  # noqa: E402
from vicdata.sim.batched import run_batch  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
PARENT = ROOT / "models" / "bc-force-all"
TRAIN = "train-flat+train-step+train-rock"
SELECT = "val-flat+val-step+val-rock"
REPORT = "heldout-flat+heldout-step+heldout-rock"

_DEFAULT = FinetuneConfig(policy="-")
BC_PPO = {**dataclasses.asdict(_DEFAULT.ppo), **{k: getattr(_DEFAULT, k) for k in (
    "envs", "log_std_final", "critic_privileged", "critic_warmup_steps")}}
"""Fine-tuning from BC: the library's recipe (``FinetuneConfig``'s defaults): small steps, annealed
exploration, an asymmetric critic warmed up first."""
SCRATCH = {**dataclasses.asdict(direct_rl(_DEFAULT).ppo), "envs": _DEFAULT.envs,
           "critic_privileged": _DEFAULT.critic_privileged}
"""Direct RL's own hyperparameters (``vicdata.learn.finetune.DIRECT_RL``; log_std starts at 0)."""


def episode_returns(policy, surfaces, seeds, sim) -> np.ndarray:
    return np.array([float(r.steps["reward"].sum()) for r in run_batch(surfaces, seeds, policy, sim)])


def report_episodes(n: int):
    """n fixed held-out episodes spread over the three suites (one wall each), seeds 20 000 + i."""
    walls = load_surfaces(REPORT)
    return [walls[(i * len(walls)) // n] for i in range(n)], [20_000 + i for i in range(n)]


def main(steps: int = 200_000, seeds: int = 3, episodes: int = 24, eval_every: int = 40_000,
         select_episodes: int = 12) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-ft-"))
    parent = Student.from_pretrained(PARENT)
    base = FinetuneConfig(policy=str(PARENT), surfaces=TRAIN, steps=steps, select_surfaces=SELECT)
    sim = training_sim(parent, base)
    walls, ep_seeds = report_episodes(episodes)
    bc = episode_returns(parent, walls, ep_seeds, sim)
    runs = []
    for seed in range(seeds):
        row = {"seed": seed}
        for kind in ("bc_ppo", "scratch"):
            cfg = dataclasses.replace(base, seed=seed)
            cfg = direct_rl(cfg) if kind == "scratch" else cfg
            t0 = time.perf_counter()
            model = finetune(cfg, tmp / f"{kind}-{seed}", eval_every=eval_every, eval_episodes=select_episodes,
                             progress=False, judge_factory=CriterionJudge.factory())
            row[f"{kind}_seconds"] = round(time.perf_counter() - t0, 1)
            ret = episode_returns(model, walls, ep_seeds, sim)
            m, h = mean_ci(ret - bc)
            row[f"{kind}_return"] = round(float(ret.mean()), 2)
            row[f"{kind}_minus_bc_ci"] = [round(m, 2), round(h, 2)]
            row[f"{kind}_kept"] = model.config["kept_checkpoint"]
            row[f"{kind}_same_as_parent"] = bool(model.config.get("same_weights_as_parent"))
        runs.append(row)
    return {
        "env_steps": steps, "seeds": seeds, "envs": BC_PPO["envs"], "train_surfaces": TRAIN,
        "selection": f"best mean return on {select_episodes} fixed {SELECT} episodes every {eval_every} steps",
        "report_episodes": f"{episodes} fixed episodes of {REPORT}",
        "bc_return": round(float(bc.mean()), 2),
        "bc_ppo_return": round(float(np.mean([r["bc_ppo_return"] for r in runs])), 2),
        "scratch_return": round(float(np.mean([r["scratch_return"] for r in runs])), 2),
        "bc_ppo_minus_bc_ci": [r["bc_ppo_minus_bc_ci"] for r in runs],
        "scratch_minus_bc_ci": [r["scratch_minus_bc_ci"] for r in runs],
        "bc_ppo_env_steps_per_wall_s": round(steps / np.mean([r["bc_ppo_seconds"] for r in runs]), 1),   # incl. checkpoint evaluations
        "runs": runs,
        "hyperparameters": {"bc_ppo": BC_PPO, "scratch": SCRATCH},
    }


if __name__ == "__main__":
    a = [int(x) for x in sys.argv[1:]]
    r = main(*a)
    print(f"budget {r['env_steps']} env steps x {r['seeds']} seeds: BC {r['bc_return']} | "
          f"BC+PPO {r['bc_ppo_return']} (minus BC per seed {r['bc_ppo_minus_bc_ci']}) | "
          f"scratch {r['scratch_return']} ({r['scratch_minus_bc_ci']})")
    print(json.dumps(r))
