"""The RL teacher: the privileged observation, the asymmetric critic, training, use."""
import dataclasses
import json

import numpy as np
import pytest
import torch

from vicdata.config import SimConfig
from vicdata.errors import VicdataError
from vicdata.learn.ppo import PPOConfig
from vicdata.sim.walls import LOOKAHEAD, Walls
from vicdata.surfaces import parse_surfaces

PATCHY = parse_surfaces("name: patchy\npatches:\n- {length: 0.3, friction: 0.1}\n- {length: 0.08, friction: 0.7}\n"
                        "- {length: 0.5, friction: 0.4}\n- {length: 1.5, friction: 0.2}\n")[0]


def test_friction_ahead_is_the_patch_friction_at_each_lookahead_point():
    walls = Walls.from_surfaces([PATCHY, PATCHY], start_height=1.0)
    s = np.array([0.10, 0.29])
    got = walls.friction_ahead(s)
    # by hand: patch boundaries at 0.30, 0.38, 0.88 m along the path
    expect = {0.10: [0.1, 0.1, 0.1, 0.1], 0.29: [0.1, 0.7, 0.7, 0.4]}
    np.testing.assert_allclose(got, [expect[0.10], expect[0.29]])
    assert got.shape == (2, len(LOOKAHEAD))


def test_privileged_observation_of_the_env_carries_friction_ahead(nominal):
    from vicdata.sim.vec_env import WallSlideVecEnv

    env = WallSlideVecEnv([PATCHY], 2, cfg=nominal, observation_keys=None, seed=0)
    env.reset()
    obs = env.obs_dicts
    assert obs["privileged_friction_ahead"].shape == (2, 4)
    for _ in range(400):                               # on the wall, sliding up
        env.step(np.full((2, 2), 0.5))
    obs = env.obs_dicts
    s = obs["tip_position"][:, 2] - nominal.task.start_height
    walls = Walls.from_surfaces([PATCHY] * 2, start_height=nominal.task.start_height)
    np.testing.assert_allclose(obs["privileged_friction_ahead"], walls.friction_ahead(s))
    np.testing.assert_allclose(obs["privileged_friction_ahead"][:, 0], obs["privileged_friction"][:, 0])
    env.close()


def test_asymmetric_critic_sees_extras_the_actor_never_reads(bc_student, nominal):
    from vicdata.features.pipeline import FeaturePipeline
    from vicdata.learn.feature_vec_env import FeatureVecEnv
    from vicdata.learn.finetune import FinetuneConfig
    from vicdata.learn.ppo import make_ppo, to_student
    from vicdata.sim.vec_env import WallSlideVecEnv

    student, out = bc_student
    extra = FeaturePipeline({"name": "critic", "contact": {"tool_mass": 0.0, "tool_arm": 0.0}, "features": [
        {"name": "mu", "source": "privileged_friction"}, {"name": "gap", "source": "privileged_gap"}]})
    venv = WallSlideVecEnv([PATCHY], 2, cfg=nominal, observation_keys=None, seed=0)
    env = FeatureVecEnv(venv, student.pipeline, student.output_alpha, critic_pipeline=extra)
    x = env.reset()
    assert x.shape == (2, len(student.pipeline.names) + 2)
    np.testing.assert_allclose(x[:, -2:], extra.raw(venv.obs_dicts), rtol=1e-6)
    cfg = FinetuneConfig(keep_rule="return", policy=str(out), envs=2, ppo=PPOConfig(rollout_steps=64, batch_size=32))
    model = make_ppo(student, env, cfg.ppo, cfg.seed, cfg.from_scratch,
                     critic_norm=(np.array([0.3, 0.0]), np.array([0.2, 0.01])))
    obs = torch.as_tensor(x)
    other = obs.clone()
    other[:, -2:] += torch.tensor([0.5, 0.2])
    with torch.no_grad():
        a0 = model.policy.get_distribution(obs).distribution.mean
        a1 = model.policy.get_distribution(other).distribution.mean
        v0, v1 = model.policy.predict_values(obs), model.policy.predict_values(other)
    torch.testing.assert_close(a0, a1, rtol=0, atol=0)      # the actor ignores the critic's extras
    assert (v0 - v1).abs().max() > 1e-4                       # the critic reads them
    # and the BC actor is unchanged: the logits equal the student's at the start
    logits = student.module.logits(torch.as_tensor(x[:, :-2]))
    torch.testing.assert_close(a0, logits, rtol=1e-5, atol=1e-5)
    back = to_student(model.policy, student, {})
    assert back.pipeline.names == student.pipeline.names
    env.close()


