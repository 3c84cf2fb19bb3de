"""Simulation throughput, measured in one run (issue 2).

* raw: the same compiled model, single thread, ``mj_step(nstep=10)`` per control period on a
  twin MjData fed the environment's controls, timed period by period alternately with the
  environment; it retraces the episode exactly (same contacts), with no Python around it;
* env: the dm_control environment with the teacher in the loop (controller, actuator,
  sensors, reward, teacher all included);
* batched: the batched stepper, 64 episodes on 2 threads, same teacher.

Each is the best of three interleaved rounds.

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


def env_and_raw(env, teacher, nsub: int) -> tuple[float, float]:
    """One episode of the dm_control env with the teacher, and the raw replay of each of its
    control periods timed right after it on a second MjData of the same model.

    The replay zeroes the warm-start each period as both steppers do, so it retraces the
    episode exactly (checked) and does the same contact work; timing the two alternately,
    period by period, makes the ratio immune to the machine's speed drifting between runs."""
    env.task.set_next_episode(0, 0)
    ts = env.reset()
    model, data = env.physics.model.ptr, env.physics.data.ptr
    twin = mujoco.MjData(model)
    twin.qpos[:], twin.qvel[:] = data.qpos, data.qvel
    t_env = t_raw = 0.0
    steps = 0
    clock = time.perf_counter
    while not ts.last():
        t0 = clock()
        obs = {k: v[None] for k, v in ts.observation.items()}
        ts = env.step(teacher.act(obs)[0])
        t1 = clock()
        twin.ctrl[:] = data.ctrl
        twin.qacc_warmstart[:] = 0.0
        mujoco.mj_step(model, twin, nsub)
        t_raw += clock() - t1
        t_env += t1 - t0
        steps += 1
    if not np.array_equal(twin.qpos, data.qpos):
        raise RuntimeError("the raw replay did not retrace the environment's episode")
    return steps / t_env, steps / t_raw


def main(batch: int = 64, nthread: int = 2, rounds: int = 3) -> dict:
    """Best of ``rounds`` rounds of (env + raw, batched)."""
    cfg = SimConfig()
    surfaces = load_surfaces("train-rock")
    teacher = HandcraftedTeacher()
    env = load(surfaces, cfg=cfg)
    picks = [surfaces[i % len(surfaces)] for i in range(batch)]
    env_rate = raw_rate = batched_rate = 0.0
    for _ in range(rounds):
        env_r, raw_r = env_and_raw(env, teacher, cfg.task.n_substeps)
        env_rate, raw_rate = max(env_rate, env_r), max(raw_rate, raw_r)
        t0 = time.perf_counter()
        results = run_batch(picks, list(range(batch)), teacher, cfg, nthread=nthread)
        batched_rate = max(batched_rate, sum(r.length for r in results) / (time.perf_counter() - t0))

    out = {
        "raw_steps_per_s": round(raw_rate, 1),
        "env_steps_per_s": round(env_rate, 1),
        "batched_steps_per_s": round(batched_rate, 1),
        "env_vs_raw": round(env_rate / raw_rate, 3),
        "batched_vs_raw": round(batched_rate / raw_rate, 3),
        "batch": batch, "threads": nthread, "rounds": rounds, "physics_dt": cfg.task.physics_dt,
        "control_hz": cfg.task.control_hz,
    }
    return out


if __name__ == "__main__":
    result = main()
    print(f"raw mj_step: {result['raw_steps_per_s']:.0f} control periods/s | dm_control env: "
          f"{result['env_steps_per_s']:.0f} steps/s ({result['env_vs_raw']:.2f}x raw) | batched: "
          f"{result['batched_steps_per_s']:.0f} steps/s ({result['batched_vs_raw']:.2f}x raw)")
    print(json.dumps(result))
