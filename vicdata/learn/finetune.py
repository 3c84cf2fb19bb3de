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
hyperparameters (:data:`DIRECT_RL`).
"""
from __future__ import annotations

import copy
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from vicdata.version import __version__
from vicdata.config import SimConfig
from vicdata.control.reward import TERMS
from vicdata.data.home import resolve_model
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline
from vicdata.learn.feature_vec_env import FeatureVecEnv, feature_stats
from vicdata.learn.student import MLP, Student, towers_over
from vicdata.sim.vec_env import WallSlideVecEnv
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
    holds ``rollout_steps`` environment steps, ``rollout_steps / envs`` from each."""
    observe_gains: bool = True
    """Add the applied gains (the controller's gain-filter state) to the actor's inputs, so the
    problem PPO sees is Markov in them; their input weights start at zero (the BC policy is
    unchanged at the start)."""
    critic_warmup_steps: int = 8192
    """PPO steps with the actor frozen (only the critic learns) before fine-tuning the actor."""
    learning_rate: float = 1e-4
    rollout_steps: int = 4096
    batch_size: int = 1024
    """Four minibatches per epoch of a 32-episode rollout (as vectorised PPO does: the minibatch
    grows with the rollout). With 32 episodes this runs 3 410 env steps/s where a 1 536-step
    rollout in minibatches of 256 runs 2 848 (same machine, same run)."""
    n_epochs: int = 5
    gamma: float = 0.99
    gae_lambda: float = 0.95
    clip_range: float = 0.1
    target_kl: float = 0.02
    log_std_init: float = -1.0
    """Initial action noise (on the logits) when starting from BC; 0.0 from scratch."""
    log_std_final: float | None = -2.5
    """If set, the action noise is not learnt but annealed linearly from ``log_std_init`` to this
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


DIRECT_RL = dict(n_epochs=10, learning_rate=3e-4, clip_range=0.2, target_kl=0.05, log_std_final=None)
"""Direct RL's own hyperparameters (``from_scratch``; log_std starts at 0 and is learnt): larger
steps than fine-tuning's, which must not leave the BC start at once."""


def direct_rl(cfg: "FinetuneConfig") -> "FinetuneConfig":
    """``cfg`` as direct RL: from random weights with :data:`DIRECT_RL`'s hyperparameters."""
    return dataclasses.replace(cfg, from_scratch=True, **DIRECT_RL)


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
    from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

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


