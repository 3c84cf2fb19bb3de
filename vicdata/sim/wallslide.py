"""The dm_control wall-sliding task: ``load(surfaces, seed)`` -> ``control.Environment``.

One file per task, as in the dm_control suite. The Task owns its RandomState,
from which it draws each episode's seed and surface; everything around the
physics (randomisation, reference, sensing, control, reward) is the shared
batch-first :class:`~vicdata.sim.episode.EpisodeBatch` used with a batch of one.
"""
from __future__ import annotations

import collections

import numpy as np
from dm_control.rl import control
from dm_control.suite import base
from dm_control.mujoco import engine
from dm_env import specs

from vicdata.config import SimConfig
from vicdata.sim.episode import EpisodeBatch
from vicdata.sim.model import PatchSlots, apply_contact, apply_vehicle, build_mjcf, check_patches, patch_slots
from vicdata.sim.physics import initial_sensors, step_period
from vicdata.surfaces import Surface, load_surfaces


class Physics(engine.Physics):
    """MuJoCo physics whose ``step(n)`` is one control period with averaged sensors."""

    sensor_mean: np.ndarray | None = None

    def step(self, nstep: int = 1) -> None:
        self.sensor_mean = step_period(self.model.ptr, self.data.ptr, self.data.ctrl.copy(), nstep)

    def tip_position(self) -> np.ndarray:
        """Ball centre from MuJoCo's own kinematics (a check on the analytic one)."""
        return self.named.data.geom_xpos["tip"].copy()


class WallSlide(base.Task):
    """Slide the ball tip up the wall; actions are the normalised gains (k_l, k_a) in [0, 1]."""

    def __init__(self, surfaces: list[Surface], cfg: SimConfig, random=None):
        super().__init__(random=random)
        if not surfaces:
            raise ValueError("WallSlide needs at least one surface")
        for s in surfaces:
            s.check_travel(cfg.task.travel)
        self.surfaces, self.cfg = surfaces, cfg
        self.batch: EpisodeBatch | None = None
        self._next: tuple[int, int] | None = None
        self.episode_seed: int | None = None
        self.surface: Surface | None = None
        self.terms: dict[str, np.ndarray] | None = None

    def set_next_episode(self, seed: int, surface_index: int = 0) -> None:
        """Fix the seed and surface of the next episode (instead of drawing them)."""
        if not 0 <= surface_index < len(self.surfaces):
            raise IndexError(f"surface_index {surface_index} out of range 0..{len(self.surfaces) - 1}")
        self._next = (int(seed), int(surface_index))

    applied_gains = None
    """Set before ``env.step`` by a caller whose policy runs its own safety layer: the normalised
    gains (2,) it applies this step (consumed by the step)."""

    def initialize_episode(self, physics: Physics) -> None:
        if self._next is not None:
            seed, index = self._next
            self._next = None
        else:
            seed = int(self.random.randint(2**31 - 1))
            index = int(self.random.randint(len(self.surfaces)))
        self.episode_seed, self.surface = seed, self.surfaces[index]
        self.batch = EpisodeBatch([self.surface], [seed], self.cfg)
        p = self.batch.params
        check_patches(self.batch.surfaces[0])
        apply_vehicle(physics.model.ptr, self.cfg, p.mass[0], p.inertia[0], p.com_offset[0])
        apply_contact(physics.model.ptr, p.contact_stiffness[0], p.contact_damping[0])
        qpos, qvel = self.batch.initial_state()
        self.slots = PatchSlots(patch_slots(physics.model.ptr), 1)
        self.slots.update([physics.model.ptr], self.batch.walls, self.batch.tip_path(qpos))
        physics.sensor_mean = initial_sensors(physics.model.ptr, physics.data.ptr, qpos[0], qvel[0],
                                              self.batch.hover[0])
        self.batch.observe(qpos, qvel, physics.sensor_mean[None])
        self.terms = None

    def action_spec(self, physics: Physics) -> specs.BoundedArray:
        return specs.BoundedArray((2,), np.float64, 0.0, 1.0, name="gains")

    def before_step(self, action, physics: Physics) -> None:
        applied, self.applied_gains = self.applied_gains, None
        physics.data.ctrl[:] = self.batch.control(np.asarray(action)[None],
                                                  None if applied is None else np.asarray(applied)[None])[0]
        self.slots.update([physics.model.ptr], self.batch.walls, self.batch.tip_path())

    def after_step(self, physics: Physics) -> None:
        self.batch.observe(physics.data.qpos[None].copy(), physics.data.qvel[None].copy(),
                           physics.sensor_mean[None])
        self.terms = self.batch.reward(self.batch.obs)

    def get_observation(self, physics: Physics) -> collections.OrderedDict:
        # observe() builds fresh arrays every step, so views are safe to hand out
        return collections.OrderedDict((k, v[0]) for k, v in self.batch.obs.items())

    def get_reward(self, physics: Physics) -> float:
        return float(self.terms["reward"][0]) if self.terms is not None else 0.0

    def get_termination(self, physics: Physics):
        if bool(self.batch.unstable(self.batch.obs)[0]):
            return 0.0
        return None


def load(surfaces: str | list[Surface] = "eval-3patch", seed: int | None = None,
         cfg: SimConfig | None = None) -> control.Environment:
    """The wall-sliding environment on a suite name, spec file or list of surfaces."""
    cfg = cfg or SimConfig()
    if not isinstance(surfaces, list):
        surfaces = load_surfaces(surfaces)
    physics = Physics.from_xml_string(build_mjcf(cfg))
    task = WallSlide(surfaces, cfg, random=seed)
    return control.Environment(physics, task, time_limit=cfg.task.duration_s - 1e-9,
                               n_sub_steps=cfg.task.n_substeps)
