"""``vicdata finetune``: PPO (stable-baselines3) from the behaviour-cloned student.

The actor is the student's MLP (its hidden layers are SB3's ``policy_net``, its output layer
``action_net``: logits on a symmetric Box, the sigmoid applied in the gain map), so loading the
BC weights reproduces the BC policy exactly. Guards against the known collapse at the start of
fine-tuning from a behaviour-cloned actor
(https://github.com/DLR-RM/stable-baselines3/issues/543): the critic is warmed up with the
actor frozen, the action noise starts moderate (``log_std`` -1 on the logits, annealed to -2.5),
the BC input normalisation is kept fixed, the learning rate is small and ``target_kl`` stops
runaway updates. The defaults of :class:`FinetuneConfig` are the fine-tuning recipe;
:func:`direct_rl` trains the same network from random weights with the same budget and its own
hyperparameters (:data:`DIRECT_RL`). The PPO model, its environment and the conversions between
a student and the actor are :mod:`vicdata.learn.ppo`'s, shared with the RL teacher.
"""
from __future__ import annotations

from typing import ClassVar

import dataclasses
import json
import random
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from tqdm import tqdm

from vicdata.version import __version__
from vicdata.config import SEED, SimConfig, check_ranges
from vicdata.control.reward import TERMS
from vicdata.data.home import resolve_model
from vicdata.errors import VicdataError
from vicdata.learn import resume_file
from vicdata.learn.feature_vec_env import feature_stats
from vicdata.learn.ppo import (PPOConfig, _actor_after_warmup, _set_actor_trainable, critic_pipeline, evaluate,
                               evaluation_episodes, make_env, make_ppo, progress_callback, same_policy, to_student,
                               with_gains)
from vicdata.plotting import plot_finetune
from vicdata.policies.student import Student
from vicdata.surfaces import load_surfaces



