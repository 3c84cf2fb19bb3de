"""A stable-baselines3 ``VecEnv`` over the batched stepper: N wall-sliding episodes in lock-step.

Each control period is one call of MuJoCo's threaded rollout for all N episodes and one call of
each :class:`~vicdata.sim.episode.EpisodeBatch` method for the batch, so the per-step Python
cost is shared by the N episodes. An episode that ends (instability, or the time limit) is
restarted on its own at once (SB3's auto-reset: its last observation is in
``infos[i]["terminal_observation"]``), the others run on: every episode has its own clock.

Slot i draws its episodes exactly as ``gymnasium.make("vicdata/WallSlide-v0", seed=seed + i)``
does (a ``RandomState(seed + i)`` picks each episode's seed and wall from the surface list), so
the observation, reward and termination of slot i equal that single environment's, step for
step (tests/test_vec_env.py). With a joined surface list (``train-flat+train-step+train-rock``)
every update holds episodes of every family.
"""
from __future__ import annotations

import copy

import gymnasium
import mujoco
import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from vicdata.config import SimConfig
from vicdata.sim.episode import DEPLOYABLE_KEYS, PRIVILEGED_KEYS, EpisodeBatch, Layout, StateError
from vicdata.sim.gym_env import DEFAULT_KEYS
from vicdata.sim.model import PatchSlots, apply_contact, apply_vehicle, check_patches, compile_model, patch_slots
from vicdata.sim.physics import STATE_SPEC, BatchPhysics, initial_sensors
from vicdata.surfaces import Surface, load_surfaces


