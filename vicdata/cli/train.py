"""``vicdata train-bc``, ``finetune``, ``train-teacher``: the students and the RL teacher."""
from __future__ import annotations

import json
from pathlib import Path

import typer

from vicdata.config import COUNT
from vicdata.cli.options import EXECUTOR_HELP, OVERWRITE_HELP, RAY_ADDRESS_HELP, from_config, number
from vicdata.learn.bc import BCConfig, train_bc as run_bc
from vicdata.evaluation.selection import CriterionJudge
from vicdata.learn.finetune import FinetuneConfig, direct_rl, finetune as run_finetune
from vicdata.learn.rl_teacher import TeacherConfig, train_teacher as run_teacher

app = typer.Typer(rich_markup_mode=None)

BC_HELP = {
    "dataset": "dataset name or directory (with teacher actions)",
    "features": "feature set or pipeline spec file",
    "hidden": "--model mlp: hidden layer widths",
    "epochs": "maximum epochs (early stopping on validation loss)",
    "lr": "Adam learning rate",
    "expectile": "--loss expectile: tau for k_l,k_a (0.5: MSE; > 0.5 leans up)",
    "batch_size": "minibatch size",
    "seed": "seed (same seed => identical weights)",
    "dagger_episodes": "student rollouts per DAgger round",
    "executor": "DAgger rollouts: " + EXECUTOR_HELP,
    "ray_address": RAY_ADDRESS_HELP,
}


def _fmt(v):
    return "undefined (constant target)" if v is None else f"{v:.3f}"


