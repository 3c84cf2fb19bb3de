"""RL throughput as a ratio to the physics, measured in one run.

PPO fine-tuning (``FinetuneConfig``'s defaults: 256 steps per env, minibatches of 2 048, 10
epochs, one torch thread) of a small BC student, with the vector environment over the batched
stepper (32 envs, 2 physics threads) and with one env. While PPO runs, the time spent inside
the batched stepper's ``BatchPhysics.step`` (MuJoCo's substeps of every env, nothing else) is
accumulated, so the physics rate and PPO's are from the very same steps:

* ``ppo_vec_steps_per_s``: PPO environment steps per second with 32 envs (rollouts and updates);
* ``stepper_steps_per_s``: the same steps over the time inside the batched stepper alone;
* ``ppo_vs_physics``: their ratio (1: learning, the env's Python and the feature wrapper cost
  nothing beside the physics);
* ``env_vs_physics``: the vector env's steps (physics, controller, sensors, reward, features:
  ``step_wait``) over the stepper's, i.e. what the env's Python costs on top of MuJoCo;
* ``vec_speedup``: PPO steps/s with 32 envs over 1 env.

    python benchmarks/rl_throughput.py [PPO_STEPS]

Prints one JSON object as its last line.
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
from vicdata.sim.physics import BatchPhysics  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402

SURFACES = "train-flat+train-step+train-rock"


class Clock:
    """Seconds spent inside a method, wrapped on its class for the benchmark's duration."""

    def __init__(self, cls, name: str):
        self.cls, self.name, self.seconds = cls, name, 0.0
        self.original = getattr(cls, name)

    def __enter__(self):
        original, clock = self.original, self

        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                clock.seconds += time.perf_counter() - t0
        setattr(self.cls, self.name, timed)
        return self

    def __exit__(self, *exc):
        setattr(self.cls, self.name, self.original)


def ppo_run(student, envs: int, steps: int) -> dict:
    """PPO env steps/s with ``envs`` envs, and the seconds of those steps inside the stepper and
    inside the vector env's ``step_wait``."""
    cfg = FinetuneConfig(policy="-", steps=steps, envs=envs)
    env, model, _ = make_trainer(student, cfg, load_surfaces(SURFACES), SimConfig())
    model.learn(cfg.ppo.rollout_steps, progress_bar=False)          # warm-up: first rollout, compile
    start = model.num_timesteps
    with Clock(BatchPhysics, "step") as physics, Clock(type(env.venv), "step_wait") as venv, \
            Clock(type(env), "step_wait") as features:
        t0 = time.perf_counter()
        model.learn(steps, reset_num_timesteps=False, progress_bar=False)
        wall = time.perf_counter() - t0
    env.close()
    n = model.num_timesteps - start
    return {"steps": n, "wall_s": wall, "physics_s": physics.seconds, "venv_s": venv.seconds,
            "features_s": features.seconds}


def main(steps: int = 49_152) -> dict:
    torch.set_num_threads(1)
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-rl-"))
    generate(GenerateConfig(surfaces="train-flat", episodes=12, seed=0), tmp / "ds", progress=False)
    student = train_bc(BCConfig(dataset=str(tmp / "ds"), epochs=10, patience=10**6), tmp / "bc", progress=False)
    vec = ppo_run(student, 32, steps)
    one = ppo_run(student, 1, max(steps // 16, 2048))
    ppo_vec = vec["steps"] / vec["wall_s"]
    stepper = vec["steps"] / vec["physics_s"]
    return {"ppo_vec_steps_per_s": round(ppo_vec), "stepper_steps_per_s": round(stepper),
            "ppo_vs_physics": round(ppo_vec / stepper, 3),
            "env_vs_physics": round(vec["physics_s"] / vec["features_s"], 3),
            "raw_env_vs_physics": round(vec["physics_s"] / vec["venv_s"], 3),
            "ppo_steps_per_s": round(one["steps"] / one["wall_s"]),
            "vec_speedup": round(ppo_vec / (one["steps"] / one["wall_s"]), 2),
            "share": {"physics": round(vec["physics_s"] / vec["wall_s"], 3),
                      "env_python": round((vec["venv_s"] - vec["physics_s"]) / vec["wall_s"], 3),
                      "features": round((vec["features_s"] - vec["venv_s"]) / vec["wall_s"], 3),
                      "ppo": round((vec["wall_s"] - vec["features_s"]) / vec["wall_s"], 3)},
            "vec_envs": 32, "physics_threads": 2, "ppo_steps": vec["steps"]}


if __name__ == "__main__":
    r = main(int(sys.argv[1]) if len(sys.argv) > 1 else 49_152)
    print(f"PPO {r['ppo_vec_steps_per_s']} env steps/s with {r['vec_envs']} envs over a stepper at "
          f"{r['stepper_steps_per_s']} = {r['ppo_vs_physics']}x physics (the env alone "
          f"{r['env_vs_physics']}x); {r['ppo_steps_per_s']} with one env: {r['vec_speedup']}x | time shares "
          + ", ".join(f"{k} {v:.0%}" for k, v in r["share"].items()))
    print(json.dumps(r))
