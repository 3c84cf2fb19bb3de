"""The ``vicdata`` command line. Commands only parse, check and call the library."""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import typer

from vicdata.config import ConfigError
from vicdata.errors import VicdataError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="vicdata: learn variable impedance control for aerial sliding from data.")

USER_ERRORS = (VicdataError, FileExistsError, FileNotFoundError, NotADirectoryError, PermissionError)


def user_errors(fn):
    """Report expected errors as one line on stderr and exit 2, without a traceback."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except USER_ERRORS as exc:
            typer.echo(f"error: {exc}", err=True)
            raise typer.Exit(2)
    return wrapper


@app.command()
@user_errors
def rollout(
    policy: str = typer.Option(..., help="teacher | constant:KL,KA (KL, KA in [0, 1])"),
    surfaces: str = typer.Option("eval-3patch", help="suite name or surface spec file"),
    seed: int = typer.Option(0, help="episode seed (randomisation)"),
    surface_index: int = typer.Option(0, help="which surface of the suite or file"),
    out: Path = typer.Option(..., help="output directory (rollout.parquet, rollout.png)"),
):
    """Run one episode and write DIR/rollout.parquet and DIR/rollout.png."""
    from vicdata.rollout import RolloutConfig, rollout as run

    res = run(RolloutConfig(policy=policy, surfaces=surfaces, seed=seed, surface_index=surface_index), out)
    state = "terminated (unstable)" if res.terminated else "completed"
    typer.echo(f"{res.policy} on {res.surface.name}: {len(res.table)} steps, {state}; "
               f"mean |pitch| {res.table['pitch_deg'].abs().mean():.2f} deg")
    typer.echo("\n".join(f"wrote {p}" for p in res.paths.values()))


@app.command("surfaces")
@user_errors
def surfaces_cmd(spec: str = typer.Argument(None, help="suite name or spec file to check and list")):
    """List the named suites, or check a suite/spec file and list its surfaces."""
    from vicdata.surfaces import load_surfaces, suite_names

    if spec is None:
        for name in suite_names():
            surfs = load_surfaces(name)
            typer.echo(f"{name:14s} {len(surfs)} surface(s)")
        return
    for s in load_surfaces(spec):
        mus = sorted({p.friction for p in s.patches})
        typer.echo(f"{s.name}: {len(s.patches)} patches, {s.length:.2f} m, frictions {mus}")


@app.command()
@user_errors
def generate(
    surfaces: str = typer.Option(None, help="suite name or surface spec file"),
    teacher: str = typer.Option("handcrafted", help="handcrafted | constant:KL,KA"),
    episodes: int = typer.Option(None, help="number of episodes"),
    seed: int = typer.Option(0, help="dataset seed (each episode's seed derives from it)"),
    workers: int = typer.Option(1, help="worker processes (the data does not depend on it)"),
    batch_size: int = typer.Option(32, help="episodes stepped together (the data does not depend on it)"),
    pipeline: str = typer.Option("paper6", help="feature set or spec file for observation.state"),
    duration: float = typer.Option(None, help="episode length [s] (default 15)"),
    recipe: str = typer.Option(None, help="a catalogue recipe (datasets/NAME/recipe.yaml)"),
    out: Path = typer.Option(None, help="output directory (default for a recipe: $VICDATA_HOME/datasets/NAME)"),
    resume: bool = typer.Option(False, help="complete an interrupted run"),
    overwrite: bool = typer.Option(False, help="replace what is at --out"),
):
    """Write a LeRobot v3.0 dataset of teacher rollouts."""
    from vicdata.data.generate import GenerateConfig, generate as run
    from vicdata.data.info import describe
    from vicdata.data.load import read_recipe, vicdata_home

    if recipe is not None:
        spec = dict(read_recipe(recipe)["generate"])
        out = out or vicdata_home() / "datasets" / recipe
    else:
        if surfaces is None or episodes is None or out is None:
            raise typer.BadParameter("give --surfaces, --episodes and --out, or --recipe NAME")
        spec = {"surfaces": surfaces, "episodes": episodes, "seed": seed, "teacher": teacher,
                "pipeline": pipeline}
        if duration is not None:
            spec["sim"] = {"task": {"duration_s": duration}}
    spec["workers"], spec["batch_size"] = workers, batch_size
    try:
        config = GenerateConfig(**spec)
    except TypeError as exc:
        raise ConfigError(f"recipe {recipe}: {exc}") from None
    try:
        path = run(config, out, resume=resume, overwrite=overwrite)
    except KeyboardInterrupt:
        typer.echo(f"interrupted: finished episodes are kept; rerun with --resume to complete {out}", err=True)
        raise typer.Exit(130)
    typer.echo(describe(path))


@app.command()
@user_errors
def info(path: str = typer.Argument(..., help="dataset directory or catalogue name")):
    """Summary of a dataset: episodes, frames, fps, features, surfaces, size."""
    from vicdata.data.info import describe
    from vicdata.data.load import resolve

    typer.echo(describe(resolve(path)))


@app.command()
@user_errors
def validate(path: Path = typer.Argument(..., help="a LeRobot v3.0 dataset directory")):
    """Check a LeRobot v3.0 dataset against the format; list each problem with its file."""
    from vicdata.data.validate import validate as check

    problems = check(path)
    if problems:
        for p in problems:
            typer.echo(p)
        typer.echo(f"{len(problems)} problem(s)", err=True)
        raise typer.Exit(1)
    typer.echo(f"{path}: valid LeRobot v3.0 dataset")


@app.command()
@user_errors
def featurize(
    path: Path = typer.Argument(..., help="source dataset"),
    pipeline: str = typer.Option(..., help="feature set (paper6, rich) or spec file"),
    out: Path = typer.Option(..., help="output dataset directory"),
    overwrite: bool = typer.Option(False, help="replace what is at --out"),
):
    """Recompute observation.state of a dataset with another feature pipeline."""
    from vicdata.data.featurize import featurize as run
    from vicdata.data.info import describe
    from vicdata.data.load import check_complete
    from vicdata.features.pipeline import FeaturePipeline

    fps = check_complete(path)["fps"]
    typer.echo(describe(run(path, FeaturePipeline.from_arg(pipeline, fps=fps), out, overwrite)))


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