@dataclass(frozen=True)
class FinetuneConfig:
    """What ``vicdata finetune`` trains."""

    policy: str
    """The BC student's model directory (its pipeline, normalisation and architecture)."""
    surfaces: str = "train-flat"
    steps: int = 30_000
    seed: int = 0
    from_scratch: bool = False
    envs: int = 32
    """Episodes stepped together (the vector environment over the batched stepper); each update
    holds ``ppo.rollout_steps`` environment steps, ``ppo.rollout_steps / envs`` from each."""
    observe_gains: bool = True
    """Add the applied gains (the controller's gain-filter state) to the actor's inputs, so the
    problem PPO sees is Markov in them; their input weights start at zero (the BC policy is
    unchanged at the start)."""
    critic_warmup_steps: int = 8192
    """PPO steps with the actor frozen (only the critic learns) before fine-tuning the actor."""
    ppo: PPOConfig = dataclasses.field(default_factory=PPOConfig)
    """PPO's hyperparameters (small steps and a low initial noise: the start is the BC policy; direct RL's
    are :data:`DIRECT_RL`)."""
    log_std_final: float | None = -2.5
    """If set, the action noise is not learnt but annealed linearly from ``ppo.log_std_init`` to this
    over the actor's training (exploration that stays large enough to matter early); None: learnt."""
    critic_privileged: bool = True
    """Asymmetric critic: the value function also sees the simulator's privileged signals (friction
    at and ahead of the tip, surface heights ahead, tip gap); the actor, which is deployed, never
    does."""
    duration_s: float = 15.0
    reward: dict = dataclasses.field(default_factory=dict)
    """Overrides of the reward weights (``RewardConfig``)."""
    select_surfaces: str = ""
    """Where checkpoints are scored (and the kept one chosen): a surface list disjoint from the
    walls results are reported on, e.g. ``val-flat+val-step+val-rock``; empty: ``surfaces``."""
    keep_best: bool = True
    """Save the policy of the best fixed-episode evaluation on the training surfaces (needs
    ``eval_every``), not the last one: PPO's last update is not always its best."""
    contact_margin_s: float | None = 0.02
    """Keep-best only among checkpoints that hold contact: mean ``contact_loss_s`` on the
    selection episodes at most the start's plus this (the start is always eligible); None: by
    return alone. The task has three criteria and the return alone can buy tilt with contact
    (three 3e6-step fine-tunes selected by return raised heldout-rock's contact loss
    by 0.07-0.12 s while their return was tied)."""

    ranges: ClassVar[dict[str, str]] = dict(steps="[1, 1e10]", seed=SEED, envs="[1, 4096]",
                                            critic_warmup_steps="[0, 1e10]", duration_s="(0, 3600]",
                                            log_std_final="[-20, 5]", contact_margin_s="[-3600, 3600]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


DIRECT_RL = dict(n_epochs=10, learning_rate=3e-4, clip_range=0.2, target_kl=0.05, log_std_init=0.0)
"""Direct RL's own PPO hyperparameters (``from_scratch``; the action noise starts at log std 0 and
is learnt): larger steps than fine-tuning's, which must not leave the BC start at once."""


def direct_rl(cfg: "FinetuneConfig") -> "FinetuneConfig":
    """``cfg`` as direct RL: from random weights with :data:`DIRECT_RL`'s hyperparameters."""
    return dataclasses.replace(cfg, from_scratch=True, log_std_final=None, ppo=dataclasses.replace(cfg.ppo, **DIRECT_RL))


def _annealer(cfg: FinetuneConfig, start: int, total: int):
    """An SB3 callback setting log_std before each rollout: linear from ``log_std_init`` at
    ``start`` steps to ``log_std_final`` at ``total``."""
    class Anneal(BaseCallback):
        def _on_rollout_start(self) -> None:
            frac = min(max((self.model.num_timesteps - start) / max(total - start, 1), 0.0), 1.0)
            value = cfg.ppo.log_std_init + frac * (cfg.log_std_final - cfg.ppo.log_std_init)
            with torch.no_grad():
                self.model.policy.log_std.fill_(value)

        def _on_step(self) -> bool:
            return True
    return Anneal()


def training_sim(student: Student, cfg: FinetuneConfig) -> SimConfig:
    """The simulator the student's data came from (its dataset's overrides: friction
    randomisation, sensor noise), with fine-tuning's episode length and reward on top."""
    data = ((student.config.get("dataset") or {}).get("provenance") or {}).get("generate", {}).get("sim", {})
    return SimConfig.from_dict(data).replace(task=dict(duration_s=cfg.duration_s), reward=dict(cfg.reward))


def make_trainer(student: Student, cfg: FinetuneConfig, surfaces, sim: SimConfig):
    """The vector environment and the PPO model ``cfg`` trains on (the actor's pipeline with the
    applied gains if ``observe_gains``; the privileged critic's inputs and their normalisation if
    ``critic_privileged``): ``(env, model, actor_pipeline)``."""
    pipeline = with_gains(student.pipeline) if cfg.observe_gains else student.pipeline
    critic, critic_norm = None, None
    if cfg.critic_privileged:
        critic = critic_pipeline()
        critic_norm = feature_stats(critic, surfaces, sim)
    env = make_env(student, pipeline, surfaces, sim, cfg, critic=critic)
    return env, make_ppo(student, env, cfg.ppo, cfg.seed, cfg.from_scratch, pipeline, critic_norm), pipeline


RESUME = ".resume.pkl"
"""The resume checkpoint a running fine-tuning keeps in its output directory (removed at the end)."""
SB3_STATE = ("num_timesteps", "_last_obs", "_last_episode_starts", "_last_original_obs", "_n_updates",
             "ep_info_buffer", "ep_success_buffer", "_episode_num", "_current_progress_remaining")
"""What SB3's PPO carries from one ``learn`` call to the next beside its weights and optimiser."""


TORCH_STATE = ("policy", "optimizer", "kept_state", "torch_rng")
"""The parts of a resume checkpoint that are tensors (``torch.save``, read with ``weights_only``)."""


def _save_resume(out: Path, state: dict) -> None:
    """Write the resume checkpoint atomically: a run killed while writing keeps the previous one."""
    out.mkdir(parents=True, exist_ok=True)
    resume_file.write(out / RESUME, {k: v for k, v in state.items() if k not in TORCH_STATE},
                      {k: state[k] for k in TORCH_STATE})


def _resume_state(model, env, cfg, run: dict, done: int, curve, kept, wall_s: float) -> dict:
    return {"config": dataclasses.asdict(cfg), "run": run, "done": done, "curve": curve, "env": env, "wall_s": wall_s,
            "kept": {k: v for k, v in kept.items() if k != "state"}, "kept_state": kept.get("state"),
            "policy": model.policy.state_dict(), "optimizer": model.policy.optimizer.state_dict(),
            "sb3": {k: getattr(model, k) for k in SB3_STATE}, "torch_rng": torch.get_rng_state(),
            "rng": {"numpy": np.random.get_state(), "python": random.getstate()}}


def _load_resume(out: Path, cfg, run: dict) -> dict:
    """The resume checkpoint of ``out``, checked against this run's configuration."""
    path = out / RESUME
    if not path.is_file():
        raise VicdataError(f"{out}: nothing to resume (no {RESUME}: the run finished, or never reached its first "
                           "checkpoint); start it again without --resume")
    state, tensors = resume_file.read(path)
    state.update(tensors)
    mine = {**dataclasses.asdict(cfg), **run}
    theirs = {**state["config"], **state["run"]}
    diff = [k for k in mine if mine[k] != theirs.get(k)]
    if diff:
        k = diff[0]
        raise VicdataError(f"{path}: was started with {k} = {theirs.get(k)!r}, this run has {mine[k]!r}; resume "
                           "with the options it was started with")
    return state


def _restore(model, state: dict) -> None:
    model.set_env(state["env"], force_reset=False)
    model.policy.load_state_dict(state["policy"])
    model.policy.optimizer.load_state_dict(state["optimizer"])
    for k, v in state["sb3"].items():
        setattr(model, k, v)
    torch.set_rng_state(state["torch_rng"])
    np.random.set_state(state["rng"]["numpy"])
    random.setstate(state["rng"]["python"])


def finetune(cfg: FinetuneConfig, out: str | Path, eval_every: int = 0, eval_episodes: int = 4,
             progress: bool = True, resume: bool = False) -> Student:
    """PPO from the BC student ``cfg.policy``; the model directory ``out``.

    After every evaluation (``eval_every`` steps) the run's whole state — weights, optimiser, SB3's
    rollout state, the environments mid-episode, every random generator, the learning curve — is
    kept in ``out/.resume.pkl``; ``resume=True`` continues a killed run from there and ends with
    the weights an uninterrupted run ends with (same thread counts)."""
    if cfg.envs < 1:
        raise VicdataError(f"--envs {cfg.envs}: must be >= 1")
    if cfg.steps < cfg.ppo.rollout_steps:
        raise VicdataError(f"--steps {cfg.steps}: must be at least one rollout ({cfg.ppo.rollout_steps} steps)")
    started = time.perf_counter()
    student = Student.from_pretrained(cfg.policy)
    if student.pipeline.history:
        raise VicdataError(f"--policy {cfg.policy}: a student with a history window ({student.pipeline.spec['name']}) "
                           "cannot be fine-tuned yet (PPO's actor reads the features of one tick plus the applied "
                           "gains); fine-tune a student without one")
    sim = training_sim(student, cfg)
    surfaces = load_surfaces(cfg.surfaces)
    env, model, pipeline = make_trainer(student, cfg, surfaces, sim)
    out = Path(out)
    run = {"eval_every": eval_every, "eval_episodes": eval_episodes}
    saved = _load_resume(out, cfg, run) if resume else None
    anneal = cfg.log_std_final is not None
    eval_surfaces, eval_seeds = evaluation_episodes(load_surfaces(cfg.select_surfaces) if cfg.select_surfaces
                                                    else surfaces, eval_episodes)
    curve = []
    kept = {}
    bar = tqdm(total=cfg.steps, desc="finetune", unit="step", unit_scale=True, disable=not progress,
               initial=saved["done"] if saved else 0)
    shown = progress_callback(bar)

    def checkpoint(label):
        if eval_every:
            # scored as it will be saved and deployed: with the parent's output filter
            s = to_student(model.policy, student, {"output_filter": student.config.get("output_filter", {})}, pipeline)
            curve.append({"timesteps": int(model.num_timesteps), "phase": label,
                          **evaluate(s, eval_surfaces, eval_seeds, sim)})
            holds = (cfg.contact_margin_s is None or not kept or
                     curve[-1]["contact_loss_s"] <= curve[0]["contact_loss_s"] + cfg.contact_margin_s)
            if cfg.keep_best and holds and curve[-1]["return"] > kept.get("return", -np.inf):
                kept.update(curve[-1], state={k: v.detach().clone() for k, v in model.policy.state_dict().items()})
            bar.set_postfix(ret=f"{curve[-1]['return']:.1f}", lost=f"{curve[-1]['contact_loss_s']:.3f}s",
                            best=f"{kept.get('return', float('nan')):.1f}")

    warm = 0 if cfg.from_scratch else min(cfg.critic_warmup_steps, cfg.steps)
    if saved:                                   # a killed run, from its last checkpoint
        env.close()
        env = saved["env"]
        _restore(model, saved)
        curve[:], done = saved["curve"], saved["done"]
        started -= saved.get("wall_s", 0.0)
        kept.update(saved["kept"], **({"state": saved["kept_state"]} if saved["kept_state"] is not None else {}))
        _actor_after_warmup(model.policy, warm, anneal)
    else:
        checkpoint("start")
        if warm:
            _set_actor_trainable(model.policy, False)
            model.learn(warm, progress_bar=False, callback=shown)
        _actor_after_warmup(model.policy, warm, anneal)
        if warm:
            checkpoint("after critic warm-up")
        done = warm
        if eval_every:
            _save_resume(out, _resume_state(model, env, cfg, run, done, curve, kept, time.perf_counter() - started))
    callback = CallbackList([_annealer(cfg, warm, cfg.steps), shown]) if anneal else shown
    chunk = max(eval_every, cfg.ppo.rollout_steps) if eval_every else cfg.steps - warm
    while done < cfg.steps:
        n = min(chunk, cfg.steps - done)
        model.learn(n, reset_num_timesteps=False, progress_bar=False, callback=callback)
        done += n
        checkpoint("fine-tune")
        if eval_every and done < cfg.steps:
            _save_resume(out, _resume_state(model, env, cfg, run, done, curve, kept, time.perf_counter() - started))
    bar.close()
    if kept:
        model.policy.load_state_dict(kept["state"])
    if kept:
        chosen = {k: kept[k] for k in ("timesteps", "phase", "return", "contact_loss_s")}
    else:
        chosen = {"timesteps": int(model.num_timesteps), "phase": "last"}
    config = dict(student.config)
    config.update({"name": Path(out).name, "kept_checkpoint": chosen, "vicdata_version": __version__,
                   "finetune": dataclasses.asdict(cfg), "finetune_sim": sim.to_dict(),
                   "parent": str(cfg.policy), "parent_resolved": str(resolve_model(cfg.policy).resolve()),
                   "budget": {"env_steps": int(model.num_timesteps), "critic_warmup_steps": warm,
                              "parent_teacher_labelled_steps":
                              (student.config.get("metrics") or {}).get("teacher_labelled_steps")},
                   "selection": (f"best mean return of {eval_episodes} fixed episodes on "
                                 f"{cfg.select_surfaces or cfg.surfaces} every {eval_every} steps"
                                 + ("" if cfg.contact_margin_s is None else
                                    f", among checkpoints whose mean contact_loss_s there is at most the "
                                    f"start's + {cfg.contact_margin_s:g} s")
                                 if kept else "the last update")})
    result = to_student(model.policy, student, config, pipeline)
    # a fine-tuning that kept its start is its parent, and is labelled so
    same = same_policy(result, student)
    result.config["same_weights_as_parent"] = bool(same and not cfg.from_scratch)
    result.save_pretrained(out)
    env.close()
    episodes = pd.DataFrame(env.episodes)
    episodes.insert(0, "episode", np.arange(len(episodes)))
    episodes.to_csv(out / "episodes.csv", index=False)
    if curve:
        pd.DataFrame(curve).to_csv(out / "learning_curve.csv", index=False)
    plot_finetune(episodes, curve, out / "learning_curve.png",
                  title=f"PPO {'from scratch' if cfg.from_scratch else 'from BC'} on {cfg.surfaces}")
    (out / RESUME).unlink(missing_ok=True)
    (out / "metrics.json").write_text(json.dumps({"episodes": len(episodes), "env_steps": int(model.num_timesteps),
                                                  "wall_time_s": round(time.perf_counter() - started, 1),
                                                  "evaluations": curve, "kept_checkpoint": config["kept_checkpoint"],
                                                  "mean_terms_last_10": episodes.tail(10)[list(TERMS) + ["reward"]].mean().to_dict()
                                                  if len(episodes) else {}}, indent=1))
    return result