def make_ppo(student: Student, env, cfg, pipeline: FeaturePipeline | None = None,
             critic_norm: tuple[np.ndarray, np.ndarray] | None = None, log_std_init: float | None = None):
    """SB3 PPO whose actor is ``student``'s MLP (BC weights unless ``cfg.from_scratch``).
    ``critic_norm``: (mean, std) of the critic-only inputs that ``env`` appends (asymmetric
    critic); the actor never sees them."""
    from stable_baselines3 import PPO

    arch = student.config["architecture"]
    if arch["type"] != "mlp":
        raise VicdataError(f"PPO needs an MLP actor, got {arch['type']!r}")
    pipeline = pipeline or student.pipeline
    mean, std = actor_inputs(student, pipeline)
    n_actor = len(mean)
    if critic_norm is not None:
        mean, std = np.r_[mean, critic_norm[0]], np.r_[std, critic_norm[1]]
    n_steps = max(1, cfg.rollout_steps // cfg.envs)
    policy_kwargs = {"net_arch": {"pi": list(arch["hidden"]), "vf": [64, 64]},
                     "activation_fn": torch.nn.LeakyReLU,
                     "features_extractor_class": _normaliser(mean, std, n_actor),
                     "share_features_extractor": critic_norm is None,
                     "log_std_init": log_std_init if log_std_init is not None else
                     (0.0 if cfg.from_scratch else cfg.log_std_init), "ortho_init": True,
                     # one multi-tensor Adam step instead of a Python loop over 20 small tensors: +6 %
                     # env steps/s at 32 episodes
                     "optimizer_kwargs": {"eps": 1e-5, "foreach": True}}
    model = PPO("MlpPolicy", env, learning_rate=cfg.learning_rate, n_steps=n_steps, batch_size=cfg.batch_size,
                n_epochs=cfg.n_epochs, gamma=cfg.gamma, gae_lambda=cfg.gae_lambda, clip_range=cfg.clip_range,
                target_kl=cfg.target_kl, ent_coef=getattr(cfg, "ent_coef", 0.0), policy_kwargs=policy_kwargs,
                seed=cfg.seed, device="cpu", verbose=0)
    if critic_norm is not None:
        model.policy.vf_features_extractor.mask.fill_(1.0)
    if not cfg.from_scratch:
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
    from vicdata.learn.student import mask_weights, tower_masks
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


def _annealer(cfg: FinetuneConfig, start: int, total: int):
    """An SB3 callback setting log_std before each rollout: linear from ``log_std_init`` at
    ``start`` steps to ``log_std_final`` at ``total``."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Anneal(BaseCallback):
        def _on_rollout_start(self) -> None:
            frac = min(max((self.model.num_timesteps - start) / max(total - start, 1), 0.0), 1.0)
            value = cfg.log_std_init + frac * (cfg.log_std_final - cfg.log_std_init)
            with torch.no_grad():
                self.model.policy.log_std.fill_(value)

        def _on_step(self) -> bool:
            return True
    return Anneal()


def progress_callback(bar):
    """An SB3 callback that moves a tqdm bar to the model's environment-step count."""
    from stable_baselines3.common.callbacks import BaseCallback

    class Progress(BaseCallback):
        def _on_step(self) -> bool:
            bar.update(self.model.num_timesteps - bar.n)
            return True
    return Progress()


def evaluate(policy, surfaces, seeds, sim: SimConfig) -> dict:
    """Mean episode return, mean time without contact while sliding (``contact_loss_s``, as the
    evaluation counts it) and instability count of a policy on fixed episodes, batched."""
    from vicdata.evaluation.metrics import episode_metrics
    from vicdata.sim.table import step_table
    from vicdata.sim.batched import run_batch

    res = run_batch(surfaces, seeds, policy, sim)
    returns = [float(r.steps["reward"].sum()) for r in res]
    lost = [episode_metrics(step_table(r.steps, sim), r.steps, r.terminated, sim.task.slide_start_s,
                            sim.task.contact_start_s, sim.task.control_dt, sim.contact.in_contact_gap)["contact_loss_s"]
            for r in res]
    return {"return": float(np.mean(returns)), "contact_loss_s": float(np.mean(lost)),
            "unstable": int(sum(r.terminated for r in res))}


def evaluation_episodes(surfaces: list, n: int) -> tuple[list, list[int]]:
    """Fine-tuning's fixed evaluation episodes: walls evenly spaced over the surface list (so a
    joined set such as flat+step+rock is sampled across its families, not on its first walls)
    and seeds 10 000 + i."""
    return [surfaces[(i * len(surfaces)) // n] for i in range(n)], [10_000 + i for i in range(n)]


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
    return env, make_ppo(student, env, cfg, pipeline, critic_norm), pipeline


RESUME = ".resume.pkl"
"""The resume checkpoint a running fine-tuning keeps in its output directory (removed at the end)."""
SB3_STATE = ("num_timesteps", "_last_obs", "_last_episode_starts", "_last_original_obs", "_n_updates",
             "ep_info_buffer", "ep_success_buffer", "_episode_num", "_current_progress_remaining")
"""What SB3's PPO carries from one ``learn`` call to the next beside its weights and optimiser."""


TORCH_STATE = ("policy", "optimizer", "kept_state", "torch_rng")
"""The parts of a resume checkpoint that are tensors (``torch.save``, read with ``weights_only``)."""


def _save_resume(out: Path, state: dict) -> None:
    """Write the resume checkpoint atomically: a run killed while writing keeps the previous one."""
    from vicdata.learn import resume_file

    out.mkdir(parents=True, exist_ok=True)
    resume_file.write(out / RESUME, {k: v for k, v in state.items() if k not in TORCH_STATE},
                      {k: state[k] for k in TORCH_STATE})


def _resume_state(model, env, cfg, run: dict, done: int, curve, kept, wall_s: float) -> dict:
    import random
    return {"config": dataclasses.asdict(cfg), "run": run, "done": done, "curve": curve, "env": env, "wall_s": wall_s,
            "kept": {k: v for k, v in kept.items() if k != "state"}, "kept_state": kept.get("state"),
            "policy": model.policy.state_dict(), "optimizer": model.policy.optimizer.state_dict(),
            "sb3": {k: getattr(model, k) for k in SB3_STATE}, "torch_rng": torch.get_rng_state(),
            "rng": {"numpy": np.random.get_state(), "python": random.getstate()}}


def _load_resume(out: Path, cfg, run: dict) -> dict:
    """The resume checkpoint of ``out``, checked against this run's configuration."""
    from vicdata.learn import resume_file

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
    import random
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
    if cfg.steps < cfg.rollout_steps:
        raise VicdataError(f"--steps {cfg.steps}: must be at least one rollout ({cfg.rollout_steps} steps)")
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
    from stable_baselines3.common.callbacks import CallbackList
    from tqdm import tqdm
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
    chunk = max(eval_every, cfg.rollout_steps) if eval_every else cfg.steps - warm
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
    import pandas as pd
    env.close()
    episodes = pd.DataFrame(env.episodes)
    episodes.insert(0, "episode", np.arange(len(episodes)))
    episodes.to_csv(out / "episodes.csv", index=False)
    if curve:
        pd.DataFrame(curve).to_csv(out / "learning_curve.csv", index=False)
    from vicdata.plotting import plot_finetune
    plot_finetune(episodes, curve, out / "learning_curve.png",
                  title=f"PPO {'from scratch' if cfg.from_scratch else 'from BC'} on {cfg.surfaces}")
    (out / RESUME).unlink(missing_ok=True)
    (out / "metrics.json").write_text(json.dumps({"episodes": len(episodes), "env_steps": int(model.num_timesteps),
                                                  "wall_time_s": round(time.perf_counter() - started, 1),
                                                  "evaluations": curve, "kept_checkpoint": config["kept_checkpoint"],
                                                  "mean_terms_last_10": episodes.tail(10)[list(TERMS) + ["reward"]].mean().to_dict()
                                                  if len(episodes) else {}}, indent=1))
    return result
