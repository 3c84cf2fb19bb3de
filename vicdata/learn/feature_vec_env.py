"""The vector environment as a student sees it: feature-pipeline observations, logit actions.

What PPO trains is the student as deployed: its actions are the logits of the student's
network; the sigmoid and the student's output low-pass (``config["output_filter"]``, per-episode
state) turn them into the commanded gains, which the controller's own gain filter then applies.
The observation is the student's features (a pipeline that reads ``gains``, the gains the
controller applies, makes the problem PPO sees Markov in them: fine-tuning's ``observe_gains``).
Every slot restarts on its own (the pipeline's and the output filter's state of a restarted slot
start again at its first sample, as a fresh :class:`~vicdata.policies.student.Student` does).
"""
from __future__ import annotations

import gymnasium
import numpy as np
from stable_baselines3.common.vec_env import VecEnvWrapper

from vicdata.config import SimConfig
from vicdata.control import reward
from vicdata.features.pipeline import FeaturePipeline, FilterState
from vicdata.sim.episode import StateError
from vicdata.sim.vec_env import WallSlideVecEnv
from vicdata.policies.teacher import HandcraftedTeacher
from vicdata.sim.batched import run_batch
from vicdata.learn.lagrangian import contact_cost

LOGIT_LIMIT = 8.0


def sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.asarray(x, dtype=np.float64)))


