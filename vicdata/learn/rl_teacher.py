"""``vicdata train-teacher``: the study's second teacher, PPO on the privileged observation.

The actor reads the student's six inputs (paper6, unfiltered), the applied gains (the
controller's gain-filter state: the problem is Markov in them) and what only the simulator
knows: the friction of the patches 0, 2, 5 and 10 cm ahead of the tip, the surface heights
2, 5 and 10 cm ahead (relative to the tip's: the local slope and steps), the surface normal at
the contact point and the geometric tip gap. It is trained from random weights with SB3's PPO
on the vector environment (every update holds episodes of every surface family given), the
commanded gains passing through the same sigmoid and 2 Hz output filter as a student's. The
result is a model directory like a student's (``Student``): usable wherever a policy is
(``--policy``, ``--policies``, ``--teacher`` of ``generate`` and of DAgger labels), though not
exportable to a vehicle (its inputs are privileged).

Input normalisation: fixed, the mean and standard deviation of the features over episodes of
the handcrafted teacher on the training surfaces (so the scale of each input is that of the
task, not of the random start). Curriculum (optional): ``stages`` surface lists, each for an
equal share of the steps (the study's flat -> 1 cm -> 2 cm steps).
"""
from __future__ import annotations

from typing import ClassVar

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from tqdm import tqdm

from vicdata import outputs
from vicdata.data.publish import staged_dataset
from vicdata.version import __version__
from vicdata.config import COUNT, SEED, SimConfig, VehicleConfig, check_ranges
from vicdata.errors import VicdataError
from vicdata.features.catalogue import feature_set
from vicdata.features.contact import tool_params
from vicdata.features.pipeline import FeaturePipeline
from vicdata.learn.feature_vec_env import FeatureVecEnv, feature_stats
from vicdata.learn.ppo import PPOConfig, evaluate, evaluation_episodes, make_ppo, progress_callback, to_student
from vicdata.plotting import plot_finetune
from vicdata.policies.student import MLP, Student
from vicdata.sim.vec_env import WallSlideVecEnv
from vicdata.surfaces import load_surfaces

PRIVILEGED_FEATURES = (
    [{k: v for k, v in f.items() if k != "cutoff_hz"} for f in feature_set("paper6")["features"]]
    + [{"name": "applied_k_l", "source": "gains", "index": 0},
       {"name": "applied_k_a", "source": "gains", "index": 1}]
    + [{"name": f"mu_ahead_{d}", "source": "privileged_friction_ahead", "index": i}
       for i, d in enumerate(("0", "2cm", "5cm", "10cm"))]
    + [{"name": f"height_ahead_{d}", "source": "privileged_heights", "index": i}
       for i, d in ((1, "2cm"), (2, "5cm"), (3, "10cm"))]
    + [{"name": "normal_x", "source": "privileged_normal", "index": 0},
       {"name": "normal_z", "source": "privileged_normal", "index": 2},
       {"name": "tip_gap", "source": "privileged_gap"}])


def privileged_pipeline(vehicle=None) -> FeaturePipeline:
    """The RL teacher's inputs (student features, applied gains, privileged surface signals)."""
    spec = {"name": "privileged", "version": 1,
            "doc": "paper6 unfiltered, the applied gains, and the simulator's friction ahead, surface "
                   "heights ahead, contact normal and tip gap (a teacher's inputs, not deployable).",
            "features": [dict(f) for f in PRIVILEGED_FEATURES],
            "contact": tool_params(vehicle or VehicleConfig())}
    return FeaturePipeline(spec)


TEACHER_PPO = PPOConfig(learning_rate=3e-4, rollout_steps=8192, batch_size=1024, n_epochs=5, clip_range=0.2,
                        target_kl=0.05, log_std_init=-0.5)
"""The RL teacher's PPO: from random weights, larger steps than fine-tuning's."""


@dataclass(frozen=True)
class TeacherConfig:
    """What ``vicdata train-teacher`` trains."""

    surfaces: str = "train-flat+train-step+train-rock"
    steps: int = 1_000_000
    envs: int = 32
    seed: int = 0
    stages: tuple[str, ...] = ()
    """Curriculum: surface lists trained in turn, each for ``steps / len(stages)`` (empty: all
    of ``surfaces`` throughout)."""
    hidden: tuple[int, ...] = (64, 64, 64)
    ppo: PPOConfig = dataclasses.field(default_factory=lambda: TEACHER_PPO)
    """PPO's hyperparameters (:data:`TEACHER_PPO`)."""
    output_filter_hz: float = 2.0
    duration_s: float = 15.0
    reward: dict = dataclasses.field(default_factory=dict)
    norm_episodes: int = 6

    ranges: ClassVar[dict[str, str]] = dict(steps="[1, 1e10]", envs="[1, 4096]", seed=SEED, hidden="[1, 65536]",
                                            output_filter_hz="[0, 50]", duration_s="(0, 3600]", norm_episodes=COUNT)
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


