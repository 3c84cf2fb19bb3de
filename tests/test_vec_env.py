"""The vector environment over the batched stepper equals the single gym environment."""
import gymnasium
import numpy as np
import pytest

import vicdata  # noqa: F401  (registers vicdata/WallSlide-v0)
from vicdata.config import SimConfig
from vicdata.sim.vec_env import WallSlideVecEnv

# short episodes, and a tilt limit the random gains cross now and then, so that episodes end
# both ways (time limit and instability) and at different steps in different slots
CFG = SimConfig().replace(task=dict(duration_s=5.2), termination=dict(max_tilt_deg=4.0))
SURFACES = "train-flat+train-rock"


def actions(n_envs: int, steps: int, seed: int = 3) -> np.ndarray:
    """Low k_l, mid k_a for the first 560 steps (the first episode reaches its time limit), then a
    random walk of the gains (later episodes tilt past the limit, each at its own step)."""
    rng = np.random.default_rng(seed)
    slow = np.cumsum(rng.normal(0.0, 0.08, (steps, n_envs, 2)), axis=0)
    out = (0.5 + 0.5 * np.tanh(slow)).astype(np.float32)
    out[:560] = (0.0, 0.5)                  # low k_l, mid k_a: about 2 deg of tilt
    return out


def single_run(seed: int, acts: np.ndarray):
    """Obs, reward, done of one gym env driven by ``acts`` (T, 2), auto-reset as SB3 does."""
    env = gymnasium.make("vicdata/WallSlide-v0", surfaces=SURFACES, cfg=CFG, seed=seed).unwrapped
    obs, _ = env.reset()
    out = {"obs": [], "reward": [], "done": [], "terminal": [], "first": [obs]}
    for a in acts:
        o, r, term, trunc, info = env.step(a)
        done = term or trunc
        if done:
            out["terminal"].append((len(out["reward"]), o, bool(trunc)))
            o, _ = env.reset()
        out["obs"].append(o)
        out["reward"].append(r)
        out["done"].append(done)
    return {k: (np.array(v) if k in ("obs", "reward", "done") else v) for k, v in out.items()}


def vec_run(n_envs: int, acts: np.ndarray, seed: int = 11):
    env = WallSlideVecEnv(SURFACES, n_envs, cfg=CFG, seed=seed, nthread=2)
    first = env.reset()
    obs, rew, done, terminal = [], [], [], []
    for k, a in enumerate(acts):
        o, r, d, infos = env.step(a)
        for i in np.flatnonzero(d):
            terminal.append((i, k, infos[i]["terminal_observation"], infos[i]["TimeLimit.truncated"]))
        obs.append(o)
        rew.append(r)
        done.append(d)
    env.close()
    return first, np.array(obs), np.array(rew), np.array(done), terminal


@pytest.mark.parametrize("n_envs", [1, 8])
def test_vector_env_equals_single_envs_step_for_step(n_envs):
    steps = 1200                                  # > 2 episodes of 520 steps each
    acts = actions(n_envs, steps)
    first, obs, rew, done, terminal = vec_run(n_envs, acts)
    ended = {"time limit": 0, "unstable": 0}
    for i in range(n_envs):
        ref = single_run(11 + i, acts[:, i])
        np.testing.assert_array_equal(first[i], ref["first"][0])
        np.testing.assert_array_equal(obs[:, i], ref["obs"])          # bit-identical
        np.testing.assert_array_equal(rew[:, i], ref["reward"].astype(np.float32))
        np.testing.assert_array_equal(done[:, i], ref["done"])
        mine = [(k, o, t) for j, k, o, t in terminal if j == i]
        assert len(mine) == len(ref["terminal"]) >= 2
        for (k, o, t), (k2, o2, t2) in zip(mine, ref["terminal"]):
            assert k == k2 and t == t2
            np.testing.assert_array_equal(o, o2)
            ended["time limit" if t else "unstable"] += 1
    # both ways of ending happened (so per-slot restarts at different steps were exercised)
    assert ended["time limit"] >= 1 and ended["unstable"] >= 1, ended


