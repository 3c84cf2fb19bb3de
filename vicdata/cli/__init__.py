"""The ``vicdata`` command line. Commands only parse, check and call the library.

Each command lives in a module of this package, imported only when that command runs (so
``vicdata --help`` does not import torch); :data:`COMMANDS` names them, with their one-line help.
"""
from __future__ import annotations

import importlib
import signal
import sys

import typer
import typer.core
from typer._click.exceptions import ClickException, NoArgsIsHelpError

from vicdata.version import __version__

COMMANDS: dict[str, tuple[str, str]] = {
    "rollout": ("vicdata.cli.simulate", "Run one episode and write DIR/rollout.parquet and DIR/rollout.png."),
    "surfaces": ("vicdata.cli.simulate", "List the named suites, or check a suite/spec file and list its surfaces."),
    "generate": ("vicdata.cli.datasets", "Write a LeRobot v3.0 dataset of teacher rollouts."),
    "info": ("vicdata.cli.datasets", "Summary of a dataset: episodes, frames, fps, features, surfaces, size."),
    "validate": ("vicdata.cli.datasets", "Check a LeRobot v3.0 dataset against the format."),
    "featurize": ("vicdata.cli.datasets", "Recompute observation.state of a dataset with another feature pipeline."),
    "ingest": ("vicdata.cli.flights", "Convert flight logs into a LeRobot v3.0 dataset with the sim dataset's field names."),
    "inspect": ("vicdata.cli.flights", "Topics, types, counts, rates, clock offsets, frame ids and gaps of a log."),
    "export-mcap": ("vicdata.cli.flights", "Write episodes as standard ROS 2 messages in an MCAP file."),
    "synth-flights": ("vicdata.cli.flights", "Synthesise flight-like MCAP logs with a higher-fidelity model."),
    "compare": ("vicdata.cli.flights", "Overlay sim and flight aligned at the contact impact; tabulate RMSE and delay."),
    "export-policy": ("vicdata.cli.deploy", "The whole onboard step of one control tick as ONNX and/or C."),
    "replay": ("vicdata.cli.deploy", "Run a policy open loop over a recorded dataset."),
    "train-bc": ("vicdata.cli.train", "Behaviour cloning of the teacher: the study's MLP student, or a ridge baseline."),
    "finetune": ("vicdata.cli.train", "PPO fine-tuning in simulation, initialised from the BC student."),
    "train-teacher": ("vicdata.cli.train", "PPO on the privileged observation: the study's RL teacher."),
    "eval": ("vicdata.cli.evaluate", "Evaluate controllers on surfaces: metrics, summary, plots, rollouts."),
    "study": ("vicdata.cli.evaluate", "The whole study: datasets, students, fine-tuning, held-out evaluations."),
}
"""Command name -> (module defining it, one-line help)."""


def command(name: str):
    """The click command ``name``, its module imported now."""
    module = importlib.import_module(COMMANDS[name][0])
    group = typer.main.get_command(module.app)
    return group.commands[name] if hasattr(group, "commands") else group


class _Commands(typer.core.TyperGroup):
    """The command table above: a command's module is imported when the command is asked for."""

    def list_commands(self, ctx):
        return list(COMMANDS)

    def get_command(self, ctx, name):
        return command(name) if name in COMMANDS else None

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True, **extra):
        """As click's, but a wrong option or value is one line on stderr (exit 2), not a usage block."""
        if not standalone_mode:
            return super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        try:
            code = super().main(args, prog_name, complete_var, standalone_mode=False, **extra)
        except NoArgsIsHelpError as exc:
            exc.show()
            sys.exit(exc.exit_code)
        except ClickException as exc:
            command = f"vicdata {exc.ctx.info_name}: " if getattr(exc, "ctx", None) and exc.ctx.parent else ""
            typer.echo(f"error: {command}{exc.format_message()}", err=True)
            sys.exit(exc.exit_code)
        except typer.Abort:
            typer.echo("aborted", err=True)
            sys.exit(1)
        sys.exit(code if isinstance(code, int) else 0)

    def format_commands(self, ctx, formatter):
        with formatter.section("Commands"):
            formatter.write_dl([(name, text) for name, (_, text) in COMMANDS.items()])


app = typer.Typer(cls=_Commands, rich_markup_mode=None, add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="vicdata: learn variable impedance control for aerial sliding from data.")


def _version(value: bool) -> None:
    if value:
        typer.echo(f"vicdata {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="print the version and exit")) -> None:
    """vicdata: learn variable impedance control for aerial sliding from data."""


def exit_on_sigterm() -> None:
    """Make SIGTERM (``kill``, a scheduler ending a job) leave as an exception does, so that the
    worker processes of a running command are terminated with it rather than left orphaned."""
    signal.signal(signal.SIGTERM, lambda signum, frame: sys.exit(128 + signum))


def main() -> None:  # pragma: no cover
    exit_on_sigterm()
    app()
