"""The PPO toolkit shared by fine-tuning (``vicdata finetune``) and the RL teacher
(``vicdata train-teacher``).

A student's MLP is the actor of a stable-baselines3 PPO model: its hidden layers are SB3's
``policy_net``, its output layer ``action_net`` (logits on a symmetric Box, the sigmoid applied
in the gain map), so :func:`make_ppo` started from a behaviour-cloned student reproduces its
policy exactly, and :func:`to_student` turns the trained actor back into a model directory like
any student's. Beside that: the actor's extra inputs (the applied gains), the asymmetric
critic's privileged inputs, the vector environment PPO trains on, switching the actor's training
on and off, a progress-bar callback and the batched evaluation on fixed episodes that
checkpoints are scored with.
"""
from __future__ import annotations

from typing import ClassVar

import copy
from dataclasses import dataclass

import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from vicdata.config import SimConfig, check_ranges
from vicdata.errors import VicdataError
from vicdata.extras import require
from vicdata.evaluation.metrics import episode_metrics
from vicdata.features.pipeline import FeaturePipeline
from vicdata.learn.feature_vec_env import FeatureVecEnv
from vicdata.policies.student import MLP, Student, mask_weights, tower_masks, towers_over
from vicdata.sim.batched import run_batch
from vicdata.sim.table import step_table
from vicdata.sim.vec_env import WallSlideVecEnv


@dataclass(frozen=True)
class PPOConfig:
    """PPO's hyperparameters (stable-baselines3's ``PPO``), one type for fine-tuning and the RL
    teacher; each of them has its own defaults (``FinetuneConfig.ppo``, ``TeacherConfig.ppo``)."""

    learning_rate: float = 1e-4
    """Adam learning rate."""
    rollout_steps: int = 4096
    """Environment steps per update, over all episodes stepped together (``rollout_steps / envs``
    from each)."""
    batch_size: int = 1024
    """Minibatch size. Four minibatches per epoch of a 32-episode rollout (as vectorised PPO does:
    the minibatch grows with the rollout); with 32 episodes this runs 3 410 env steps/s where a
    1 536-step rollout in minibatches of 256 runs 2 848 (same machine, same run)."""
    n_epochs: int = 5
    """Passes over each rollout."""
    gamma: float = 0.99
    """Discount factor."""
    gae_lambda: float = 0.95
    """GAE lambda."""
    clip_range: float = 0.1
    """PPO's clip range of the probability ratio."""
    target_kl: float = 0.02
    """An update's epochs stop early past this KL divergence from the rollout's policy."""
    ent_coef: float = 0.0
    """Entropy bonus."""
    log_std_init: float = -1.0
    """Initial action noise (log std, on the logits)."""

    ranges: ClassVar[dict[str, str]] = dict(learning_rate="(0, 10]", rollout_steps="[1, 1e9]", batch_size="[1, 1e8]",
                                            n_epochs="[1, 10000]", gamma="[0, 1]", gae_lambda="[0, 1]",
                                            clip_range="(0, 10]", target_kl="(0, 100]", ent_coef="[0, 100]",
                                            log_std_init="[-20, 5]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


GAIN_FEATURES = [{"name": "applied_k_l", "source": "gains", "index": 0},
                 {"name": "applied_k_a", "source": "gains", "index": 1}]
GAIN_NORMALIZATION = ([0.5, 0.5], [0.29, 0.29])
"""Input normalisation of the applied gains (uniform on [0, 1]: mean 0.5, std 0.29)."""


def with_gains(pipeline: FeaturePipeline) -> FeaturePipeline:
    """The pipeline plus the two applied gains (unless it reads them already)."""
    if any(f["source"] == "gains" for f in pipeline.spec["features"]):
        return pipeline
    spec = copy.deepcopy(pipeline.spec)
    spec["name"] = f"{spec['name']}+gains"
    spec["features"] = spec["features"] + copy.deepcopy(GAIN_FEATURES)
    return FeaturePipeline(spec)


def actor_inputs(student: Student, pipeline: FeaturePipeline) -> tuple[np.ndarray, np.ndarray]:
    """The normalisation (mean, std) of the actor's inputs: the student's, then the gains'."""
    norm = student.config["normalization"]
    extra = len(pipeline.names) - len(norm["mean"])
    mean = np.r_[norm["mean"], GAIN_NORMALIZATION[0][:extra]]
    std = np.r_[norm["std"], GAIN_NORMALIZATION[1][:extra]]
    return mean, std


CRITIC_FEATURES = [
    {"name": f"mu_ahead_{i}", "source": "privileged_friction_ahead", "index": i} for i in range(4)] + [
    {"name": f"height_ahead_{i}", "source": "privileged_heights", "index": i} for i in (1, 2, 3)] + [
    {"name": "tip_gap", "source": "privileged_gap"}]


def critic_pipeline() -> FeaturePipeline:
    """The asymmetric critic's extra inputs (privileged: never an actor's)."""
    return FeaturePipeline({"name": "critic-privileged", "version": 1, "contact": {"tool_mass": 0.0, "tool_arm": 0.0},
                            "features": copy.deepcopy(CRITIC_FEATURES)})


def make_env(student: Student, pipeline: FeaturePipeline, surfaces, sim: SimConfig, cfg: "FinetuneConfig",
             nthread: int = 2, critic: FeaturePipeline | None = None) -> FeatureVecEnv:
    venv = WallSlideVecEnv(surfaces, cfg.envs, cfg=sim, observation_keys=None, seed=cfg.seed, nthread=nthread,
                           info_terms=False)
    return FeatureVecEnv(venv, pipeline, output_alpha=student.output_alpha, critic_pipeline=critic)


def _normaliser(mean, std, n_actor: int | None = None):
    n = len(mean)
    n_actor = n if n_actor is None else n_actor

    class Normalize(BaseFeaturesExtractor):
        """Fixed input normalisation (kept frozen during training). With an asymmetric critic the
        observation is [actor inputs | critic-only inputs]: the actor's copy multiplies the
        critic-only columns by 0 (``mask``), the critic's copy (``mask`` set to 1 by
        :func:`make_ppo`) sees every column."""

        def __init__(self, observation_space):
            super().__init__(observation_space, features_dim=observation_space.shape[0])
            self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
            self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))
            self.register_buffer("mask", (torch.arange(n) < n_actor).to(torch.float32))

        def forward(self, x):
            return (x - self.mean) / self.std * self.mask
    return Normalize


