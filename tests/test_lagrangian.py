"""PPO-Lagrangian: the multiplier's update by hand, the reward the wrapper returns, the study's
contact cost, and a run on a toy constrained problem whose answer is known."""
import gymnasium
import numpy as np
import pytest
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv

from vicdata.config import TaskConfig
from vicdata.errors import VicdataError
from vicdata.learn.lagrangian import LagrangeCallback, Lagrangian, LagrangianVecEnv, contact_cost


def test_the_multiplier_rises_by_lr_times_the_excess_falls_below_the_budget_and_stays_in_0_cap():
    lag = Lagrangian(budget=1.0, lr=0.5)
    assert lag.value == 0.0
    assert lag.update(3.0) == pytest.approx(1.0)            # excess 2: + 0.5 * 2
    assert lag.update(0.2) == pytest.approx(0.6)            # 0.8 below: - 0.4
    assert lag.update(0.0) == pytest.approx(0.1)
    assert lag.update(0.0) == 0.0                           # would be -0.4: never negative
    assert lag.update(1.0) == 0.0                           # at the budget: unchanged
    capped = Lagrangian(budget=0.0, lr=10.0, init=2.0, cap=5.0)
    assert capped.value == 2.0 and capped.update(100.0) == 5.0 and capped.update(0.5) == 5.0
    assert Lagrangian(budget=1.0, lr=1.0, init=9.0, cap=3.0).value == 3.0
    for bad in (dict(budget=-1.0, lr=1.0), dict(budget=1.0, lr=float("nan")), dict(budget=1.0, lr=1.0, cap=-2.0)):
        with pytest.raises(VicdataError):
            Lagrangian(**bad)
    with pytest.raises(VicdataError, match="finite"):
        Lagrangian(budget=1.0, lr=1.0).update(float("inf"))
    state = capped.state_dict()
    other = Lagrangian(budget=0.0, lr=10.0, cap=5.0)
    other.load_state_dict(state)
    assert other.value == 5.0


class _Scripted(gymnasium.Env):
    """Episodes of 3 steps; reward 1 and cost 0.5 at every step."""
    observation_space = gymnasium.spaces.Box(-1, 1, (1,), np.float32)
    action_space = gymnasium.spaces.Box(-1, 1, (1,), np.float32)

    def reset(self, seed=None, options=None):
        self.t = 0
        return np.zeros(1, np.float32), {}

    def step(self, action):
        self.t += 1
        return np.zeros(1, np.float32), 1.0, False, self.t >= 3, {"cost": 0.5}


def test_the_wrapper_returns_reward_minus_lambda_cost_and_collects_episode_costs():
    lag = Lagrangian(budget=1.0, lr=1.0, init=4.0)
    env = LagrangianVecEnv(DummyVecEnv([_Scripted, _Scripted]), lag)
    env.reset()
    rewards = []
    for _ in range(3):
        _, r, done, _ = env.step(np.zeros((2, 1), np.float32))
        rewards.append(r)
    np.testing.assert_allclose(rewards, np.full((3, 2), 1.0 - 4.0 * 0.5))
    assert done.all() and env.finished == [1.5, 1.5] and env.finished_returns == [3.0, 3.0]


def test_contact_cost_is_the_time_off_the_wall_while_sliding_plus_the_rest_of_the_slide_when_unstable():
    task = TaskConfig()
    dt, s0 = task.control_dt, task.slide_start_s
    force = np.array([0.0, 0.1, 0.5, 0.0, 0.0])
    t = np.array([s0 - 0.5, s0 + 1.0, s0 + 1.0, s0 + 2.0, task.duration_s - 1.0])
    unstable = np.array([False, False, False, True, False])
    cost = contact_cost(force, t, unstable, task)
    # before the slide: free; at or below the 0.2 N floor while sliding: one period; unstable: the rest
    np.testing.assert_allclose(cost, [0.0, dt, 0.0, dt + (task.duration_s - s0 - 2.0), dt])


class _Toy(gymnasium.Env):
    """One-step episodes: action a in [-1, 1], reward -(a - 1)^2, cost (a + 1) / 2. Unconstrained,
    a = 1 (cost 1); with budget 0.25 the answer is a = -0.5, where the multiplier balances the
    slopes: 2 (1 - a) = lambda / 2, lambda* = 6."""
    observation_space = gymnasium.spaces.Box(-1, 1, (1,), np.float32)
    action_space = gymnasium.spaces.Box(-1, 1, (1,), np.float32)

    def reset(self, seed=None, options=None):
        return np.zeros(1, np.float32), {}

    def step(self, action):
        a = float(np.clip(action[0], -1, 1))
        return np.zeros(1, np.float32), -(a - 1.0) ** 2, True, False, {"cost": (a + 1.0) / 2.0}


def test_a_short_ppo_lagrangian_run_on_a_toy_cost_converges_to_its_budget():
    lag = Lagrangian(budget=0.25, lr=1.0, cap=50.0)
    env = LagrangianVecEnv(DummyVecEnv([_Toy] * 8), lag)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=128, n_epochs=5, learning_rate=3e-3, gamma=0.0,
                gae_lambda=1.0, seed=0, device="cpu", policy_kwargs={"net_arch": [16], "log_std_init": -1.0})
    cb = LagrangeCallback(env)
    model.learn(40_000, callback=cb)
    late = cb.history[-30:]
    assert np.mean([h["episode_cost"] for h in late]) == pytest.approx(0.25, abs=0.02)   # binds at its budget
    assert np.mean([h["lambda"] for h in late]) == pytest.approx(6.0, abs=0.5)          # the analytic multiplier
    assert cb.history[0]["episode_cost"] > 0.4 and cb.history[0]["lambda"] > 0      # it started above the budget
    assert all(h["budget"] == 0.25 for h in cb.history) and len(cb.history) == 40_000 // 256 + 1
