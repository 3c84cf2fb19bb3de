"""The ``vicdata`` command line. Commands only parse, check and call the library."""
from __future__ import annotations

import functools
import sys
from pathlib import Path

import typer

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


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
