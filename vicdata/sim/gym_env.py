"""gymnasium wrapper: ``gymnasium.make("vicdata/WallSlide-v0", surfaces=..., ...)``.

Observations are one float32 Box vector: the chosen observation keys flattened in
order (deployable signals only by default; add privileged ones for an RL teacher).
Actions are the normalised gains (k_l, k_a) in a Box [0, 1]^2. ``terminated`` is
True only on instability (tilt, rate, workspace, NaN); the time limit gives
``truncated``.
"""
from __future__ import annotations

import gymnasium
import numpy as np

from vicdata.config import SimConfig
from vicdata.sim.episode import DEPLOYABLE_KEYS, PRIVILEGED_KEYS
from vicdata.sim.wallslide import load

DEFAULT_KEYS = ("attitude_rpy", "angular_velocity", "position_error", "linear_velocity",
                "imu_accel", "wrench", "gains")


class WallSlideEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, surfaces="train-flat", cfg: SimConfig | dict | None = None,
                 observation_keys=DEFAULT_KEYS, seed: int | None = None):
        if isinstance(cfg, dict):
            cfg = SimConfig.from_dict(cfg)
        self.cfg = cfg or SimConfig()
        unknown = [k for k in observation_keys if k not in DEPLOYABLE_KEYS + PRIVILEGED_KEYS]
        if unknown:
            raise ValueError(f"observation_keys: unknown {unknown} (available: "
                             f"{list(DEPLOYABLE_KEYS + PRIVILEGED_KEYS)})")
        self.keys = tuple(observation_keys)
        self.env = load(surfaces, seed=seed, cfg=self.cfg)
        drawn = self.env.task.random.get_state()
        ts = self.env.reset()                     # to size the observation; the first reset()
        self.env.task.random.set_state(drawn)     # then draws the first episode of the seed
        size = sum(np.asarray(ts.observation[k]).size for k in self.keys)
        self.observation_space = gymnasium.spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self.action_space = gymnasium.spaces.Box(0.0, 1.0, (2,), np.float32)
        self._last_obs = ts.observation

    def _vector(self, observation) -> np.ndarray:
        return np.concatenate([np.asarray(observation[k], dtype=np.float32).ravel() for k in self.keys])

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            # the unseeded resets after this one continue from the seed (gymnasium's contract)
            self.env.task.random.seed(seed)
            self.env.task.set_next_episode(seed, (options or {}).get("surface_index", 0))
        elif options and "episode_seed" in options:
            self.env.task.set_next_episode(options["episode_seed"], options.get("surface_index", 0))
        ts = self.env.reset()
        self._last_obs = ts.observation
        return self._vector(ts.observation), self._info()

    def _info(self) -> dict:
        task = self.env.task
        return {"episode_seed": task.episode_seed, "surface": task.surface.name,
                "observation": self._last_obs}

    def step(self, action):
        ts = self.env.step(np.asarray(action, dtype=np.float64))
        self._last_obs = ts.observation
        terminated = bool(ts.last() and ts.discount == 0.0)
        truncated = bool(ts.last() and not terminated)
        info = self._info()
        info["reward_terms"] = {k: float(v[0]) for k, v in self.env.task.terms.items()}
        return self._vector(ts.observation), float(ts.reward), terminated, truncated, info
