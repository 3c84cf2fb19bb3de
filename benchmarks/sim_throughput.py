"""Simulation throughput, measured in one run (issue 2).

* raw: the same compiled model, single thread, ``mj_step(nstep=10)`` per control period,
  replaying the control sequence the environment produced (same contacts, no Python law);
* env: the dm_control environment with the teacher in the loop (controller, actuator,
  sensors, reward, teacher all included);
* batched: the batched stepper, 64 episodes on 2 threads, same teacher.

Prints one JSON object as its last line.
"""
from __future__ import annotations

import json
import time

import mujoco
import numpy as np

from vicdata.config import SimConfig
from vicdata.policies import HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.sim.wallslide import load
from vicdata.surfaces import load_surfaces


def main(batch: int = 64, nthread: int = 2) -> dict:
    cfg = SimConfig()
    surfaces = load_surfaces("train-rock")
    teacher = HandcraftedTeacher()

    env = load(surfaces, cfg=cfg)
    env.task.set_next_episode(0, 0)
    ts = env.reset()
    qpos0, qvel0 = env.physics.data.qpos.copy(), env.physics.data.qvel.copy()
    controls, steps = [], 0
    t0 = time.perf_counter()
    while not ts.last():
        obs = {k: v[None] for k, v in ts.observation.items()}
        ts = env.step(teacher.act(obs)[0])
        controls.append(env.physics.data.ctrl.copy())
        steps += 1
    env_rate = steps / (time.perf_counter() - t0)

    model, data = env.physics.model.ptr, env.physics.data.ptr
    mujoco.mj_resetData(model, data)
    data.qpos[:], data.qvel[:] = qpos0, qvel0
    nsub = cfg.task.n_substeps
    t0 = time.perf_counter()
    for u in controls:
        data.ctrl[:] = u
        mujoco.mj_step(model, data, nsub)
    raw_rate = len(controls) / (time.perf_counter() - t0)

    picks = [surfaces[i % len(surfaces)] for i in range(batch)]
    t0 = time.perf_counter()
    results = run_batch(picks, list(range(batch)), teacher, cfg, nthread=nthread)
    batched_rate = sum(r.length for r in results) / (time.perf_counter() - t0)

    out = {
        "raw_steps_per_s": round(raw_rate, 1),
        "env_steps_per_s": round(env_rate, 1),
        "batched_steps_per_s": round(batched_rate, 1),
        "env_vs_raw": round(env_rate / raw_rate, 3),
        "batched_vs_raw": round(batched_rate / raw_rate, 3),
        "batch": batch, "threads": nthread, "physics_dt": cfg.task.physics_dt,
        "control_hz": cfg.task.control_hz,
    }
    return out


if __name__ == "__main__":
    result = main()
    print(f"raw mj_step: {result['raw_steps_per_s']:.0f} control periods/s | dm_control env: "
          f"{result['env_steps_per_s']:.0f} steps/s ({result['env_vs_raw']:.2f}x raw) | batched: "
          f"{result['batched_steps_per_s']:.0f} steps/s ({result['batched_vs_raw']:.2f}x raw)")
    print(json.dumps(result))
