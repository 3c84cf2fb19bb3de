"""Contact as a constraint: PPO-Lagrangian on stable-baselines3, without a fork.

The constrained problem is: maximise the return subject to the expected cost per episode J_c
staying within a budget d. Its Lagrangian relaxation trains the policy on the reward
r − λ c with a multiplier λ ≥ 0 that dual ascent raises while the constraint is violated and
lowers while it holds (the scheme of OmniSafe's and Safety-Gymnasium's PPO-Lagrangian
baselines, whose multiplier is updated once per epoch from the epoch's mean episode cost):

    λ ← min(max(λ + lr (J_c − d), 0), cap)

Three pieces, each usable alone:

* :class:`Lagrangian`: the multiplier and its update (``lr``, ``init``, ``cap``, ``budget``);
* :class:`LagrangianVecEnv`: a wrapper of any SB3 vector environment whose ``infos`` carry a
  per-step ``"cost"`` (or that keeps them as an array, ``step_costs``, as the fine-tuning
  environment does): it returns r − λ c and collects each finished episode's cost;
* :class:`LagrangeCallback`: once per rollout, the mean cost of the episodes that finished in it
  updates λ (no episode finished: λ stays); λ, the episode cost and the budget are logged to
  SB3's logger (and so to TensorBoard) and to :attr:`LagrangeCallback.history`.

The study's cost is :func:`contact_cost`: the time the tool is off the wall during the slide
(the evaluation's ``contact_loss_s``, per control period) plus, when an episode goes unstable, the
rest of its slide — an unstable episode loses contact until the end.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnvWrapper

from vicdata.config import TaskConfig
from vicdata.errors import VicdataError
from vicdata.evaluation.metrics import lost_contact
from vicdata.sim.episode import StateError


@dataclass
class Lagrangian:
    """The multiplier λ of one constraint, J_c ≤ ``budget``, and its dual-ascent update."""

    budget: float
    """d: the largest expected cost per episode allowed."""
    lr: float
    """Step of λ per unit of cost above the budget, at each update."""
    init: float = 0.0
    """λ at the start (clipped to [0, cap])."""
    cap: float = math.inf
    """Largest λ: the most one unit of cost can ever be worth."""
    value: float = field(init=False)

    def __post_init__(self):
        for name in ("budget", "lr", "init", "cap"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not math.isnan(v) and v >= 0):
                raise VicdataError(f"Lagrangian {name} = {v!r}: expected a number >= 0")
        if math.isinf(self.budget) or math.isinf(self.lr) or math.isinf(self.init):
            raise VicdataError("Lagrangian budget, lr and init must be finite")
        self.value = min(max(float(self.init), 0.0), float(self.cap))

    def update(self, cost: float) -> float:
        """One dual-ascent step from the mean episode cost ``cost``: returns the new λ."""
        if not math.isfinite(cost):
            raise VicdataError(f"Lagrangian update with cost {cost!r}: expected a finite number")
        self.value = min(max(self.value + self.lr * (float(cost) - self.budget), 0.0), float(self.cap))
        return self.value

    def state_dict(self) -> dict:
        return {"value": float(self.value), "budget": float(self.budget)}

    def load_state_dict(self, state: dict) -> None:
        value, budget = float(state["value"]), float(state["budget"])
        if not 0.0 <= value <= self.cap:
            raise VicdataError(f"Lagrangian value {value!r}: outside [0, {self.cap}]")
        if not (math.isfinite(budget) and budget >= 0):
            raise VicdataError(f"Lagrangian budget {budget!r}: expected a finite number >= 0")
        self.value, self.budget = value, budget


def contact_cost(force: np.ndarray, time_s: np.ndarray, unstable: np.ndarray, task: TaskConfig) -> np.ndarray:
    """(B,) cost of one control period [s]: the period's length where the true contact force is at
    or below the evaluation's floor during the slide (``evaluation.metrics.lost_contact``), plus
    the rest of the slide where the episode just went unstable."""
    dt = task.control_dt
    sliding = np.asarray(time_s, dtype=float) >= task.slide_start_s
    cost = lost_contact(np.nan_to_num(np.asarray(force, dtype=float), nan=0.0), sliding) * dt
    rest = np.maximum(task.duration_s - np.maximum(np.asarray(time_s, dtype=float), task.slide_start_s), 0.0)
    return cost + np.where(np.asarray(unstable, dtype=bool), rest, 0.0)


class LagrangianVecEnv(VecEnvWrapper):
    """``venv`` trained on r − λ c, where c is each step's ``infos[i]["cost"]`` (0 if absent) and λ
    is ``lagrangian.value``; every finished episode's cost is appended to :attr:`finished` (and
    its return without the penalty to :attr:`finished_returns`)."""

    def __init__(self, venv, lagrangian: Lagrangian):
        super().__init__(venv)
        self.lagrangian = lagrangian
        self._cost = np.zeros(self.num_envs)
        self._ret = np.zeros(self.num_envs)
        self.finished: list[float] = []
        self.finished_returns: list[float] = []

    def reset(self):
        self._cost[:] = 0.0
        self._ret[:] = 0.0
        return self.venv.reset()

    def step_async(self, actions) -> None:
        self.venv.step_async(actions)

    def step_wait(self):
        obs, reward, done, infos = self.venv.step_wait()
        costs = getattr(self.venv, "step_costs", None)       # an environment that keeps them as an array
        cost = np.asarray(costs, dtype=np.float64) if costs is not None else \
            np.array([float(info.get("cost", 0.0)) for info in infos])
        self._cost += cost
        self._ret += reward
        for i in np.flatnonzero(done):
            self.finished.append(float(self._cost[i]))
            self.finished_returns.append(float(self._ret[i]))
            self._cost[i] = self._ret[i] = 0.0
        shaped = (np.asarray(reward, dtype=np.float64) - self.lagrangian.value * cost).astype(np.float32)
        return obs, shaped, done, infos

    def state_dict(self) -> dict:
        """The wrapped environment's state, the running sums of the episodes under way, the
        episodes no update has used yet and the multiplier."""
        return {"venv": self.venv.state_dict(), "cost": self._cost.copy(), "return": self._ret.copy(),
                "finished": list(self.finished), "finished_returns": list(self.finished_returns),
                "lagrangian": self.lagrangian.state_dict()}

    def load_state_dict(self, state: dict) -> None:
        try:
            self.venv.load_state_dict(state["venv"])
        except StateError as exc:           # named from this environment down
            raise StateError(f"venv.{exc.field}", exc.problem) from None
        self._cost = np.array(state["cost"], dtype=np.float64)
        self._ret = np.array(state["return"], dtype=np.float64)
        self.finished = [float(x) for x in state["finished"]]
        self.finished_returns = [float(x) for x in state["finished_returns"]]
        self.lagrangian.load_state_dict(state["lagrangian"])

    @property
    def episodes(self) -> list[dict]:
        """The wrapped environment's finished episodes (their sums), when it keeps them."""
        return self.venv.episodes


class LagrangeCallback(BaseCallback):
    """Once per rollout: λ from the mean cost of the episodes that finished in it; λ, that cost,
    their mean return (without the penalty) and the budget to the logger and :attr:`history`."""

    def __init__(self, env: LagrangianVecEnv):
        super().__init__()
        self.env = env
        self.history: list[dict] = []

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        lag = self.env.lagrangian
        if self.env.finished:
            cost = float(np.mean(self.env.finished))
            ret = float(np.mean(self.env.finished_returns))
            lag.update(cost)
            self.history.append({"timesteps": int(self.num_timesteps), "episodes": len(self.env.finished),
                                 "episode_cost": cost, "episode_return": ret, "lambda": lag.value,
                                 "budget": lag.budget})
            self.logger.record("constraint/episode_cost", cost)
            self.logger.record("constraint/episode_return", ret)
            self.env.finished.clear()
            self.env.finished_returns.clear()
        self.logger.record("constraint/lambda", lag.value)
        self.logger.record("constraint/budget", lag.budget)
