"""``vicdata export-policy`` and ``replay``: a policy for the vehicle, checked open loop."""
from __future__ import annotations

from pathlib import Path

import typer

from vicdata.cli.options import EPISODE_INDEX, OVERWRITE_HELP, episode_list, user_errors
from vicdata.deploy.export import export_policy
from vicdata.deploy.replay import replay as run_replay

app = typer.Typer(rich_markup_mode=None)




@app.command("export-policy")
@user_errors
def export_policy_cmd(
    model: str = typer.Argument(..., help="a student's model directory"),
    format: str = typer.Option("onnx,c", "--format", help="onnx | c | onnx,c"),
    out: Path = typer.Option(..., help="export directory (policy.json + policy.onnx and/or vicdata_policy.{h,c})"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
):
    """The whole onboard step of one control tick as ONNX and/or dependency-free C."""

    doc = export_policy(model, [f.strip() for f in format.split(",") if f.strip()], out, overwrite)
    typer.echo(f"{doc['name']}: {doc['n_inputs']} inputs ({', '.join(i['signal'] for i in doc['inputs'])}), "
               f"{doc['n_state']} state floats, {doc['fps']:g} Hz")
    typer.echo("\n".join(f"wrote {Path(out) / f}" for f in doc["files"] + ["policy.json"]))


@app.command("replay")
@user_errors
def replay(
    policy: str = typer.Argument(..., help="a model directory or an export directory"),
    dataset: str = typer.Option(..., help="recorded dataset (sim or ingested flight; directory or catalogue name)"),
    out: Path = typer.Option(..., help="output directory (replay.csv, replay.md, replay.png)"),
    episodes: str = typer.Option(None, help=f"episode indices, e.g. 0,3 (default: all) (range: {EPISODE_INDEX})"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
):
    """Run a policy open loop over a recorded dataset; its gains against the applied ones."""

    indices = episode_list(episodes)                  # the options first, then the files
    res = run_replay(policy, dataset, out, indices, overwrite)
    typer.echo(res["paths"][1].read_text())
    typer.echo("\n".join(f"wrote {p}" for p in res["paths"]))
