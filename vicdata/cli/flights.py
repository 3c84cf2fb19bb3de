"""``vicdata ingest``, ``inspect``, ``export-mcap``, ``synth-flights``, ``compare``: flight logs."""
from __future__ import annotations

from pathlib import Path

import typer

from vicdata.cli.options import DURATION, EPISODE_INDEX, OVERWRITE_HELP, episode_list, number, user_errors
from vicdata.config import SEED
from vicdata.errors import VicdataError
from vicdata.data.info import describe
from vicdata.flight.ingest import ingest as run_ingest
from vicdata.flight.inspect_log import format_report, inspect_log, plot_log, scan, suggested_yaml
from vicdata.flight.recording import recordings
from vicdata.data.load import resolve
from vicdata.flight.export import FORMATS, parse_frames, export_mcap as run_export_mcap
from vicdata.flight.synth import synth_flights as run_synth_flights
from vicdata.flight.compare import compare as run_compare

app = typer.Typer(rich_markup_mode=None)


@app.command("ingest")
@user_errors
def ingest(
    logs: list[Path] = typer.Argument(..., help="flight recordings: MCAP files, rosbag2 directories (metadata.yaml "
                                                "and its .mcap files), or the split files NAME_N.mcap of one recording"),
    mapping: Path = typer.Option(None, help="topic mapping YAML (default: the default topic layout)"),
    pipeline: str = typer.Option("paper6", help="feature set or spec file for observation.state"),
    out: Path = typer.Option(..., help="output dataset directory"),
    salvage: bool = typer.Option(False, help="ingest the messages before damage in a truncated log"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
    force: bool = typer.Option(False, help="write logs that fail the plausibility checks (recorded in the provenance)"),
):
    """Convert flight recordings into a LeRobot v3.0 dataset with the sim dataset's field names."""

    prov = run_ingest(logs, out, mapping, pipeline, salvage, overwrite, force)
    for log in prov["logs"]:
        notes = [f"{r}: {n} non-finite sample(s) dropped, frames flagged" for r, n in log.get("nonfinite", {}).items()]
        if "salvaged" in log:
            notes.append(f"salvaged {log['salvaged']['messages']} messages ({log['salvaged']['where']})")
        if "warning" in log:
            notes.append(log["warning"])
        for n in notes:
            typer.echo(f"warning: {log['file']}: {n}", err=True)
    typer.echo(describe(out))


@app.command("inspect")
@user_errors
def inspect(
    paths: list[Path] = typer.Argument(..., help="a recording: an MCAP file, a rosbag2 directory, or the split "
                                                 "files NAME_N.mcap of one recording"),
    plot: Path = typer.Option(None, help="write a PNG of the raw F/T, attitude and position over time"),
    suggest: Path = typer.Option(None, help="write the suggested mapping YAML here (it is printed too)"),
):
    """Topics, types, counts, rates, clock offsets, frame ids and gaps of a recording; a suggested mapping."""

    found = recordings(paths)
    if len(found) != 1:
        raise VicdataError(f"{', '.join(map(str, paths))}: {len(found)} recordings; inspect one at a time "
                           "(several files are one recording when named NAME_0.mcap, NAME_1.mcap...)")
    scanned = scan(found[0])
    report = inspect_log(found[0], log=scanned)
    typer.echo(format_report(report))
    text = suggested_yaml(report)
    typer.echo("\n" + text.rstrip())
    if suggest is not None:
        suggest.write_text(text)
        typer.echo(f"wrote {suggest}")
    if plot is not None:
        typer.echo(f"wrote {plot_log(scanned, report, plot)}")


@app.command("export-mcap")
@user_errors
def export_mcap(
    dataset: str = typer.Argument(..., help="dataset directory or catalogue name"),
    episodes: str = typer.Option(None, help=f"comma-separated episode indices (default: all) (range: {EPISODE_INDEX})"),
    out: Path = typer.Option(..., help="output .mcap file (--format mcap) or directory (--format rosbag2)"),
    format: str = typer.Option("mcap", help="mcap (one file) | rosbag2 (a directory as `ros2 bag record -s mcap` "
                                            "writes it: metadata.yaml and NAME_N.mcap)"),
    max_bag_duration: float = number(None, "(0, 1e9]", "rosbag2: split into files of at most this many seconds "
                                     "(default: one file)"),
    frames: str = typer.Option(None, help="frame ids, KEY=ID,...: world (default odom), body (base_link), "
                                          "sensor (ft_sensor)"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
):
    """Write episodes as standard ROS 2 messages (odometry, wrench, IMU, reference, gains, wall)."""

    indices = episode_list(episodes)                  # the options first, then the files
    chosen = parse_frames(frames)
    if format not in FORMATS:
        raise VicdataError(f"--format {format!r}: expected one of {', '.join(FORMATS)}")
    res = run_export_mcap(resolve(dataset), indices, out, format, max_bag_duration, chosen, overwrite)
    files = f" in {len(res['files'])} files" if "files" in res else ""
    typer.echo(f"wrote {res['file']}: episodes {res['episodes']}, {res['messages']} messages{files}")


@app.command("synth-flights")
@user_errors
def synth_flights(
    out: Path = typer.Option(..., help="output directory for flight-XX.mcap"),
    count: int = number(3, "[1, 10000]", "number of logs"),
    seed: int = number(0, SEED, "seed"),
    surfaces: str = typer.Option("eval-3patch", help="suite name or surface spec file"),
    policy: str = typer.Option("teacher", help="the controller flown: teacher | constant:KL,KA | MODEL_DIR (a student)"),
    duration: float = number(10.0, DURATION, "seconds per log"),
    convention: str = typer.Option("vicdata", help="the rig's conventions: vicdata (the default mapping) | rig-b | px4 (NED/FRD)"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
):
    """Synthesise flight-like MCAP logs with a higher-fidelity model than the training sim."""
    for truth in run_synth_flights(out, count, seed, surfaces, policy, duration, convention=convention,
                                   overwrite=overwrite):
        typer.echo(f"wrote {truth['file']} ({truth['surface']})")
    if convention != "vicdata":
        typer.echo(f"wrote {Path(out) / f'mapping-{convention}.yaml'}: vicdata ingest LOGS --mapping it")


@app.command("compare")
@user_errors
def compare(
    sim: str = typer.Argument(..., help="sim dataset (directory or catalogue name)"),
    flight: str = typer.Argument(..., help="flight dataset (from vicdata ingest)"),
    out: Path = typer.Option(..., help="output directory (compare.png, compare.csv, compare.md)"),
    overwrite: bool = typer.Option(False, help=OVERWRITE_HELP),
):
    """Overlay sim and flight aligned at the contact impact; tabulate RMSE and delay."""

    res = run_compare(resolve(sim), resolve(flight), out, overwrite)
    typer.echo(res["paths"]["md"].read_text())
    typer.echo("\n".join(f"wrote {p}" for p in res["paths"].values()))