def make_ppo(student: Student, env, ppo: PPOConfig, seed: int, from_scratch: bool,
             pipeline: FeaturePipeline | None = None, critic_norm: tuple[np.ndarray, np.ndarray] | None = None,
             tensorboard: str | None = None):
    """SB3 PPO with the hyperparameters ``ppo`` whose actor is ``student``'s MLP (its BC weights
    unless ``from_scratch``).
    ``critic_norm``: (mean, std) of the critic-only inputs that ``env`` appends (asymmetric
    critic); the actor never sees them. ``tensorboard``: a directory for SB3's TensorBoard logs
    (the ``tensorboard`` extra)."""
    if tensorboard is not None:
        require("tensorboard", "--tensorboard")
    arch = student.config["architecture"]
    if arch["type"] != "mlp":
        raise VicdataError(f"PPO needs an MLP actor, got {arch['type']!r}")
    pipeline = pipeline or student.pipeline
    mean, std = actor_inputs(student, pipeline)
    n_actor = len(mean)
    if critic_norm is not None:
        mean, std = np.r_[mean, critic_norm[0]], np.r_[std, critic_norm[1]]
    n_steps = max(1, ppo.rollout_steps // env.num_envs)
    policy_kwargs = {"net_arch": {"pi": list(arch["hidden"]), "vf": [64, 64]},
                     "activation_fn": torch.nn.LeakyReLU,
                     "features_extractor_class": _normaliser(mean, std, n_actor),
                     "share_features_extractor": critic_norm is None,
                     "log_std_init": ppo.log_std_init, "ortho_init": True,
                     # one multi-tensor Adam step instead of a Python loop over 20 small tensors: +6 %
                     # env steps/s at 32 episodes
                     "optimizer_kwargs": {"eps": 1e-5, "foreach": True}}
    model = PPO("MlpPolicy", env, learning_rate=ppo.learning_rate, n_steps=n_steps, batch_size=ppo.batch_size,
                n_epochs=ppo.n_epochs, gamma=ppo.gamma, gae_lambda=ppo.gae_lambda, clip_range=ppo.clip_range,
                target_kl=ppo.target_kl, ent_coef=ppo.ent_coef, policy_kwargs=policy_kwargs,
                seed=seed, device="cpu", verbose=0, tensorboard_log=tensorboard)
    if critic_norm is not None:
        model.policy.vf_features_extractor.mask.fill_(1.0)
    if not from_scratch:
        load_bc(model.policy, student.module)
    return model


def load_bc(policy, mlp: MLP) -> None:
    """Copy the student's hidden layers into ``policy_net`` and its head into ``action_net``;
    input columns the student does not have (the applied gains) get zero weights."""
    sd = mlp.state_dict()
    with torch.no_grad():
        for i in (0, 2, 4):
            w = sd[f"body.{i}.weight"]
            target = policy.mlp_extractor.policy_net[i].weight
            target.zero_()
            target[:, :w.shape[1]] = w
            policy.mlp_extractor.policy_net[i].bias.copy_(sd[f"body.{i}.bias"])
        policy.action_net.weight.copy_(sd["head.weight"])
        policy.action_net.bias.copy_(sd["head.bias"])
    if getattr(mlp, "towers", None) is not None:
        keep_towers(policy, mlp)


def keep_towers(policy, mlp: MLP) -> None:
    """A towered student's actor stays towered under PPO: the weights between towers are zero
    and their gradients masked, as in BC (:class:`MLP`). Input columns the student does not have
    (the applied gains) are k_a's tower's only: k_l's tower reads what it read in BC."""
    hidden = tuple(lin.out_features for lin in mlp.body if isinstance(lin, torch.nn.Linear))
    layers = [policy.mlp_extractor.policy_net[i] for i in (0, 2, 4)] + [policy.action_net]
    inputs = layers[0].weight.shape[1]
    mask_weights(layers, tower_masks(inputs, hidden, 2, towers_over(mlp.towers, inputs)))


def to_student(policy, template: Student, config: dict, pipeline: FeaturePipeline | None = None) -> Student:
    """The PPO actor as a student: ``pipeline`` (default the template's) and its normalisation."""
    pipeline = pipeline or template.pipeline
    mean, std = actor_inputs(template, pipeline)
    n = len(pipeline.names)
    hidden = tuple(template.config["architecture"]["hidden"])
    cols = template.config["architecture"].get("towers")
    if cols is not None:
        cols = towers_over(cols, n)
    mlp = MLP(n, hidden, towers=cols)
    sd = {k: v.clone() for k, v in mlp.state_dict().items()}
    sd["mean"] = torch.as_tensor(mean, dtype=torch.float32)
    sd["std"] = torch.as_tensor(std, dtype=torch.float32)
    with torch.no_grad():
        for i in range(0, 2 * len(hidden), 2):       # the actor's columns only (not a critic's extras)
            w = policy.mlp_extractor.policy_net[i].weight.detach().clone()
            sd[f"body.{i}.weight"] = w[:, :n] if i == 0 else w
            sd[f"body.{i}.bias"] = policy.mlp_extractor.policy_net[i].bias.detach().clone()
        sd["head.weight"] = policy.action_net.weight.detach().clone()
        sd["head.bias"] = policy.action_net.bias.detach().clone()
    mlp.load_state_dict(sd)
    arch = {**template.config["architecture"], "inputs": len(pipeline.names)}
    if cols is not None:
        arch["towers"] = cols
    config = {**config, "architecture": arch,
              "pipeline": pipeline.to_dict(), "normalization": {"mean": mean.tolist(), "std": std.tolist()}}
    return Student(mlp, pipeline, config)


def same_policy(a: Student, b: Student) -> bool:
    """True when two students compute the same gains: equal weights, where the wider one's extra
    input columns are all zero (a fine-tuning that kept its start is its parent)."""
    sa, sb = a.module.state_dict(), b.module.state_dict()
    if set(sa) != set(sb):
        return False
    for k in sa:
        x, y = sa[k], sb[k]
        if x.shape != y.shape:
            if k == "body.0.weight" and x.shape[0] == y.shape[0]:
                wide, narrow = (x, y) if x.shape[1] > y.shape[1] else (y, x)
                if not (torch.equal(wide[:, :narrow.shape[1]], narrow) and not wide[:, narrow.shape[1]:].any()):
                    return False
                continue
            if k in ("mean", "std"):
                n = min(len(x), len(y))
                if not torch.equal(x[:n], y[:n]):
                    return False
                continue
            return False
        if not torch.equal(x, y):
            return False
    return True


def _actor_after_warmup(policy, warm: int, anneal: bool) -> None:
    """The actor trainable once the critic's warm-up is over; its log std learnt unless annealed."""
    if warm:
        _set_actor_trainable(policy, True, learn_std=not anneal)
    elif anneal:
        policy.log_std.requires_grad_(False)


def _set_actor_trainable(policy, flag: bool, learn_std: bool = True) -> None:
    for p in list(policy.mlp_extractor.policy_net.parameters()) + list(policy.action_net.parameters()):
        p.requires_grad_(flag)
    policy.log_std.requires_grad_(flag and learn_std)


def progress_callback(bar):
    """An SB3 callback that moves a tqdm bar to the model's environment-step count."""
    class Progress(BaseCallback):
        def _on_step(self) -> bool:
            bar.update(self.model.num_timesteps - bar.n)
            return True
    return Progress()


def evaluate(policy, surfaces, seeds, sim: SimConfig) -> dict:
    """Mean episode return, mean time without contact while sliding (``contact_loss_s``, as the
    evaluation counts it) and instability count of a policy on fixed episodes, batched."""
    res = run_batch(surfaces, seeds, policy, sim)
    returns = [float(r.steps["reward"].sum()) for r in res]
    lost = [episode_metrics(step_table(r.steps, sim), r.steps, r.terminated, sim.task.slide_start_s,
                            sim.task.contact_start_s, sim.task.control_dt, sim.contact.in_contact_gap)["contact_loss_s"]
            for r in res]
    return {"return": float(np.mean(returns)), "contact_loss_s": float(np.mean(lost)),
            "unstable": int(sum(r.terminated for r in res))}


def episode_rows(policy, label: str, surfaces, families, seeds, sim: SimConfig) -> list[dict]:
    """Per-episode metrics (:func:`vicdata.evaluation.metrics.episode_metrics`) of ``policy`` on
    fixed episodes, as rows of an evaluation table (``policy`` = ``label``, ``surface_family`` from
    ``families``, ``surface``, ``episode``, ``seed``): what a judge of checkpoints reads."""
    res = run_batch(surfaces, seeds, policy, sim)
    rows = []
    for i, (r, surface, family, seed) in enumerate(zip(res, surfaces, families, seeds)):
        m = episode_metrics(step_table(r.steps, sim), r.steps, r.terminated, sim.task.slide_start_s,
                            sim.task.contact_start_s, sim.task.control_dt, sim.contact.in_contact_gap)
        rows.append({"policy": label, "surface_family": family, "surface": surface.name, "episode": i,
                     "seed": int(seed), **m})
    return rows


def evaluation_episodes(surfaces: list, n: int) -> tuple[list, list[int]]:
    """Fine-tuning's fixed evaluation episodes: walls evenly spaced over the surface list (so a
    joined set such as flat+step+rock is sampled across its families, not on its first walls)
    and seeds 10 000 + i."""
    return [surfaces[(i * len(surfaces)) // n] for i in range(n)], [10_000 + i for i in range(n)]
