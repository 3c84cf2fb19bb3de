"""Training throughput: BC training frames/s, and PPO environment steps/s with one
environment and with the vector environment over the batched stepper (``--envs 32``), as a
ratio in the same run. Prints one JSON object as its last line.

    python benchmarks/train_throughput.py [PPO_STEPS]
"""
from __future__ import annotations

import json
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import torch  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.generate import GenerateConfig, generate  # noqa: E402
from vicdata.learn.bc import BCConfig, train_bc  # noqa: E402
from vicdata.learn.finetune import FinetuneConfig, make_trainer  # noqa: E402
from vicdata.policies.student import Student  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402


def ppo_rate(student: Student, envs: int, steps: int) -> float:
    """PPO env steps/s of the fine-tuning recipe (``FinetuneConfig``'s defaults: rollout, minibatch,
    epochs) with ``envs`` episodes stepped together."""
    cfg = FinetuneConfig(policy="-", steps=steps, envs=envs)
    env, model, _ = make_trainer(student, cfg, load_surfaces("train-flat+train-step+train-rock"), SimConfig())
    model.learn(cfg.ppo.rollout_steps, progress_bar=False)          # warm-up: first rollout, compile
    t0 = time.perf_counter()
    model.learn(steps, reset_num_timesteps=False, progress_bar=False)
    rate = (model.num_timesteps - cfg.ppo.rollout_steps) / (time.perf_counter() - t0)
    env.close()
    return rate


def main(steps: int = 12_000) -> dict:
    torch.set_num_threads(1)
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-tt-"))
    generate(GenerateConfig(surfaces="train-flat", episodes=12, seed=0), tmp / "ds", progress=False)
    epochs = 10
    t0 = time.perf_counter()
    student = train_bc(BCConfig(dataset=str(tmp / "ds"), epochs=epochs, patience=10**6), tmp / "bc", progress=False)
    bc_time = time.perf_counter() - t0
    frames = student.config["metrics"]["train_frames"] * student.config["metrics"]["epochs_run"]
    student = Student.from_pretrained(tmp / "bc")
    one = ppo_rate(student, 1, steps // 4)
    vec = ppo_rate(student, 32, steps * 4)
    return {"bc_frames_per_s": round(frames / bc_time), "bc_epochs": epochs,
            "ppo_steps_per_s": round(one), "ppo_vec_steps_per_s": round(vec), "vec_envs": 32,
            "vec_speedup": round(vec / one, 2), "nthread": 2}


if __name__ == "__main__":
    r = main(int(sys.argv[1]) if len(sys.argv) > 1 else 12_000)
    print(f"BC {r['bc_frames_per_s']} frames/s | PPO {r['ppo_steps_per_s']} env steps/s with 1 env, "
          f"{r['ppo_vec_steps_per_s']} with {r['vec_envs']} = {r['vec_speedup']}x")
    print(json.dumps(r))