class WallSlideVecEnv(VecEnv):
    """``n_envs`` episodes of ``vicdata/WallSlide-v0`` stepped together (threads: ``nthread``).

    :param observation_keys: the observation keys flattened in order (as the gym env), or None
        to hand out the observation dicts themselves (``obs_dicts``, used by wrappers that build
        their own observation, e.g. fine-tuning's feature pipeline).
    """

    def __init__(self, surfaces: str | list[Surface] = "train-flat", n_envs: int = 8,
                 cfg: SimConfig | dict | None = None, observation_keys=DEFAULT_KEYS, seed: int = 0,
                 nthread: int = 2, info_terms: bool = True):
        if isinstance(cfg, dict):
            cfg = SimConfig.from_dict(cfg)
        self.cfg = cfg or SimConfig()
        if n_envs < 1:
            raise ValueError(f"n_envs {n_envs}: must be >= 1")
        self.surfaces = load_surfaces(surfaces) if not isinstance(surfaces, list) else surfaces
        if not self.surfaces:
            raise ValueError("WallSlideVecEnv needs at least one surface")
        for s in self.surfaces:
            s.check_travel(self.cfg.task.travel)
        if observation_keys is not None:
            unknown = [k for k in observation_keys if k not in DEPLOYABLE_KEYS + PRIVILEGED_KEYS]
            if unknown:
                raise ValueError(f"observation_keys: unknown {unknown} (available: "
                                 f"{list(DEPLOYABLE_KEYS + PRIVILEGED_KEYS)})")
        self.keys = None if observation_keys is None else tuple(observation_keys)
        self.info_terms = info_terms
        """Put each slot's reward terms in its ``infos`` dict (as the gym env does); off, they are
        only in ``self.terms`` (N,) arrays — a per-step saving for wrappers that read those."""
        self.layout = Layout.for_surfaces(self.surfaces, self.cfg)
        self.randoms = [np.random.RandomState(seed + i) for i in range(n_envs)]
        self.nthread = nthread
        self._base = compile_model(self.cfg)
        self._scratch = mujoco.MjData(self._base)
        self.batch: EpisodeBatch | None = None
        self.physics: BatchPhysics | None = None
        self.episode_seeds = np.zeros(n_envs, dtype=np.int64)
        self.surface_index = np.zeros(n_envs, dtype=np.intp)
        self.terms: dict[str, np.ndarray] | None = None
        self._actions = None
        probe = EpisodeBatch(self.surfaces[:1], [0], self.cfg)
        q, v = probe.initial_state()
        size = self._vector(probe.observe(q, v, np.zeros((1, self._base.nsensordata)))).shape[1]
        obs_space = gymnasium.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self.render_mode = None                   # no rendering (SB3 asks for the attribute)
        super().__init__(n_envs, obs_space, gymnasium.spaces.Box(0.0, 1.0, (2,), np.float32))

    # -- episodes ----------------------------------------------------------------------------
    def _draw(self, rows) -> tuple[list[Surface], list[int]]:
        """The next episode of each slot in ``rows``: as the dm_control task draws it."""
        surfaces, seeds = [], []
        for i in rows:
            r = self.randoms[i]
            seed = int(r.randint(2**31 - 1))
            index = int(r.randint(len(self.surfaces)))
            self.episode_seeds[i], self.surface_index[i] = seed, index
            surfaces.append(self.surfaces[index])
            seeds.append(seed)
        return surfaces, seeds

    def _fresh(self, rows) -> tuple[EpisodeBatch, list, np.ndarray, PatchSlots]:
        """New episodes for ``rows``: their batch (observed once), models, physics states and
        the placement of their walls' patches."""
        return self._build(rows, *self._draw(rows))

    def _build(self, rows, surfaces: list[Surface], seeds: list[int]) -> tuple[EpisodeBatch, list, np.ndarray,
                                                                                PatchSlots]:
        """The episodes of ``seeds`` on ``surfaces`` for ``rows``, as :meth:`_fresh` starts them."""
        fresh = EpisodeBatch(surfaces, seeds, self.cfg, layout=self.layout)
        qpos, qvel = fresh.initial_state()
        p = fresh.params
        models = []
        for j, surface in enumerate(fresh.surfaces):
            check_patches(surface)
            m = copy.copy(self._base) if self.physics is None else self.physics.models[rows[j]]
            apply_vehicle(m, self.cfg, p.mass[j], p.inertia[j], p.com_offset[j])
            apply_contact(m, p.contact_stiffness[j], p.contact_damping[j])
            models.append(m)
        slots = PatchSlots(patch_slots(self._base), len(rows))
        slots.update(models, fresh.walls, fresh.tip_path(qpos))
        sens, states = [], []
        nstate = mujoco.mj_stateSize(self._base, STATE_SPEC)
        for j, m in enumerate(models):
            sens.append(initial_sensors(m, self._scratch, qpos[j], qvel[j], fresh.hover[j]))
            d = self._scratch
            mujoco.mj_resetData(m, d)
            d.qpos[:], d.qvel[:] = qpos[j], qvel[j]
            state = np.zeros(nstate)
            mujoco.mj_getState(m, d, state, STATE_SPEC)
            states.append(state)
        fresh.observe(qpos, qvel, np.stack(sens))
        return fresh, models, np.stack(states), slots

    def _vector(self, obs: dict[str, np.ndarray]) -> np.ndarray:
        if self.keys is None:
            return np.zeros((len(obs["time"]), 1), np.float32)
        return np.concatenate([np.asarray(obs[k], dtype=np.float32).reshape(len(obs["time"]), -1)
                               for k in self.keys], axis=1)

    @property
    def obs_dicts(self) -> dict[str, np.ndarray]:
        """The current observation of every slot as the task's dict (N, ...)."""
        return self.batch.obs

    # -- VecEnv ------------------------------------------------------------------------------
    def reset(self) -> np.ndarray:
        rows = np.arange(self.num_envs)
        self.close()
        self._start(*self._draw(rows))
        return self._vector(self.batch.obs)

    def _start(self, surfaces: list[Surface], seeds: list[int]) -> None:
        """Every slot at the start of the episode of ``seeds`` on ``surfaces``."""
        rows = np.arange(self.num_envs)
        fresh, models, states, self.slots = self._build(rows, surfaces, seeds)
        self.batch = fresh
        qpos, qvel = fresh.initial_state()
        self.physics = BatchPhysics(models, qpos, qvel, self.cfg.task.n_substeps, nthread=self.nthread)
        self.physics.state[:] = states
        self.terms = None
        self.reset_infos = [{} for _ in rows]

    # -- saving and restoring ----------------------------------------------------------------
    def state_dict(self) -> dict:
        """Everything that changes as the episodes run, as plain data (arrays, numbers, dicts and
        lists; no object): each slot's episode (seed and wall), the batch's state, the physics
        state, the patch under each tip and each slot's random generator. An environment built
        with the same arguments, reset and given it with :meth:`load_state_dict` steps on exactly
        as this one does."""
        if self.batch is None:
            raise RuntimeError("state_dict() of an environment that was never reset")
        randoms = [r.get_state() for r in self.randoms]
        return {"episode_seeds": self.episode_seeds.copy(), "surface_index": self.surface_index.copy(),
                "randoms": {"keys": np.stack([s[1] for s in randoms]),
                            "pos": np.array([s[2] for s in randoms], dtype=np.int64),
                            "has_gauss": np.array([s[3] for s in randoms], dtype=np.int64),
                            "cached_gaussian": np.array([s[4] for s in randoms], dtype=np.float64)},
                "batch": self.batch.state_dict(), "physics": {"state": self.physics.state.copy()},
                "slots": {"centre": self.slots.centre.copy()}}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`: the slots' episodes are built again by code from their seeds
        and walls, then given their state (arrays of the shapes and kinds this environment holds:
        the caller checks them)."""
        index, seeds = state["surface_index"], state["episode_seeds"]
        if index.min() < 0 or index.max() >= len(self.surfaces):
            raise StateError("surface_index", f"{index.tolist()} outside [0, {len(self.surfaces)}) (the surfaces)")
        if seeds.min() < 0 or seeds.max() >= 2**31 - 1:
            raise StateError("episode_seeds", f"{seeds.tolist()} outside [0, 2**31 - 1)")
        randoms = state["randoms"]
        for key, top in (("pos", 624), ("has_gauss", 1)):        # numpy does not check them
            if randoms[key].min() < 0 or randoms[key].max() > top:
                raise StateError(f"randoms.{key}", f"{randoms[key].tolist()} outside [0, {top}]")
        self.close()
        self.episode_seeds[:], self.surface_index[:] = seeds, index
        self._start([self.surfaces[k] for k in index.tolist()], seeds.tolist())
        try:
            self.batch.load_state_dict(state["batch"])
        except StateError as exc:
            raise StateError(f"batch.{exc.field}", exc.problem) from None
        self.physics.state[:] = state["physics"]["state"]
        centre = state["slots"]["centre"]
        if np.any(centre < 0) or np.any(centre >= self.batch.walls.count):
            raise StateError("slots.centre", f"{centre.tolist()}: not a patch of each slot's wall "
                                             f"({self.batch.walls.count.tolist()} patches)")
        self.slots.place(self.physics.models, self.batch.walls, centre)
        for i, r in enumerate(self.randoms):
            r.set_state(("MT19937", randoms["keys"][i], int(randoms["pos"][i]), int(randoms["has_gauss"][i]),
                         float(randoms["cached_gaussian"][i])))

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2)

    def step_wait(self):
        batch, physics = self.batch, self.physics
        ctrl = batch.control(self._actions)
        self.slots.update(physics.models, batch.walls, batch.tip_path())
        sens = physics.step(ctrl)
        obs = batch.observe(physics.qpos.copy(), physics.qvel.copy(), sens)
        self.terms = terms = batch.reward(obs)
        terminated = batch.unstable(obs)
        truncated = (batch.steps >= self.cfg.task.n_steps) & ~terminated
        done = terminated | truncated
        vec = self._vector(obs)
        names = [s.name for s in self.surfaces]
        infos = [{"episode_seed": int(seed), "surface": names[k]}
                 for seed, k in zip(self.episode_seeds.tolist(), self.surface_index.tolist())]
        if self.info_terms:
            for i, info in enumerate(infos):
                info["reward_terms"] = {k: float(v[i]) for k, v in terms.items()}
        rows = np.flatnonzero(done)
        if len(rows):
            for i in rows:
                infos[i]["terminal_observation"] = vec[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i])
                infos[i]["terminal_obs_dict"] = {k: v[i].copy() for k, v in obs.items()}
            fresh, _, states, slots = self._fresh(rows)
            self.slots.take_rows(rows, slots)
            batch.replace_rows(rows, fresh)
            physics.state[rows] = states
            vec[rows] = self._vector(fresh.obs)
        return vec, terms["reward"].astype(np.float32), done, infos

    def close(self) -> None:
        if self.physics is not None:
            self.physics.close()
            self.physics = None

    # the attribute interface of a VecEnv (there are no sub-environment objects here)
    def get_attr(self, attr_name, indices=None):
        return [getattr(self, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self, attr_name, value)

    def env_method(self, method_name, *method_args, indices=None, **method_kwargs):
        return [getattr(self, method_name)(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False for _ in self._get_indices(indices)]
