"""``vicdata generate``, ``info``, ``validate``, ``featurize``: datasets."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import typer

from vicdata.cli.options import DURATION, EXECUTOR_HELP, OVERWRITE_HELP, RAY_ADDRESS_HELP, from_config, number, user_errors
from vicdata.data.featurize import featurize as run_featurize
from vicdata.data.home import vicdata_home
from vicdata.data.info import describe
from vicdata.data.load import check_complete, resolve
from vicdata.data.validate import validate as check
from vicdata.features.pipeline import FeaturePipeline
from vicdata.generate import GenerateConfig, generate as run_generate, read_recipe

app = typer.Typer(rich_markup_mode=None)

HOW = ("workers", "batch_size", "executor", "ray_address")
"""Fields that say how a dataset is made, not what it holds: a recipe's run takes them from the options."""


@app.command("generate")
@from_config(GenerateConfig, partial=True, help={
    "teacher": "handcrafted (alias: teacher) | constant:KL,KA | a model directory (RL teacher)",
    "episodes": "number of episodes", "seed": "dataset seed (each episode's seed derives from it)",
    "executor": EXECUTOR_HELP, "ray_address": RAY_ADDRESS_HELP})
def generate(settings: dict,
             duration: float = number(None, DURATION, "episode length [s] (default 15; the same as --sim "
                                                     "'{\"task\": {\"duration_s\": D}}')"),
             recipe: str = typer.Option(None, help="a catalogue recipe (datasets/NAME/recipe.yaml)"),
             out: Path = typer.Option(None, help="output directory (default for a recipe: $VICDATA_HOME/datasets/NAME)"),
             resume: bool = typer.Option(False, help="complete an interrupted run"),
             overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """Write a LeRobot v3.0 dataset of teacher rollouts."""
    if recipe is not None:
        config = dataclasses.replace(read_recipe(recipe), **{k: settings[k] for k in HOW})
        out = out or vicdata_home() / "datasets" / recipe
    else:
        if settings["surfaces"] is None or settings["episodes"] is None or out is None:
            raise typer.BadParameter("give --surfaces, --episodes and --out, or --recipe NAME")
        if settings["teacher"].strip() == "teacher":
            settings["teacher"] = "handcrafted"                  # one name in the provenance
        if duration is not None:
            settings["sim"] = {**settings["sim"], "task": {**settings["sim"].get("task", {}), "duration_s": duration}}
        config = GenerateConfig(**settings)
    try:
        path = run_generate(config, out, resume=resume, overwrite=overwrite)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished episodes are kept; rerun with --resume to complete {out}", err=True)
        raise typer.Exit(130)
    typer.echo(describe(path))


@app.command("info")
@user_errors
def info(path: str = typer.Argument(..., help="dataset directory or catalogue name")):
    """Summary of a dataset: episodes, frames, fps, features, surfaces, size."""
    typer.echo(describe(resolve(path)))


@app.command("validate")
@user_errors
def validate(path: Path = typer.Argument(..., help="a LeRobot v3.0 dataset directory")):
    """Check a LeRobot v3.0 dataset against the format; list each problem with its file."""
    problems = check(path)
    if problems:
        for p in problems:
            typer.echo(p)
        typer.echo(f"{len(problems)} problem(s)", err=True)
        raise typer.Exit(1)
    typer.echo(f"{path}: valid LeRobot v3.0 dataset")


@app.command("featurize")
@user_errors
def featurize(
    path: Path = typer.Argument(..., help="source dataset"),
    pipeline: str = typer.Option(..., help="feature set (paper6, rich) or spec file"),
    out: Path = typer.Option(..., help="output dataset directory"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
    slim: bool = typer.Option(False, help="write only what LeRobot policies train on (state, environment state, "
                                          "action): several times faster to load in lerobot-train"),
    split: str = typer.Option(None, help="keep only these splits' episodes, e.g. train+validation (renumbered)"),
):
    """Recompute observation.state (and observation.environment_state) of a dataset with another feature pipeline."""
    fps = check_complete(path)["fps"]
    typer.echo(describe(run_featurize(path, FeaturePipeline.from_arg(pipeline, fps=fps), out, overwrite, slim=slim,
                                      splits=tuple(split.split("+")) if split else None)))
