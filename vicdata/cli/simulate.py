"""``vicdata rollout`` and ``vicdata surfaces``: one episode, and the surface suites."""
from __future__ import annotations

from pathlib import Path

import typer

from vicdata.cli.options import DURATION, OVERWRITE_HELP, from_config, number, user_errors
from vicdata.config import TaskConfig
from vicdata.rollout import RolloutConfig, rollout as run
from vicdata.surfaces import load_surfaces, suite_names

app = typer.Typer(rich_markup_mode=None)


@app.command("rollout")
@from_config(RolloutConfig, help={"policy": "teacher | teacher:reactive | teacher:KEY=VALUE/... | constant:KL,KA (KL, KA in [0, 1]) | onnx:EXPORT_DIR | c:EXPORT_DIR | "
                                            "MODEL_DIR or a shipped "
                                            "model's name | lerobot:CHECKPOINT_DIR"})
def rollout(config: RolloutConfig,
            out: Path = typer.Option(..., help="output directory (rollout.parquet, rollout.png, rollout.json)"),
            overwrite: bool = typer.Option(False, help=OVERWRITE_HELP)):
    """Run one episode and write DIR/rollout.parquet and DIR/rollout.png."""
    res = run(config, out, overwrite=overwrite)
    state = "terminated (unstable)" if res.terminated else "completed"
    typer.echo(f"{res.policy} on {res.surface.name}: {len(res.table)} steps, {state}; "
               f"mean |pitch| {res.table['pitch_deg'].abs().mean():.2f} deg")
    typer.echo("\n".join(f"wrote {p}" for p in res.paths.values()))


@app.command("surfaces")
@user_errors
def surfaces(spec: str = typer.Argument(None, help="suite name or spec file to check and list"),
             duration: float = number(TaskConfig.duration_s, DURATION, "check the walls against an episode of this "
                                      "length [s] (each must be at least its travel)")):
    """List the named suites, or check a suite/spec file (as rollout, generate and eval do) and list its surfaces."""
    if spec is None:
        for name in suite_names():
            typer.echo(f"{name:14s} {len(load_surfaces(name))} surface(s)")
        return
    walls = load_surfaces(spec)
    travel = TaskConfig(duration_s=duration).travel
    for s in walls:
        s.check_travel(travel)
    for s in walls:
        mus = sorted({p.friction for p in s.patches})
        typer.echo(f"{s.name}: {len(s.patches)} patches, {s.length:.2f} m, frictions {mus}")