@app.command("train-bc")
@from_config(BCConfig, help=BC_HELP)
def train_bc(config: BCConfig, out: Path = typer.Option(..., help="model directory to write"),
             overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """Behaviour cloning of the teacher: the study's MLP student, or a ridge baseline."""
    student = run_bc(config, out, overwrite=overwrite)
    m = student.config["metrics"]
    typer.echo(f"{config.model} student: validation R2 k_l {_fmt(m['val_r2']['k_l'])}, k_a {_fmt(m['val_r2']['k_a'])} "
               f"(sliding: {_fmt(m['val_sliding_r2'].get('k_l'))}, {_fmt(m['val_sliding_r2'].get('k_a'))}); "
               f"val loss {m['val_loss']:.5f} on {m['val_frames']} frames")
    for r in m["dagger"]:
        typer.echo(f"  DAgger round {r['round']}: student-teacher action gap on its own states "
                   f"{r['action_gap']:.4f}, {r['frames']} frames added ({r['aggregated']} in total)")
    typer.echo(f"wrote {out}/config.json, model.safetensors, metrics.json, learning_curve.png")


TENSORBOARD_HELP = ("write SB3's TensorBoard logs to this directory (losses, returns; fine-tuning adds "
                    "constraint/lambda and constraint/episode_cost): tensorboard --logdir DIR")
FINETUNE_HELP = {
    "policy": "the BC student: a model directory or a shipped model's name",
    "surfaces": "suite name or surface spec file",
    "steps": "environment steps (critic warm-up included)",
    "seed": "seed",
    "from_scratch": "same network and budget from random weights with direct RL's own hyperparameters "
                    "(vicdata.learn.finetune.DIRECT_RL)",
    "duration_s": "episode length [s]",
    "constrained": "contact as a constraint (PPO-Lagrangian): reward - lambda * (time off the wall while sliding), "
                   "lambda by dual ascent after each rollout",
    "cost_budget_s": "contact lost allowed per episode [s] (default: the parent's on the selection episodes + "
                     "--cost-budget-share of the slide)",
    "lagrange_lr": "lambda's step per second of contact lost above the budget",
    "keep_rule": "keep-best by the study's criterion on --select-surfaces against the nine constants (criterion) "
                 "or by return among the checkpoints that hold contact (return)",
}


@app.command("finetune")
@from_config(FinetuneConfig, rename={"critic_warmup_steps": "--warmup", "contact_margin_s": "--contact-margin"},
             help=FINETUNE_HELP)
def finetune(config: FinetuneConfig,
             out: Path = typer.Option(..., help="model directory to write"),
             eval_every: int = number(6_000, "[0, 1e10]", "evaluate on fixed episodes every N steps (0: never)"),
             eval_episodes: int = number(4, COUNT, "fixed episodes per evaluation, spread over the surfaces"),
             resume: bool = typer.Option(False, help="continue a killed run in --out from its last evaluation (same "
                                                     "options); it ends with the weights of an uninterrupted run"),
             tensorboard: Path = typer.Option(None, help=TENSORBOARD_HELP),
             overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """PPO fine-tuning in simulation, initialised from the BC student; contact is a constraint
    (PPO-Lagrangian) unless --no-constrained."""
    res = run_finetune(direct_rl(config) if config.from_scratch else config, out, eval_every=eval_every,
                       eval_episodes=eval_episodes, resume=resume, overwrite=overwrite, tensorboard=tensorboard,
                       judge_factory=CriterionJudge.factory())
    metrics = json.loads((out / "metrics.json").read_text())
    for e in metrics["evaluations"]:
        typer.echo(f"  {e['timesteps']:>7d} steps ({e['phase']}): evaluation return {e['return']:.2f}, "
                   f"contact lost {e['contact_loss_s']:.3f} s, lambda {e.get('lambda', 0.0):.1f}")
    k = metrics["kept_checkpoint"]
    typer.echo(f"kept the checkpoint at {k['timesteps']} steps ({k['phase']}); {metrics['env_steps']:,} env steps "
               f"in {metrics['wall_time_s'] / 60:.1f} min (a resumed run counts the time before it was killed)")
    if k.get("families_passed", -1) >= 0:
        typer.echo(f"  by the study's criterion on the selection episodes: {k['families_passed']} families passed; "
                   f"{k['verdict']}")
    typer.echo(f"wrote {out} ({res.name}): config.json, model.safetensors, episodes.csv, learning_curve.png"
               + (", constraint.csv" if config.constrained else ""))


TEACHER_HELP = {
    "surfaces": "suites joined with + (every update holds each)",
    "steps": "environment steps",
    "envs": "episodes stepped together (vector environment, 2 threads)",
    "seed": "seed",
    "stages": "curriculum: surface lists trained in turn, e.g. the study's 'train-flat;train-flat+train-step' "
              "(equal shares of --steps)",
    "hidden": "hidden layer widths",
    "output_filter_hz": "low-pass on the commanded gains [Hz]",
    "duration_s": "episode length [s]",
    "reward": "overrides of the reward weights (RewardConfig)",
    "norm_episodes": "episodes that estimate the input normalisation",
    "from_scratch": "the actor starts from random weights",
}


@app.command("train-teacher")
@from_config(TeacherConfig, rename={"stages": "--curriculum"}, separators={"stages": ";"}, help=TEACHER_HELP)
def train_teacher(config: TeacherConfig,
                  out: Path = typer.Option(..., help="model directory to write"),
                  eval_every: int = number(0, "[0, 1e10]", "evaluate on fixed training episodes every N steps "
                                           "(0: never)"),
                  tensorboard: Path = typer.Option(None, help=TENSORBOARD_HELP),
                  overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """PPO on the privileged observation: the study's RL teacher (a model directory, not deployable)."""
    res = run_teacher(config, out, eval_every=eval_every, overwrite=overwrite, tensorboard=tensorboard)
    metrics = json.loads((out / "metrics.json").read_text())
    for e in metrics["evaluations"]:
        typer.echo(f"  {e['timesteps']:>8d} steps: evaluation return {e['return']:.2f}")
    typer.echo(f"wrote {out} ({res.name}, {metrics['env_steps']} env steps, {metrics['episodes']} episodes): "
               "config.json, model.safetensors, episodes.csv, learning_curve.png")
