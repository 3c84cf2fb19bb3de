"""The ``vicdata`` command line. Commands only parse, check and call the library."""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import typer

from vicdata.config import ConfigError
from vicdata.policies.base import PolicyError
from vicdata.surfaces import SurfaceError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="vicdata: learn variable impedance control for aerial sliding from data.")

USER_ERRORS = (SurfaceError, PolicyError, ConfigError, FileExistsError, FileNotFoundError,
               NotADirectoryError, PermissionError, ValueError)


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
    from vicdata.config import SimConfig
    from vicdata.policies import parse_policy
    from vicdata.rollout import run_episode, save_rollout, step_table
    from vicdata.surfaces import load_surfaces

    pol = parse_policy(policy)
    surfs = load_surfaces(surfaces)
    if not 0 <= surface_index < len(surfs):
        raise ValueError(f"--surface-index {surface_index}: {surfaces} has {len(surfs)} surface(s)")
    cfg = SimConfig()
    surfs[surface_index].check_travel(cfg.task.travel)
    steps, terminated = run_episode(pol, surfs, seed, surface_index, cfg)
    table = step_table(steps, cfg)
    surface = surfs[surface_index]
    paths = save_rollout(table, out, f"{pol.name} on {surface.name} (seed {seed})", surface)
    state = "terminated (unstable)" if terminated else "completed"
    typer.echo(f"{pol.name} on {surface.name}: {len(table)} steps, {state}; "
               f"mean |pitch| {table['pitch_deg'].abs().mean():.2f} deg")
    typer.echo(f"wrote {paths['table']}\nwrote {paths['plot']}")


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


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
