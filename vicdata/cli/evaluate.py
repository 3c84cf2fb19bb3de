"""``vicdata eval`` and ``vicdata study``: controllers on held-out surfaces, and the whole study."""
from __future__ import annotations

from pathlib import Path

import typer

from vicdata.cli.options import DURATION, EXECUTOR_HELP, OVERWRITE_HELP, RAY_ADDRESS_HELP, from_config, number
from vicdata.config import SimConfig
from vicdata.evaluation.run import EvalConfig, evaluate
from vicdata.study import StudyConfig, run_study

app = typer.Typer(rich_markup_mode=None)


def _study(config: StudyConfig, out: Path) -> None:
    doc = run_study(config, out)
    typer.echo(f"study written: {doc} (figures in {doc.parent / 'study'})")


@app.command("study")
@from_config(StudyConfig, rename={"lerobot_policies": "--lerobot"}, help={
    "workers": "worker processes, one core each, or CPUs of a local Ray instance",
    "executor": EXECUTOR_HELP, "ray_address": RAY_ADDRESS_HELP, "seed": "seed of the evaluation episodes",
    "eval_every": "fine-tuning: evaluate on the selection episodes every N steps",
    "ppo_surfaces": "fine-tuning surfaces", "all_dataset": "the catalogue dataset of every family (BC)",
    "noisy_dataset": "the catalogue dataset with sensor noise (BC)",
    "family_datasets": "the catalogue dataset of each family (BC per family)",
    "bc_epochs": "BC maximum epochs", "bc_batch_size": "BC minibatch size", "bc_patience": "BC early-stopping patience",
    "bc_loss": "BC loss (BCConfig.loss)", "bc_expectile": "BC tau for k_l,k_a (BCConfig.expectile)",
    "dagger_episodes": "student rollouts per DAgger round", "lerobot_steps": "lerobot-train updates per policy of (g)",
    "lerobot_batch_size": "lerobot-train batch size"})
def study(config: StudyConfig,
          out: Path = typer.Option(..., help="output directory (STUDY.md, study/ figures, work/ cache)")):
    """The whole study: datasets, students, fine-tuning, held-out evaluations, STUDY.md + figures."""
    _study(config, out)


@app.command("eval")
@from_config(EvalConfig, partial=True, repeat=("policies", "surfaces"), help={
    "policies": "model dir or shipped model's name | teacher | teacher:reactive | teacher:KEY=VALUE/... | constant:KL,KA | lerobot:CHECKPOINT_DIR | "
                "onnx:EXPORT_DIR | c:EXPORT_DIR (an export flown in the loop) | grid",
    "surfaces": "suite name or surface spec file",
    "episodes": "episodes per controller and surface set",
    "seed": "seed of the episodes (the same for every controller)",
    "workers": "worker processes, one core each, or CPUs of a local Ray instance (the numbers do not depend on it)",
    "sim": "simulator overrides, e.g. '{\"randomisation\": {\"friction_rel\": 0.2}}'",
    "ray_address": RAY_ADDRESS_HELP, "history_episode": "episode drawn in histories.png"})
def eval_(settings: dict,
          duration: float = number(None, DURATION, "episode length [s] (default 15; the same as --sim "
                                                  "'{\"task\": {\"duration_s\": D}}')"),
          study: bool = typer.Option(False, "--study", help="the same as `vicdata study` with this --seed, --workers, "
                                                           "--executor, --ray-address (eval/STUDY.md)"),
          shipped: Path = typer.Option(None, help="--study: evaluate this fine-tuned student instead of training one"),
          out: Path = typer.Option(..., help="output directory"),
          overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """Evaluate controllers on surfaces: metrics.csv, summary.md, scatter.png, histories.png, rollouts/."""
    if study:                                   # an alias of `vicdata study`
        if settings["policies"] or settings["surfaces"]:
            raise typer.BadParameter("--study trains and chooses its own controllers and surfaces")
        _study(StudyConfig(seed=settings["seed"], workers=max(settings["workers"], 1), executor=settings["executor"],
                           ray_address=settings["ray_address"], shipped=str(shipped or "")), out)
        return
    if not settings["policies"] or not settings["surfaces"]:
        raise typer.BadParameter("give --policies and --surfaces (or --study)")
    SimConfig.from_dict(settings["sim"], "--sim", "")          # names a wrong section, field or type
    if duration is not None:
        settings["sim"] = {**settings["sim"], "task": {**settings["sim"].get("task", {}), "duration_s": duration}}
    config = EvalConfig(**settings)
    table = evaluate(config, out, overwrite=overwrite)
    typer.echo((out / "summary.md").read_text())
    typer.echo(f"{len(table)} episode rows; wrote {out}/metrics.csv, summary.md, scatter.png, histories.png"
               + (", rollouts/" if config.rollouts else ""))