@pytest.fixture(scope="module")
def rl_teacher(tmp_path_factory):
    from vicdata.learn.rl_teacher import TEACHER_PPO, TeacherConfig, train_teacher

    out = tmp_path_factory.mktemp("rl") / "rl-teacher"
    cfg = TeacherConfig(surfaces="train-flat", steps=1024, envs=4, duration_s=4.0, norm_episodes=2,
                        stages=("train-flat", "train-step"),
                        ppo=dataclasses.replace(TEACHER_PPO, rollout_steps=512, batch_size=256))
    return train_teacher(cfg, out, eval_every=512, eval_episodes=2, progress=False), out


def test_rl_teacher_is_a_model_directory_usable_as_a_policy(rl_teacher):
    from vicdata.policies.factory import parse_policy
    from vicdata.sim.batched import run_batch

    teacher, out = rl_teacher
    cfg = json.loads((out / "config.json").read_text())
    assert cfg["kind"] == "rl-teacher" and cfg["privileged"] is True
    assert cfg["teacher_training"]["env_steps"] >= 1024 and cfg["teacher_training"]["stages"] == ["train-flat", "train-step"]
    names = teacher.pipeline.names
    assert {"mu_ahead_0", "mu_ahead_10cm", "height_ahead_5cm", "applied_k_l", "tip_gap"} <= set(names)
    # normalisation from handcrafted-teacher episodes: the friction ahead has a task-sized scale
    mean = dict(zip(names, cfg["normalization"]["mean"]))
    assert 0.05 < mean["mu_ahead_0"] < 0.8
    evals = json.loads((out / "metrics.json").read_text())["evaluations"]
    assert [e["stage"] for e in evals] == [0, 1]
    policy = parse_policy(str(out))
    sim = SimConfig().replace(task=dict(duration_s=2.0))
    from vicdata.surfaces import load_surfaces
    res = run_batch(load_surfaces("train-flat")[:2], [1, 2], policy, sim)
    g = np.concatenate([r.steps["action"] for r in res])
    assert np.isfinite(g).all() and (g >= 0).all() and (g <= 1).all()


def test_rl_teacher_labels_a_dataset_and_its_weights_define_the_identity(rl_teacher, tmp_path):
    from vicdata.generate import GenerateConfig, generate
    from vicdata.data.load import load_dataset
    from vicdata.learn.dagger import dataset_teacher

    _, out = rl_teacher
    cfg = GenerateConfig(surfaces="train-flat", episodes=2, seed=3, teacher=str(out), sim={"task": {"duration_s": 2.0}})
    ident = cfg.identity()
    assert len(ident["teacher_sha256"]) == 64
    generate(cfg, tmp_path / "d", progress=False)
    ds = load_dataset(tmp_path / "d", "all")
    assert ds.provenance["generate"]["teacher"] == str(out)
    assert type(dataset_teacher(ds.provenance, ds.root)).__name__ == "Student"
    with pytest.raises(VicdataError, match="generate.teacher is missing"):
        dataset_teacher({"generate": {}}, "some/dataset")
    with pytest.raises(VicdataError, match="'gone/model' is not here"):
        dataset_teacher({"generate": {"teacher": "gone/model"}}, "some/dataset")


def test_rl_teacher_cannot_be_exported(rl_teacher, tmp_path):
    from vicdata.deploy.export import export_policy

    _, out = rl_teacher
    with pytest.raises(VicdataError, match="privileged_friction_ahead.*which a vehicle does not measure"):
        export_policy(str(out), ["c"], tmp_path / "e")
