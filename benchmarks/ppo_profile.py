"""Where a PPO environment step goes: the fine-tuning recipe (``FinetuneConfig``'s
defaults, asymmetric critic included) from the shipped student on the vector environment, under
``cProfile``; the time of each stage per vector step of N episodes, its share, and the ceiling
the physics alone puts on the env steps/s. Prints one JSON object as its last line.

    python benchmarks/ppo_profile.py [ENV_STEPS] [ENVS]

The profiler slows the Python parts (not MuJoCo's rollout), so the rate printed here is lower
than ``train_throughput.py``'s.
"""
from __future__ import annotations

import cProfile
import json
import os
import pstats
import sys
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import torch  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.learn.finetune import FinetuneConfig, make_trainer  # noqa: E402
from vicdata.policies.student import Student  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
STAGES = {                                   # (file, function): cumulative time, nested ones included
    "physics": ("physics.py", "step"),                      # MuJoCo's rollout, 2 threads
    "vec_env": ("vec_env.py", "step_wait"),                 # episode math, walls, reward (+ physics)
    "wrapper": ("feature_vec_env.py", "step_wait"),         # pipelines, output filter (+ vec_env)
    "collect": ("on_policy_algorithm.py", "collect_rollouts"),
    "forward": ("policies.py", "forward"),                  # SB3's policy while collecting
    "update": ("ppo.py", "train"),
}


def cumulative(stats: pstats.Stats, file: str, func: str) -> float:
    return sum(v[3] for (f, _, name), v in stats.stats.items() if Path(f).name == file and name == func)


def main(steps: int = 40_960, envs: int = 32) -> dict:
    torch.set_num_threads(1)
    student = Student.from_pretrained(ROOT / "models" / "bc-force-all")
    cfg = FinetuneConfig(policy="-", steps=steps, envs=envs)
    env, model, _ = make_trainer(student, cfg, load_surfaces("train-flat+train-step+train-rock"), SimConfig())
    model.learn(cfg.ppo.rollout_steps, progress_bar=False)               # warm-up
    prof = cProfile.Profile()
    t0 = time.perf_counter()
    prof.enable()
    model.learn(steps, reset_num_timesteps=False, progress_bar=False)
    prof.disable()
    wall = time.perf_counter() - t0
    env.close()
    done = model.num_timesteps - cfg.ppo.rollout_steps
    vec_steps = done / envs
    t = {k: cumulative(pstats.Stats(prof), *v) for k, v in STAGES.items()}
    # exclusive times: each stage without the stages nested in it
    parts = {"physics": t["physics"], "environment": t["vec_env"] - t["physics"],
             "feature_wrapper": t["wrapper"] - t["vec_env"], "sb3_forward": t["forward"],
             "sb3_collect_other": t["collect"] - t["wrapper"] - t["forward"], "ppo_update": t["update"]}
    parts["other"] = wall - sum(parts.values())
    ms = {k: round(1e3 * v / vec_steps, 3) for k, v in parts.items()}
    return {"envs": envs, "env_steps": int(done), "env_steps_per_s_profiled": round(done / wall),
            "ms_per_vector_step": ms, "share": {k: round(v / wall, 3) for k, v in parts.items()},
            "physics_alone_caps_env_steps_per_s": round(envs / (ms["physics"] / 1e3)),
            "rest_ms_for_5000_steps_per_s": round(1e3 * envs / 5000 - ms["physics"], 3),
            "recipe": {"rollout_steps": cfg.ppo.rollout_steps, "batch_size": cfg.ppo.batch_size,
                       "n_epochs": cfg.ppo.n_epochs, "critic_privileged": cfg.critic_privileged}}


if __name__ == "__main__":
    a = [int(x) for x in sys.argv[1:]]
    r = main(*a)
    for k, v in r["ms_per_vector_step"].items():
        print(f"{k:18s} {v:7.3f} ms per step of {r['envs']}  ({100 * r['share'][k]:4.1f} %)")
    print(f"physics alone caps {r['physics_alone_caps_env_steps_per_s']} env steps/s; 5 000/s leaves "
          f"{r['rest_ms_for_5000_steps_per_s']} ms per step of {r['envs']} for everything else")
    print(json.dumps(r))
