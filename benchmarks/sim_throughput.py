"""Simulation throughput, measured in one run.

* raw: the same compiled model, single thread, ``mj_step(nstep=10)`` per control period on a
  twin MjData fed the environment's controls, timed period by period alternately with the
  environment; it retraces the episode exactly (same contacts), with no Python around it;
* env: the dm_control environment's ``step`` (controller, actuator, patch placement, physics,
  sensors, reward, termination), with the teacher in the loop but its time left out: the
  teacher is the policy, whose cost is its own (``teacher_ms``); ``env_with_teacher`` counts it;
* batched: the batched stepper, 64 episodes on 2 threads, same teacher;
* raw_vs_one_patch: raw, against each period replayed from the same start state on
  the same vehicle with a single patch body (the one under the tip), and on the whole wall
  with one body per patch (``NEAR_PATCHES = MAX_PATCHES``), timed in the same loop.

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
from vicdata.sim import model as sim_model
from vicdata.sim.batched import run_batch
from vicdata.sim.wallslide import load
from vicdata.surfaces import load_surfaces


def twin_model(cfg: SimConfig, slots: int):
    """The same vehicle with ``slots`` patch bodies (1: a single patch, the one under the tip;
    MAX_PATCHES: the whole wall, one body per patch)."""
    saved = sim_model.NEAR_PATCHES
    sim_model.NEAR_PATCHES = slots
    try:
        return sim_model.compile_model(cfg)
    finally:
        sim_model.NEAR_PATCHES = saved


def env_and_raw(env, teacher, nsub: int, twins: dict) -> tuple[float, float, float, dict]:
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
    batch = env.task.batch
    others = {}
    for name, m in twins.items():
        sim_model.apply_vehicle(m, env.task.cfg, batch.params.mass[0], batch.params.inertia[0],
                                batch.params.com_offset[0])
        sim_model.apply_contact(m, batch.params.contact_stiffness[0], batch.params.contact_damping[0])
        d = mujoco.MjData(m)
        d.qpos[:], d.qvel[:] = data.qpos, data.qvel
        slots = sim_model.PatchSlots(sim_model.patch_slots(m), 1)
        others[name] = (m, d, slots, [0.0])
    t_env = t_raw = t_policy = 0.0
    steps = 0
    clock = time.perf_counter
    while not ts.last():
        start_q, start_v, start_t = data.qpos.copy(), data.qvel.copy(), data.time
        tp = clock()
        obs = {k: v[None] for k, v in ts.observation.items()}
        action = teacher.act(obs)[0]
        t0 = clock()
        ts = env.step(action)
        t1 = clock()
        t_policy += t0 - tp
        twin.ctrl[:] = data.ctrl
        twin.qacc_warmstart[:] = 0.0
        mujoco.mj_step(model, twin, nsub)
        t2 = clock()
        t_raw += t2 - t1
        t_env += t1 - t0
        steps += 1
        s = batch.tip_path()
        for m, d, slots, acc in others.values():        # the same period on the twin models,
            slots.update([m], batch.walls, s)           # from the state the env started it in
            d.qpos[:], d.qvel[:], d.time = start_q, start_v, start_t
            d.ctrl[:] = data.ctrl
            d.qacc_warmstart[:] = 0.0
            t3 = clock()
            mujoco.mj_step(m, d, nsub)
            acc[0] += clock() - t3
    if not np.array_equal(twin.qpos, data.qpos):
        raise RuntimeError("the raw replay did not retrace the environment's episode")
    return steps / t_env, steps / t_raw, steps / (t_env + t_policy), \
        {name: steps / v[3][0] for name, v in others.items()}


def main(batch: int = 64, nthread: int = 2, rounds: int = 3) -> dict:
    """Best of ``rounds`` rounds of (env + raw, batched)."""
    cfg = SimConfig()
    surfaces = load_surfaces("train-rock")
    teacher = HandcraftedTeacher()
    env = load(surfaces, cfg=cfg)
    picks = [surfaces[i % len(surfaces)] for i in range(batch)]
    env_rate = raw_rate = batched_rate = with_teacher = 0.0
    twins = {"one_patch": twin_model(cfg, 1), "whole_wall": twin_model(cfg, sim_model.MAX_PATCHES)}
    twin_rate = {k: 0.0 for k in twins}
    for _ in range(rounds):
        env_r, raw_r, with_r, tw = env_and_raw(env, teacher, cfg.task.n_substeps, twins)
        env_rate, raw_rate, with_teacher = max(env_rate, env_r), max(raw_rate, raw_r), max(with_teacher, with_r)
        twin_rate = {k: max(v, tw[k]) for k, v in twin_rate.items()}
        t0 = time.perf_counter()
        results = run_batch(picks, list(range(batch)), teacher, cfg, nthread=nthread)
        batched_rate = max(batched_rate, sum(r.length for r in results) / (time.perf_counter() - t0))

    out = {
        "raw_steps_per_s": round(raw_rate, 1),
        "env_steps_per_s": round(env_rate, 1),
        "batched_steps_per_s": round(batched_rate, 1),
        "env_vs_raw": round(env_rate / raw_rate, 3),
        "env_with_teacher_steps_per_s": round(with_teacher, 1),
        "env_with_teacher_vs_raw": round(with_teacher / raw_rate, 3),
        "teacher_ms": round(1e3 * (1.0 / with_teacher - 1.0 / env_rate), 3),
        "batched_vs_raw": round(batched_rate / raw_rate, 3),
        "raw_one_patch_steps_per_s": round(twin_rate["one_patch"], 1),
        "raw_vs_one_patch": round(raw_rate / twin_rate["one_patch"], 3),
        "raw_whole_wall_steps_per_s": round(twin_rate["whole_wall"], 1),
        "raw_vs_whole_wall": round(raw_rate / twin_rate["whole_wall"], 3),
        "patch_bodies": sim_model.NEAR_PATCHES,
        "batch": batch, "threads": nthread, "rounds": rounds, "physics_dt": cfg.task.physics_dt,
        "control_hz": cfg.task.control_hz,
    }
    return out


if __name__ == "__main__":
    result = main()
    print(f"raw mj_step: {result['raw_steps_per_s']:.0f} control periods/s | dm_control env: "
          f"{result['env_steps_per_s']:.0f} steps/s ({result['env_vs_raw']:.2f}x raw; with the teacher's "
          f"time {result['env_with_teacher_vs_raw']:.2f}x) | batched: "
          f"{result['batched_steps_per_s']:.0f} steps/s ({result['batched_vs_raw']:.2f}x raw) | raw vs one "
          f"patch: {result['raw_vs_one_patch']:.2f}x, vs the whole wall in bodies: {result['raw_vs_whole_wall']:.2f}x")
    print(json.dumps(result))
