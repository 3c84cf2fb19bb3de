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
from collections import deque
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from tqdm import tqdm

from vicdata import outputs
from vicdata.version import __version__
from vicdata.config import SEED, SimConfig, check_ranges
from vicdata.control.reward import TERMS
from vicdata.data.home import resolve_model
from vicdata.errors import VicdataError
from vicdata.learn import resume_file
from vicdata.learn.feature_vec_env import feature_stats
from vicdata.learn.lagrangian import LagrangeCallback, Lagrangian, LagrangianVecEnv
from vicdata.learn.ppo import (PPOConfig, _actor_after_warmup, _set_actor_trainable, critic_pipeline, episode_rows,
                               evaluate, evaluation_episodes, make_env, make_ppo, progress_callback, same_policy,
                               to_student, with_gains)
from vicdata.plotting import plot_finetune
from vicdata.policies.student import Student
from vicdata.sim.episode import StateError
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
    keep_rule: str = "criterion"
    """How keep-best chooses: ``criterion``, the study's criterion on the selection episodes against
    the nine constants flown there (the most families passed, then the largest worst-family slack;
    :class:`vicdata.evaluation.selection.CriterionJudge`, which the command line and the study hand
    in as ``judge_factory``); ``return``, the best return among the checkpoints that hold contact
    (``contact_margin_s``)."""
    contact_margin_s: float | None = 0.02
    """Keep-best only among checkpoints that hold contact: mean ``contact_loss_s`` on the
    selection episodes at most the start's plus this (the start is always eligible); None: by
    return alone. The task has three criteria and the return alone can buy tilt with contact
    (three 3e6-step fine-tunes selected by return raised heldout-rock's contact loss
    by 0.07-0.12 s while their return was tied)."""

    constrained: bool = True
    """Contact as a constraint (PPO-Lagrangian, :mod:`vicdata.learn.lagrangian`): the policy is
    trained on r − λ c, c the time off the wall while sliding (the rest of the slide when an
    episode goes unstable), and λ rises by ``lagrange_lr`` × (mean episode cost − budget) after
    every rollout in which episodes finished, never below 0 or above ``lagrange_cap``; off: the
    reward alone (its contact term prices contact)."""
    cost_budget_s: float | None = None
    """The budget of contact lost per episode [s]; None: the parent's mean ``contact_loss_s`` on the
    selection episodes plus ``cost_budget_share`` of the slide."""
    cost_budget_share: float = 0.01
    """The default budget's allowance above the parent, as a share of the slide (0.01: 0.115 s)."""
    lagrange_lr: float = 500.0
    """λ's step per second of contact lost above the budget (λ is in reward per second lost; the
    reward's own contact term costs 200 per second off the wall)."""
    lagrange_init: float = 0.0
    """λ at the start."""
    lagrange_cap: float = 5000.0
    """The largest λ."""

    ranges: ClassVar[dict[str, str]] = dict(steps="[1, 1e10]", seed=SEED, envs="[1, 4096]",
                                            critic_warmup_steps="[0, 1e10]", duration_s="(0, 3600]",
                                            log_std_final="[-20, 5]", contact_margin_s="[-3600, 3600]",
                                            cost_budget_s="[0, 3600]", cost_budget_share="[0, 1]",
                                            lagrange_lr="[0, 1e9]", lagrange_init="[0, 1e9]",
                                            lagrange_cap="[0, 1e9]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)
        if self.keep_rule not in ("criterion", "return"):
            raise VicdataError(f"--keep-rule {self.keep_rule!r}: expected criterion or return")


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


def make_trainer(student: Student, cfg: FinetuneConfig, surfaces, sim: SimConfig, tensorboard: str | None = None):
    """The vector environment and the PPO model ``cfg`` trains on (the actor's pipeline with the
    applied gains if ``observe_gains``; the privileged critic's inputs and their normalisation if
    ``critic_privileged``; the Lagrangian wrapper if ``constrained``): ``(env, model, actor_pipeline)``;
    ``tensorboard``: a directory for SB3's TensorBoard logs."""
    pipeline = with_gains(student.pipeline) if cfg.observe_gains else student.pipeline
    critic, critic_norm = None, None
    if cfg.critic_privileged:
        critic = critic_pipeline()
        critic_norm = feature_stats(critic, surfaces, sim)
    env = make_env(student, pipeline, surfaces, sim, cfg, critic=critic)
    if cfg.constrained:                  # the budget is set once the parent has been scored
        env = LagrangianVecEnv(env, Lagrangian(budget=0.0, lr=cfg.lagrange_lr, init=cfg.lagrange_init,
                                               cap=cfg.lagrange_cap))
    return env, make_ppo(student, env, cfg.ppo, cfg.seed, cfg.from_scratch, pipeline, critic_norm,
                         tensorboard=tensorboard), pipeline


RESUME = ".resume"
"""The resume checkpoint a running fine-tuning keeps in its output directory (a directory of data,
:mod:`vicdata.learn.resume_file`; removed at the end)."""
LEGACY_RESUME = ".resume.pkl"
"""The resume checkpoint of earlier versions (a pickle): refused, never opened."""
RUN_FILES = [RESUME, f"{RESUME}.tmp", f"{RESUME}.old", LEGACY_RESUME]
"""The checkpoint's files in a run's output (vicdata's: replaced with the run's model)."""
SB3_COUNTERS = {"num_timesteps": 0, "_n_updates": 0, "_episode_num": 0, "_current_progress_remaining": 1.0}
"""SB3's counters a PPO model carries from one ``learn`` call to the next (and their types)."""
RECORD = {"timesteps": 0, "phase": "", "return": 0.0, "contact_loss_s": 0.0, "unstable": 0,
          "lambda": 0.0, "episode_cost_s": 0.0, "episode_return": 0.0, "families_passed": 0, "slack": 0.0,
          "verdict": ""}
"""An evaluation of the learning curve (and of the kept checkpoint) as the checkpoint holds it:
the selection episodes' return, contact and instabilities, and the training side at that moment
(λ, the mean cost and return of the last finished training episodes; NaN before any) and, with
a judge, the families the checkpoint passes, its slack and the verdict (-1, NaN and "" without)."""
CONSTRAINT = {"timesteps": 0, "episodes": 0, "episode_cost": 0.0, "episode_return": 0.0, "lambda": 0.0,
              "budget": 0.0}
"""One update of the multiplier as the checkpoint holds it (:class:`LagrangeCallback.history`)."""


def _save_resume(out: Path, state: dict) -> None:
    """Write the resume checkpoint atomically: a run killed while writing keeps the previous one."""
    out.mkdir(parents=True, exist_ok=True)
    resume_file.write(out / RESUME, state)


def _optimizer_state(optimizer) -> dict:
    sd = optimizer.state_dict()
    return {"param_groups": resume_file.template_of(sd["param_groups"]),
            "state": {str(i): dict(v) for i, v in sd["state"].items()}}


def _resume_state(model, env, cfg, run: dict, done: int, curve, kept, wall_s: float, constraint=()) -> dict:
    """The run's whole state as plain data (:func:`resume_file.write`): nothing in it is an object
    to rebuild, the objects are built again by code and given these numbers."""
    np_rng, py_rng = np.random.get_state(), random.getstate()
    sb3 = {k: type(v)(getattr(model, k)) for k, v in SB3_COUNTERS.items()}
    sb3.update({"_last_obs": model._last_obs, "_last_episode_starts": model._last_episode_starts,
                "_last_original_obs": model._last_original_obs,
                "ep_info_buffer": [dict(e) for e in (model.ep_info_buffer or ())],
                "ep_success_buffer": list(model.ep_success_buffer or ())})
    return {"format": resume_file.FORMAT, "config": dataclasses.asdict(cfg), "run": dict(run), "done": int(done),
            "wall_s": float(wall_s), "curve": [dict(c) for c in curve], "constraint": [dict(c) for c in constraint],
            "kept": {"record": {k: v for k, v in kept.items() if k != "state"}, "state": kept["state"]} if kept else None,
            "policy": model.policy.state_dict(), "optimizer": _optimizer_state(model.policy.optimizer), "sb3": sb3,
            "rng": {"torch": torch.get_rng_state(),
                    "numpy": {"keys": np_rng[1], "pos": int(np_rng[2]), "has_gauss": int(np_rng[3]),
                              "cached_gaussian": float(np_rng[4])},
                    "python": {"version": py_rng[0], "internal": np.array(py_rng[1], dtype=np.int64),
                               "gauss_next": py_rng[2]}},
            "env": env.state_dict()}


def _resume_template(model, env, cfg, run: dict) -> dict:
    """What a checkpoint of this run holds, entry by entry (types, dtypes, shapes): ``env`` reset
    and ``model`` fresh, as this run built them."""
    t = resume_file.template_of(_resume_state(model, env, cfg, run, 0, [], {}, 0.0))
    t["curve"] = resume_file.Records(RECORD)
    t["constraint"] = resume_file.Records(CONSTRAINT)
    if isinstance(env, LagrangianVecEnv):
        t["env"]["finished"], t["env"]["finished_returns"] = resume_file.Scalars(), resume_file.Scalars()
    t["kept"] = resume_file.Maybe({"record": RECORD, "state": t["policy"]})
    step = torch.zeros((), dtype=torch.float64 if torch.get_default_dtype() == torch.float64 else torch.float32)
    moments, i = {}, 0
    for group in model.policy.optimizer.param_groups:
        for param in group["params"]:
            moments[str(i)] = {"step": step, "exp_avg": torch.zeros_like(param), "exp_avg_sq": torch.zeros_like(param),
                               **({"max_exp_avg_sq": torch.zeros_like(param)} if group.get("amsgrad") else {})}
            i += 1
    t["optimizer"]["state"] = resume_file.SomeOf(moments)
    n, obs = env.num_envs, env.observation_space
    t["sb3"].update({"_last_obs": np.zeros((n, *obs.shape), dtype=obs.dtype),
                     "_last_episode_starts": np.zeros(n, dtype=bool), "_last_original_obs": None,
                     "ep_info_buffer": resume_file.Records(), "ep_success_buffer": resume_file.Scalars()})
    t["rng"]["python"]["gauss_next"] = resume_file.Maybe(0.0)
    return t


def _load_resume(out: Path, cfg, run: dict, model, env) -> dict:
    """The resume checkpoint of ``out``, checked against this run's configuration and, entry by
    entry, against what this run's ``model`` and ``env`` hold; ``env`` is given its episodes."""
    found = resume_file.find(out / RESUME)
    if found is None:
        if (out / LEGACY_RESUME).exists():
            raise VicdataError(f"{out / LEGACY_RESUME}: a resume checkpoint of an earlier vicdata (a pickle), which "
                               "is not read (nothing in it was run); start again without --resume")
        raise VicdataError(f"{out}: nothing to resume (no {RESUME}: the run finished, or never reached its first "
                           "checkpoint); start it again without --resume")
    state = resume_file.read(found)
    path = found / resume_file.STATE
    if state.get("format") != resume_file.FORMAT:
        raise VicdataError(f"{path}: format {state.get('format')!r}, expected {resume_file.FORMAT!r} (not a "
                           "resume checkpoint of this vicdata); start again without --resume")
    mine = resume_file.template_of({**dataclasses.asdict(cfg), **run})
    theirs = {**(state.get("config") if isinstance(state.get("config"), dict) else {}),
              **(state.get("run") if isinstance(state.get("run"), dict) else {})}
    diff = [k for k in mine if mine[k] != theirs.get(k)]
    if diff:
        k = diff[0]
        raise VicdataError(f"{path}: was started with {k} = {theirs.get(k)!r}, this run has {mine[k]!r}; resume "
                           "with the options it was started with")
    env.reset()
    state = resume_file.conform(state, _resume_template(model, env, cfg, run), found)
    if not 0 <= state["done"] <= cfg.steps:
        raise resume_file.refuse(found, state, "done", f"{state['done']} outside [0, {cfg.steps}] (--steps)")
    internal, legacy = state["rng"]["python"]["internal"], state["rng"]["numpy"]
    if internal.min() < 0 or internal[:-1].max() >= 2**32 or internal[-1] > 624:
        raise resume_file.refuse(found, state, "rng.python.internal", "not a state of Python's random generator")
    for key, top in (("pos", 624), ("has_gauss", 1)):            # numpy does not check them
        if not 0 <= legacy[key] <= top:
            raise resume_file.refuse(found, state, f"rng.numpy.{key}", f"{legacy[key]} outside [0, {top}]")
    try:
        torch.Generator().set_state(state["rng"]["torch"])
    except RuntimeError as exc:
        raise resume_file.refuse(found, state, "rng.torch", f"not a state of torch's generator ({exc})") from None
    try:
        env.load_state_dict(state["env"])    # the episodes under way, built again by code
    except StateError as exc:
        raise resume_file.refuse(found, state, f"env.{exc.field}", exc.problem) from None
    return state


def _restore(model, state: dict) -> None:
    """Give the freshly built ``model`` (and the random generators) the checked checkpoint ``state``."""
    model.policy.load_state_dict(state["policy"])
    fresh = model.policy.optimizer.state_dict()["param_groups"]
    groups = [{k: (tuple(v) if isinstance(mine[k], tuple) else v) for k, v in saved.items() if k != "params"}
              | {"params": mine["params"]} for saved, mine in zip(state["optimizer"]["param_groups"], fresh)]
    model.policy.optimizer.load_state_dict({"state": {int(i): v for i, v in state["optimizer"]["state"].items()},
                                            "param_groups": groups})
    sb3 = state["sb3"]
    for k in SB3_COUNTERS:
        setattr(model, k, sb3[k])
    model._last_obs, model._last_episode_starts = sb3["_last_obs"], sb3["_last_episode_starts"]
    model._last_original_obs = sb3["_last_original_obs"]
    model.ep_info_buffer = deque(sb3["ep_info_buffer"], maxlen=model._stats_window_size)
    model.ep_success_buffer = deque(sb3["ep_success_buffer"], maxlen=model._stats_window_size)
    rng = state["rng"]
    torch.set_rng_state(rng["torch"])
    np.random.set_state(("MT19937", rng["numpy"]["keys"], rng["numpy"]["pos"], rng["numpy"]["has_gauss"],
                         rng["numpy"]["cached_gaussian"]))
    random.setstate((rng["python"]["version"], tuple(int(x) for x in rng["python"]["internal"]),
                     rng["python"]["gauss_next"]))


def cost_budget(cfg: FinetuneConfig, sim: SimConfig, parent_contact_loss_s: float) -> float:
    """The constraint's budget per episode [s]: ``cfg.cost_budget_s``, or the parent's contact loss
    on the selection episodes plus ``cost_budget_share`` of the slide."""
    if cfg.cost_budget_s is not None:
        return float(cfg.cost_budget_s)
    return float(parent_contact_loss_s) + cfg.cost_budget_share * max(sim.task.duration_s - sim.task.slide_start_s, 0.0)


def selection_episodes(spec: str, n: int) -> tuple[list, list[str], list[int]]:
    """Fine-tuning's fixed selection episodes on the surface list ``spec`` (suites joined with +):
    the walls, the suite (surface family) each comes from, and the seeds."""
    surfaces, families = [], []
    for part in spec.split("+"):
        found = load_surfaces(part)
        surfaces += found
        families += [Path(part).stem if Path(part).suffix in (".yaml", ".yml") else part] * len(found)
    picks, seeds = evaluation_episodes(list(range(len(surfaces))), n)
    return [surfaces[i] for i in picks], [families[i] for i in picks], seeds


def finetune(cfg: FinetuneConfig, out: str | Path, eval_every: int = 0, eval_episodes: int = 4,
             progress: bool = True, resume: bool = False, overwrite: bool = False,
             tensorboard: str | Path | None = None, judge_factory=None) -> Student:
    """PPO from the BC student ``cfg.policy``; the model directory ``out`` (a model vicdata wrote
    there before is replaced only with ``overwrite``: what it wrote is removed when the run starts).

    After every evaluation (``eval_every`` steps) the run's whole state — weights, optimiser, SB3's
    rollout state, the environments mid-episode, every random generator, the learning curve — is
    kept in ``out/.resume/`` as data only (JSON, ``.npz`` and safetensors: :mod:`vicdata.learn.resume_file`);
    ``resume=True`` builds the run anew from its options, gives it those numbers and continues a
    killed run from there, ending with the weights an uninterrupted run ends with (same thread
    counts). ``tensorboard``: SB3's TensorBoard logs there, with λ and the episode cost under
    ``constraint/``.

    ``judge_factory(surfaces, families, seeds, sim)``, when given, builds the judge of checkpoints
    for the selection episodes (:class:`vicdata.evaluation.selection.CriterionJudge`: the study's
    criterion); the judge maps a checkpoint's episode rows to ``{"passed", "slack", "verdict"}``,
    and keep-best keeps the checkpoint that passes the most families, then has the largest slack.
    Without one, keep-best keeps the best return among the checkpoints that hold contact
    (``contact_margin_s``)."""
    if cfg.envs < 1:
        raise VicdataError(f"--envs {cfg.envs}: must be >= 1")
    if cfg.steps < cfg.ppo.rollout_steps:
        raise VicdataError(f"--steps {cfg.steps}: must be at least one rollout ({cfg.ppo.rollout_steps} steps)")
    # the output: a resumed run carries on in its own; a new one replaces a model only with overwrite
    replaces = outputs.claim(out, "model", overwrite and not resume, continues=resume,
                             inputs=[cfg.policy, *cfg.surfaces.split("+"), *cfg.select_surfaces.split("+")])
    started = time.perf_counter()
    student = Student.from_pretrained(cfg.policy)
    if student.pipeline.history:
        raise VicdataError(f"--policy {cfg.policy}: a student with a history window ({student.pipeline.spec['name']}) "
                           "cannot be fine-tuned yet (PPO's actor reads the features of one tick plus the applied "
                           "gains); fine-tune a student without one")
    sim = training_sim(student, cfg)
    surfaces = load_surfaces(cfg.surfaces)
    env, model, pipeline = make_trainer(student, cfg, surfaces, sim, None if tensorboard is None else str(tensorboard))
    lagrange = LagrangeCallback(env) if cfg.constrained else None
    out = Path(out)
    run = {"eval_every": eval_every, "eval_episodes": eval_episodes}
    saved = _load_resume(out, cfg, run, model, env) if resume else None
    if replaces and not resume:
        outputs.clear(out, "model")
    out.mkdir(parents=True, exist_ok=True)
    outputs.mark(out, "model", files=RUN_FILES)       # this run's own from now on (--resume, --overwrite)
    anneal = cfg.log_std_final is not None
    eval_surfaces, eval_families, eval_seeds = selection_episodes(cfg.select_surfaces or cfg.surfaces, eval_episodes)
    if cfg.keep_rule == "criterion" and cfg.keep_best and eval_every and judge_factory is None:
        raise VicdataError("keep_rule 'criterion' needs judge_factory=vicdata.evaluation.selection.CriterionJudge."
                           "factory() (the command line and the study hand it in), or keep_rule='return'")
    judge = judge_factory(eval_surfaces, eval_families, eval_seeds, sim) \
        if cfg.keep_rule == "criterion" and judge_factory and eval_every else None
    curve = []
    kept = {}
    bar = tqdm(total=cfg.steps, desc="finetune", unit="step", unit_scale=True, disable=not progress,
               initial=saved["done"] if saved else 0)
    shown = progress_callback(bar)

    def training_side() -> dict:
        """λ and the mean cost and return of the last finished training episodes (NaN before any)."""
        eps = env.episodes[-cfg.envs:]
        return {"lambda": float(env.lagrangian.value) if cfg.constrained else 0.0,
                "episode_cost_s": float(np.mean([e["cost"] for e in eps])) if eps else float("nan"),
                "episode_return": float(np.mean([e["reward"] for e in eps])) if eps else float("nan")}

    def checkpoint(label):
        if eval_every:
            # scored as it will be saved and deployed: with the parent's output filter
            s = to_student(model.policy, student, {"output_filter": student.config.get("output_filter", {})}, pipeline)
            if judge is None:
                scores = evaluate(s, eval_surfaces, eval_seeds, sim)
                verdict = {}
            else:
                rows = episode_rows(s, "checkpoint", eval_surfaces, eval_families, eval_seeds, sim)
                scores = {"return": float(np.mean([r["reward"] for r in rows])),
                          "contact_loss_s": float(np.mean([r["contact_loss_s"] for r in rows])),
                          "unstable": int(sum(bool(r["unstable"]) for r in rows))}
                verdict = judge(rows)
            curve.append({"timesteps": int(model.num_timesteps), "phase": label, **scores, **training_side(),
                          "families_passed": int(verdict.get("passed", -1)),
                          "slack": float(verdict.get("slack", float("nan"))), "verdict": verdict.get("verdict", "")})
            if judge is not None:
                better = not kept or (curve[-1]["families_passed"], curve[-1]["slack"]) > \
                    (kept["families_passed"], kept["slack"])
            else:
                holds = (cfg.contact_margin_s is None or not kept or
                         curve[-1]["contact_loss_s"] <= curve[0]["contact_loss_s"] + cfg.contact_margin_s)
                better = holds and curve[-1]["return"] > kept.get("return", -np.inf)
            if cfg.keep_best and better:
                kept.update(curve[-1], state={k: v.detach().clone() for k, v in model.policy.state_dict().items()})
            bar.set_postfix(ret=f"{curve[-1]['return']:.1f}", lost=f"{curve[-1]['contact_loss_s']:.3f}s",
                            best=f"{kept.get('return', float('nan')):.1f}")

    warm = 0 if cfg.from_scratch else min(cfg.critic_warmup_steps, cfg.steps)
    extra = [lagrange] if lagrange else []
    if saved:                                   # a killed run, from its last checkpoint
        _restore(model, saved)
        curve[:], done = saved["curve"], saved["done"]
        if lagrange:
            lagrange.history[:] = saved["constraint"]
        started -= saved["wall_s"]
        if saved["kept"] is not None:
            kept.update(saved["kept"]["record"], state=saved["kept"]["state"])
        _actor_after_warmup(model.policy, warm, anneal)
    else:
        checkpoint("start")
        if cfg.constrained:
            env.lagrangian.budget = cost_budget(cfg, sim, curve[0]["contact_loss_s"] if curve else
                                                evaluate(student, eval_surfaces, eval_seeds, sim)["contact_loss_s"])
        if warm:
            _set_actor_trainable(model.policy, False)
            model.learn(warm, progress_bar=False, callback=CallbackList([shown, *extra]))
        _actor_after_warmup(model.policy, warm, anneal)
        if warm:
            checkpoint("after critic warm-up")
        done = warm
        if eval_every and warm:                 # (without a warm-up nothing has run yet: nothing to keep)
            _save_resume(out, _resume_state(model, env, cfg, run, done, curve, kept, time.perf_counter() - started,
                                            lagrange.history if lagrange else ()))
    callback = CallbackList([*([_annealer(cfg, warm, cfg.steps)] if anneal else []), shown, *extra])
    chunk = max(eval_every, cfg.ppo.rollout_steps) if eval_every else cfg.steps - warm
    while done < cfg.steps:
        n = min(chunk, cfg.steps - done)
        model.learn(n, reset_num_timesteps=False, progress_bar=False, callback=callback)
        done += n
        checkpoint("fine-tune")
        if eval_every and done < cfg.steps:
            _save_resume(out, _resume_state(model, env, cfg, run, done, curve, kept, time.perf_counter() - started,
                                            lagrange.history if lagrange else ()))
    bar.close()
    if kept:
        model.policy.load_state_dict(kept["state"])
    if kept:
        chosen = {k: kept[k] for k in ("timesteps", "phase", "return", "contact_loss_s", "families_passed", "slack",
                                       "verdict")}
    else:
        chosen = {"timesteps": int(model.num_timesteps), "phase": "last"}
    config = dict(student.config)
    config.update({"name": Path(out).name, "kept_checkpoint": chosen, "vicdata_version": __version__,
                   "finetune": dataclasses.asdict(cfg), "finetune_sim": sim.to_dict(),
                   "parent": str(cfg.policy), "parent_resolved": str(resolve_model(cfg.policy).resolve()),
                   "budget": {"env_steps": int(model.num_timesteps), "critic_warmup_steps": warm,
                              "parent_teacher_labelled_steps":
                              (student.config.get("metrics") or {}).get("teacher_labelled_steps")},
                   "constraint": ({"cost": "contact_loss_s while sliding (the rest of the slide when unstable)",
                                   "budget_s": env.lagrangian.budget, "lambda_final": env.lagrangian.value,
                                   "updates": len(lagrange.history)} if cfg.constrained else None),
                   "selection": (f"the study's criterion on {eval_episodes} fixed episodes of "
                                 f"{cfg.select_surfaces or cfg.surfaces} every {eval_every} steps: the most families "
                                 "passed, then the largest worst-family slack" if judge is not None and kept else
                                 f"best mean return of {eval_episodes} fixed episodes on "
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
    if lagrange:
        pd.DataFrame(lagrange.history, columns=list(CONSTRAINT)).to_csv(out / "constraint.csv", index=False)
    plot_finetune(episodes, curve, out / "learning_curve.png",
                  title=f"PPO {'from scratch' if cfg.from_scratch else 'from BC'} on {cfg.surfaces}")
    resume_file.remove(out / RESUME)
    (out / LEGACY_RESUME).unlink(missing_ok=True)
    (out / "metrics.json").write_text(json.dumps({"episodes": len(episodes), "env_steps": int(model.num_timesteps),
                                                  "wall_time_s": round(time.perf_counter() - started, 1),
                                                  "evaluations": curve, "kept_checkpoint": config["kept_checkpoint"],
                                                  "mean_terms_last_10": episodes.tail(10)[list(TERMS) + ["reward"]].mean().to_dict()
                                                  if len(episodes) else {}}, indent=1))
    outputs.mark(out, "model", files=RUN_FILES + ["config.json", "model.safetensors", "episodes.csv",
                                                  "learning_curve.csv", "learning_curve.png", "metrics.json",
                                                  "constraint.csv"])
    return result