def feature_stats(pipeline: FeaturePipeline, surfaces, sim: SimConfig, episodes: int = 6,
                  seed: int = 20_000) -> tuple[np.ndarray, np.ndarray]:
    """Mean and std (floored) of ``pipeline``'s features over episodes of the handcrafted teacher,
    walls evenly spread over ``surfaces``: the normalisation of a network trained from scratch
    (the RL teacher) and of an asymmetric critic's extra inputs (fine-tuning)."""

    picks = [surfaces[(i * len(surfaces)) // episodes] for i in range(episodes)]
    filters = pipeline.start()              # one batch: every episode starts at the first call
    res = run_batch(picks, [seed + i for i in range(episodes)], HandcraftedTeacher(), sim,
                    record=lambda b, obs, a, t: {"x": pipeline.step(obs, filters)})
    x = np.concatenate([r.steps["x"] for r in res])
    return x.mean(0), np.maximum(x.std(0), 1e-3)


class FeatureVecEnv(VecEnvWrapper):
    """:param critic_pipeline: extra inputs for an asymmetric critic (e.g. privileged signals),
        appended after the actor's features (their raw values; the actor never reads them)."""

    def __init__(self, venv: WallSlideVecEnv, pipeline: FeaturePipeline, output_alpha: float = 1.0,
                 critic_pipeline: FeaturePipeline | None = None):
        if venv.keys is not None:
            raise ValueError("FeatureVecEnv needs a WallSlideVecEnv built with observation_keys=None")
        self.pipeline, self.output_alpha = pipeline, float(output_alpha)
        self.critic_pipeline = critic_pipeline
        self.n_actor = len(pipeline.names)
        n = self.n_actor + (len(critic_pipeline.names) if critic_pipeline is not None else 0)
        super().__init__(venv, observation_space=gymnasium.spaces.Box(-np.inf, np.inf, (n,), np.float32),
                         action_space=gymnasium.spaces.Box(-LOGIT_LIMIT, LOGIT_LIMIT, (2,), np.float32))
        self._filters = FilterState()             # the pipeline's filter state (N episodes)
        self._cmd: np.ndarray | None = None      # the output filter's state (N, 2); NaN: not started
        self.episodes: list[dict] = []
        self._acc: dict[str, np.ndarray] = {}
        self.step_costs: np.ndarray | None = None
        """The last step's cost per slot (:func:`vicdata.learn.lagrangian.contact_cost`: time off the
        wall while sliding, the rest of the slide on going unstable), summed per episode as ``cost``."""

    # -- saving and restoring ----------------------------------------------------------------
    def state_dict(self) -> dict:
        """Everything that changes as the episodes run, as plain data: the pipeline's and the
        output filter's state, the running sums of the episodes under way, the finished episodes
        (their sums, wall and seed) and the stepper's :meth:`WallSlideVecEnv.state_dict`."""
        if self._cmd is None:
            raise RuntimeError("state_dict() of an environment that was never reset")
        n = self.num_envs
        names = ("length", *reward.TERMS, "reward", "cost",
                 *[k for k in self._acc if k not in ("length", *reward.TERMS, "reward", "cost")])
        acc = {k: self._acc[k].copy() if k in self._acc else
               np.zeros(n, dtype=int if k == "length" else np.float64) for k in names}
        return {"filters": self._filters.state_dict(), "cmd": self._cmd.copy(), "acc": acc,
                "episodes": [dict(e) for e in self.episodes], "venv": self.venv.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict` into an environment built with the same arguments (the
        stepper's episodes are built again by code; the arrays' shapes and kinds are those this
        environment holds: the caller checks them)."""
        try:
            self.venv.load_state_dict(state["venv"])
        except StateError as exc:
            raise StateError(f"venv.{exc.field}", exc.problem) from None
        self._filters = FilterState()
        self._filters.load_state_dict(state["filters"])
        self._cmd = np.array(state["cmd"])
        self._acc = {k: np.array(v) for k, v in state["acc"].items()}
        self.episodes = [dict(e) for e in state["episodes"]]

    def reset(self) -> np.ndarray:
        self.venv.reset()
        obs = self.venv.obs_dicts
        n = self.num_envs
        self._filters = FilterState()
        feat = self.pipeline.step(obs, self._filters)
        self._cmd = np.full((n, 2), np.nan)
        self._acc = {"length": np.zeros(n, dtype=int)}
        return self._vector(feat, obs)

    def _vector(self, feat: np.ndarray, obs: dict) -> np.ndarray:
        if self.critic_pipeline is None:
            return feat.astype(np.float32)
        return np.concatenate([feat, self.critic_pipeline.raw(obs)], 1).astype(np.float32)

    # -- step --------------------------------------------------------------------------------
    def commanded(self, logits: np.ndarray) -> np.ndarray:
        """Logits (N, 2) -> the gains sent to the controller (sigmoid, then the output filter)."""
        y = sigmoid(np.clip(logits, -LOGIT_LIMIT, LOGIT_LIMIT))
        if self.output_alpha < 1.0:
            fresh = np.isnan(self._cmd)
            y = np.where(fresh, y, self._cmd + self.output_alpha * (y - self._cmd))
        self._cmd = y
        return y

    def _costs(self, obs: dict, rows: np.ndarray, term: dict | None, infos: list) -> np.ndarray:
        """(N,) this step's contact cost, from the observation each slot reached (a finished slot's
        terminal one)."""
        force, t = obs["privileged_contact_force"][:, 0].copy(), obs["time"][:, 0].copy()
        unstable = np.zeros(self.num_envs, dtype=bool)
        if len(rows):
            force[rows], t[rows] = term["privileged_contact_force"][:, 0], term["time"][:, 0]
            unstable[rows] = [not infos[i]["TimeLimit.truncated"] for i in rows]
        return contact_cost(force, t, unstable, self.venv.cfg.task)

    def step_async(self, actions: np.ndarray) -> None:
        self.venv.step_async(self.commanded(np.asarray(actions, dtype=np.float64).reshape(self.num_envs, 2)))

    def step_wait(self):
        _, reward, done, infos = self.venv.step_wait()
        obs = self.venv.obs_dicts                   # restarted slots: their first observation
        rows = np.flatnonzero(done)
        term = {k: np.stack([infos[i]["terminal_obs_dict"][k] for i in rows]) for k in obs} if len(rows) else None
        self.step_costs = self._costs(obs, rows, term, infos)
        self._acc["length"] += 1
        for k, v in (*self.venv.terms.items(), ("cost", self.step_costs)):   # every term, the return, the cost
            self._acc.setdefault(k, np.zeros(self.num_envs))
            self._acc[k] += v
        if len(rows):
            # the terminal observation, through the state the episode ended with
            term_vec = self._vector(self.pipeline.step(term, self._filters.take(rows)), term)
            for j, i in enumerate(rows):
                infos[i]["terminal_observation"] = term_vec[j]
                self.episodes.append({**{k: float(v[i]) for k, v in self._acc.items()},
                                      "unstable": not infos[i]["TimeLimit.truncated"],
                                      "surface": infos[i]["surface"], "episode_seed": infos[i]["episode_seed"]})
                for v in self._acc.values():
                    v[i] = 0
        feat = self.pipeline.step(obs, self._filters)
        if len(rows):                               # restarted slots: filters start again
            feat[rows] = self.pipeline.restart({k: v[rows] for k, v in obs.items()}, self._filters, rows)
        self._cmd[rows] = np.nan
        return self._vector(feat, obs), reward, done, infos