def train_teacher(cfg: TeacherConfig, out: str | Path, eval_every: int = 0, eval_episodes: int = 6,
                  progress: bool = True, overwrite: bool = False, tensorboard: str | Path | None = None) -> Student:
    """PPO on the privileged observation; the model directory ``out`` (a model vicdata wrote there
    before is replaced only with ``overwrite``; the new one appears whole). ``tensorboard``: SB3's
    TensorBoard logs there."""
    outputs.claim(out, "model", overwrite, inputs=[*cfg.surfaces.split("+")])
    if cfg.envs < 1:
        raise VicdataError(f"--envs {cfg.envs}: must be >= 1")
    if cfg.steps < cfg.ppo.rollout_steps:
        raise VicdataError(f"--steps {cfg.steps}: must be at least one rollout ({cfg.ppo.rollout_steps} steps)")
    stages = [load_surfaces(s) for s in (cfg.stages or (cfg.surfaces,))]
    every = load_surfaces(cfg.surfaces)
    sim = SimConfig().replace(task=dict(duration_s=cfg.duration_s), reward=dict(cfg.reward))
    pipe = privileged_pipeline()
    torch.manual_seed(cfg.seed)
    mean, std = feature_stats(pipe, every, sim, cfg.norm_episodes)
    mlp = MLP(len(pipe.names), tuple(cfg.hidden))
    mlp.mean.copy_(torch.as_tensor(mean, dtype=torch.float32))
    mlp.std.copy_(torch.as_tensor(std, dtype=torch.float32))
    arch = {"type": "mlp", "inputs": len(pipe.names), "hidden": list(cfg.hidden), "outputs": 2,
            "activation": "leaky_relu", "negative_slope": 0.01, "output": "sigmoid"}
    out_filter = {"output_filter": {"cutoff_hz": cfg.output_filter_hz}} if cfg.output_filter_hz > 0 else {}
    template = Student(mlp, pipe, {"name": Path(out).name, "architecture": arch, "pipeline": pipe.to_dict(),
                                   "normalization": {"mean": mean.tolist(), "std": std.tolist()}, **out_filter})

    def env_for(surfaces):
        venv = WallSlideVecEnv(surfaces, cfg.envs, cfg=sim, observation_keys=None, seed=cfg.seed, info_terms=False)
        return FeatureVecEnv(venv, pipe, output_alpha=template.output_alpha)

    env = env_for(stages[0])
    model = make_ppo(template, env, cfg.ppo, cfg.seed, from_scratch=True, pipeline=pipe,
                     tensorboard=None if tensorboard is None else str(tensorboard))
    eval_surfaces, eval_seeds = evaluation_episodes(every, eval_episodes)
    curve, episodes = [], []
    bar = tqdm(total=cfg.steps, desc="train-teacher", unit="step", unit_scale=True, disable=not progress)
    share = cfg.steps // len(stages)
    for k, surfaces in enumerate(stages):
        if k:
            episodes += env.episodes
            env.close()
            env = env_for(surfaces)
            model.set_env(env)
        goal = cfg.steps if k == len(stages) - 1 else share * (k + 1)
        while model.num_timesteps < goal:
            before = model.num_timesteps
            n = min(eval_every or goal, goal - before)
            model.learn(n, reset_num_timesteps=False, progress_bar=False, callback=progress_callback(bar))
            if eval_every:
                s = to_student(model.policy, template, dict(out_filter), pipe)
                curve.append({"timesteps": int(model.num_timesteps), "stage": k, **evaluate(s, eval_surfaces, eval_seeds, sim)})
                bar.set_postfix(ret=f"{curve[-1]['return']:.0f}")
    bar.close()
    episodes += env.episodes
    env.close()
    config = {"name": Path(out).name, "vicdata_version": __version__, "kind": "rl-teacher",
              "privileged": True, **out_filter,
              "teacher_training": {**dataclasses.asdict(cfg), "env_steps": int(model.num_timesteps),
                                   "selection": "last update (no checkpoint selection)"},
              "train_sim": sim.to_dict()}
    result = to_student(model.policy, template, config, pipe)
    eps = pd.DataFrame(episodes)
    if len(eps):
        eps.insert(0, "episode", np.arange(len(eps)))
    with staged_dataset(Path(out), kind="model") as final:
        final.mkdir(parents=True)
        result.save_pretrained(final)
        eps.to_csv(final / "episodes.csv", index=False)
        if curve:
            pd.DataFrame(curve).to_csv(final / "learning_curve.csv", index=False)
        plot_finetune(eps, curve, final / "learning_curve.png", title=f"RL teacher (PPO, privileged) on {cfg.surfaces}")
        (final / "metrics.json").write_text(json.dumps({"episodes": len(eps), "env_steps": int(model.num_timesteps),
                                                        "evaluations": curve}, indent=1))
    return result
