"""Training throughput (issue 5): BC training frames/s, and PPO environment steps/s as a ratio
to the bare environment's rate in the same run. Prints one JSON object as its last line."""
from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

import numpy as np  # noqa: E402

from vicdata.config import SimConfig  # noqa: E402
from vicdata.data.generate import GenerateConfig, generate  # noqa: E402
from vicdata.learn.bc import BCConfig, train_bc  # noqa: E402
from vicdata.learn.finetune import FeatureEnv, FinetuneConfig, make_ppo  # noqa: E402
from vicdata.learn.student import Student  # noqa: E402
from vicdata.surfaces import load_surfaces  # noqa: E402


def main(steps: int = 6000) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-tt-"))
    generate(GenerateConfig(surfaces="train-flat", episodes=12, seed=0), tmp / "ds", progress=False)
    epochs = 10
    t0 = time.perf_counter()
    student = train_bc(BCConfig(dataset=str(tmp / "ds"), epochs=epochs, patience=10**6), tmp / "bc", progress=False)
    bc_time = time.perf_counter() - t0
    frames = student.config["metrics"]["train_frames"] * student.config["metrics"]["epochs_run"]

    sim = SimConfig()
    surfaces = load_surfaces("train-flat")
    env = FeatureEnv(student.pipeline, surfaces, sim, 0)
    env.reset()
    t0 = time.perf_counter()
    n, action = 0, np.zeros(2, dtype=np.float32)
    while n < steps:
        _, _, term, trunc, _ = env.step(action)
        n += 1
        if term or trunc:
            env.reset()
    bare = n / (time.perf_counter() - t0)
    cfg = FinetuneConfig(policy=str(tmp / "bc"), steps=steps)
    model = make_ppo(Student.from_pretrained(tmp / "bc"), env, cfg)
    t0 = time.perf_counter()
    model.learn(steps, progress_bar=False)
    ppo = steps / (time.perf_counter() - t0)
    return {"bc_frames_per_s": round(frames / bc_time), "bc_epochs": epochs,
            "bare_env_steps_per_s": round(bare), "ppo_env_steps_per_s": round(ppo),
            "ppo_env_steps_per_s_vs_env": round(ppo / bare, 3)}


if __name__ == "__main__":
    r = main()
    print(f"BC {r['bc_frames_per_s']} frames/s | PPO {r['ppo_env_steps_per_s']} env steps/s = "
          f"{r['ppo_env_steps_per_s_vs_env']} x the bare env ({r['bare_env_steps_per_s']}/s)")
    print(json.dumps(r))