def test_vector_env_is_an_sb3_vecenv_and_spreads_episodes_over_the_walls():
    from stable_baselines3.common.vec_env import VecEnv

    env = WallSlideVecEnv(SURFACES, 16, cfg=CFG, seed=0)
    assert isinstance(env, VecEnv)
    obs = env.reset()
    single = gymnasium.make("vicdata/WallSlide-v0", surfaces=SURFACES, cfg=CFG, seed=0)
    assert obs.shape == (16,) + single.observation_space.shape
    names = {env.surfaces[i].name for i in env.surface_index}
    families = {n.split("-")[1] for n in names}
    assert len(names) >= 6 and len(families) == 2, names
    _, r, _, infos = env.step(np.full((16, 2), 0.5))
    assert infos[3]["reward_terms"]["reward"] == pytest.approx(float(r[3]))
    assert infos[3]["surface"] == env.surfaces[env.surface_index[3]].name
    env.close()
    lean = WallSlideVecEnv(SURFACES, 16, cfg=CFG, seed=0, info_terms=False)   # terms only as arrays
    lean.reset()
    _, r2, _, infos = lean.step(np.full((16, 2), 0.5))
    assert "reward_terms" not in infos[3] and np.array_equal(r, r2)
    np.testing.assert_allclose(lean.terms["reward"], r2, rtol=1e-6)
    lean.close()


def test_vector_env_rejects_bad_arguments():
    with pytest.raises(ValueError, match="n_envs"):
        WallSlideVecEnv(SURFACES, 0, cfg=CFG)
    with pytest.raises(ValueError, match="observation_keys: unknown"):
        WallSlideVecEnv(SURFACES, 2, cfg=CFG, observation_keys=("wrench", "nope"))


def test_feature_vector_env_equals_the_offline_pipeline_and_the_output_filter():
    """Features online in the vector env (slots restarting on their own) equal the pipeline run
    offline over each recorded episode; the commanded gains are sigmoid + the output low-pass."""
    from vicdata.features import lowpass
    from vicdata.features.pipeline import FeaturePipeline
    from vicdata.learn.feature_vec_env import FeatureVecEnv, sigmoid

    pipe = FeaturePipeline.named("paper6")                   # low-pass features: state matters
    a_out = lowpass.alpha(2.0, 100.0)
    n, steps = 3, 1200
    raw_env = WallSlideVecEnv(SURFACES, n, cfg=CFG, seed=5, observation_keys=None)
    env = FeatureVecEnv(raw_env, pipe, output_alpha=a_out)
    logits = 4.0 * (actions(n, steps, seed=9) - 0.5)
    feats = [env.reset()]
    episodes = [[{k: v[i].copy() for k, v in raw_env.obs_dicts.items()}] for i in range(n)]
    done_eps = [[] for _ in range(n)]
    cmd_prev = np.full((n, 2), np.nan)
    for k in range(steps):
        obs, _, done, infos = env.step(logits[k])
        y = sigmoid(logits[k])
        expect = np.where(np.isnan(cmd_prev), y, cmd_prev + a_out * (y - cmd_prev))
        # the output filter's state: this period's command, restarted (NaN) where an episode ended
        np.testing.assert_allclose(env._cmd, np.where(done[:, None], np.nan, expect), rtol=0, atol=1e-12)
        cmd_prev = np.where(done[:, None], np.nan, expect)
        for i in range(n):
            if done[i]:
                episodes[i].append(infos[i]["terminal_obs_dict"])
                feats_i = np.stack([f[i] for f in feats[-len(episodes[i]) + 1:]] + [infos[i]["terminal_observation"]])
                done_eps[i].append((episodes[i], feats_i))
                episodes[i] = [{kk: v[i].copy() for kk, v in raw_env.obs_dicts.items()}]
            else:
                episodes[i].append({kk: v[i].copy() for kk, v in raw_env.obs_dicts.items()})
        feats.append(obs)
    checked = 0
    for i in range(n):
        for ep, online in done_eps[i]:
            signals = {key: np.stack([o[key] for o in ep]) for key in ep[0]}
            offline = pipe.transform(signals)
            assert offline.shape == online.shape
            np.testing.assert_allclose(online, offline.astype(np.float32), rtol=1e-5, atol=1e-6)
            checked += 1
    assert checked >= 2 * n
    assert len(env.episodes) == checked and all(e["length"] > 0 for e in env.episodes)
    env.close()
