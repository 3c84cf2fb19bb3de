"""The batched stepper: many episodes advanced together with MuJoCo's threaded rollout.

It drives the same :class:`~vicdata.sim.episode.EpisodeBatch` math as the
dm_control task, on one model per episode (all with the same size signature),
so an episode's trajectory is identical to the single environment's and does
not depend on the batch it ran in.
"""
from __future__ import annotations

import copy
import dataclasses
from dataclasses import dataclass, field
from typing import Callable

import mujoco
import numpy as np

from vicdata.config import SimConfig
from vicdata.policies.base import Policy
from vicdata.sim.episode import EpisodeBatch
from vicdata.sim.model import PatchSlots, apply_contact, apply_vehicle, check_patches, compile_model, patch_slots
from vicdata.sim.physics import BatchPhysics, initial_sensors
from vicdata.surfaces import Surface


@dataclass
class EpisodeResult:
    """One finished episode: per-step records (T, ...) and how it ended."""

    seed: int
    surface: Surface
    steps: dict[str, np.ndarray]
    terminated: bool
    length: int
    params: dict = field(default_factory=dict)


def _models_for(batch: EpisodeBatch, base, cfg: SimConfig) -> list:
    models = []
    p = batch.params
    for i, surface in enumerate(batch.surfaces):
        check_patches(surface)
        m = copy.copy(base)
        apply_vehicle(m, cfg, p.mass[i], p.inertia[i], p.com_offset[i])
        apply_contact(m, p.contact_stiffness[i], p.contact_damping[i])
        models.append(m)
    return models


def run_batch(surfaces: list[Surface], seeds, policy: Policy, cfg: SimConfig | None = None,
              nthread: int = 2, record: Callable[[EpisodeBatch, dict, np.ndarray, dict], dict] | None = None,
              on_step: Callable[[int], None] | None = None,
              on_physics: Callable[[EpisodeBatch, BatchPhysics], None] | None = None) -> list[EpisodeResult]:
    """Run one episode per (surface, seed) pair in lock-step until all end.

    :param record: ``record(batch, obs, action, reward_terms) -> {name: (B, ...)}`` called at
        every control step (default: the observation, action, reward terms and wrench).
    :param on_step: called with the number of live episodes after each control step.
    :param on_physics: called after each control period with the batch and the physics, whose
        ``substep_state`` / ``substep_sensors`` hold every physics substep of the period.
    """
    cfg = cfg or SimConfig()
    batch = EpisodeBatch(list(surfaces), seeds, cfg)
    base = compile_model(cfg)
    models = _models_for(batch, base, cfg)
    qpos, qvel = batch.initial_state()
    slots = PatchSlots(patch_slots(base), batch.size)
    slots.update(models, batch.walls, batch.tip_path(qpos))
    physics = BatchPhysics(models, qpos, qvel, cfg.task.n_substeps, nthread=nthread)
    record = record or default_record
    try:
        scratch = mujoco.MjData(models[0])          # all models share one size signature
        sens0 = np.stack([initial_sensors(m, scratch, qpos[i], qvel[i], batch.hover[i])
                          for i, m in enumerate(models)])
        obs = batch.observe(physics.qpos.copy(), physics.qvel.copy(), sens0)
        b, n_steps = batch.size, cfg.task.n_steps
        alive = np.ones(b, dtype=bool)
        length = np.zeros(b, dtype=int)
        terminated = np.zeros(b, dtype=bool)
        rows: list[dict] = []
        for k in range(n_steps):
            action = np.asarray(policy.act(obs), dtype=np.float64)
            ctrl = batch.control(action, own_gains(policy))
            slots.update(models, batch.walls, batch.tip_path())
            sens = physics.step(ctrl)
            if on_physics is not None:
                on_physics(batch, physics)
            prev_obs = obs
            obs = batch.observe(physics.qpos.copy(), physics.qvel.copy(), sens)
            terms = batch.reward(obs)
            rows.append(record(batch, prev_obs, action, terms))
            length[alive] += 1
            bad = batch.unstable(obs) & alive
            terminated |= bad
            alive &= ~bad
            if on_step is not None:
                on_step(int(alive.sum()))
            if not alive.any():
                break
        stacked = {key: np.stack([r[key] for r in rows], axis=1) for key in rows[0]}
        results = []
        for i in range(b):
            steps = {key: v[i, :length[i]] for key, v in stacked.items()}
            params = {f.name: getattr(batch.params, f.name)[i] for f in dataclasses.fields(batch.params)
                      if f.name != "seed"}
            results.append(EpisodeResult(seed=int(batch.params.seed[i]), surface=batch.surfaces[i],
                                         steps=steps, terminated=bool(terminated[i]),
                                         length=int(length[i]), params=params))
        return results
    finally:
        physics.close()


def own_gains(policy) -> np.ndarray | None:
    """The gains a policy that runs its own safety layer applied in its last ``act`` (an export:
    ``applies_safety_layer``), else None (the controller's safety layer filters the action)."""
    return policy.last_applied if getattr(policy, "applies_safety_layer", False) else None


def default_record(batch: EpisodeBatch, obs: dict, action: np.ndarray, terms: dict) -> dict:
    """Observation at the step, the action taken, the wrench applied and the reward earned."""
    out = {k: v for k, v in obs.items()}
    out["action"] = action
    out["applied_gains"] = batch.applied.copy()
    out["applied_wrench"] = batch.last_wrench.copy()
    out.update({k: v for k, v in terms.items()})
    return out
