"""The ``vicdata`` command line. Commands only parse, check and call the library."""
from __future__ import annotations

import dataclasses
import functools
import sys
from pathlib import Path

import typer

from vicdata.config import ConfigError
from vicdata.errors import VicdataError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="vicdata: learn variable impedance control for aerial sliding from data.")

def _version(value: bool) -> None:
    if value:
        from vicdata.version import __version__
        typer.echo(f"vicdata {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="print the version and exit")) -> None:
    """vicdata: learn variable impedance control for aerial sliding from data."""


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


EXECUTOR_HELP = "local (processes on this machine) | ray (tasks on a Ray cluster; every node needs this vicdata install)"
RAY_ADDRESS_HELP = "Ray cluster address for --executor ray (default $RAY_ADDRESS, else a local Ray instance of --workers CPUs)"


@app.command()
@user_errors
def rollout(
    policy: str = typer.Option(..., help="teacher | constant:KL,KA (KL, KA in [0, 1]) | MODEL_DIR or a shipped model's name | lerobot:CHECKPOINT_DIR"),
    surfaces: str = typer.Option("eval-3patch", help="suite name or surface spec file"),
    seed: int = typer.Option(0, help="episode seed (randomisation)"),
    surface_index: int = typer.Option(0, help="which surface of the suite or file"),
    out: Path = typer.Option(..., help="output directory (rollout.parquet, rollout.png, rollout.json)"),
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
    teacher: str = typer.Option("handcrafted", help="handcrafted (alias: teacher) | constant:KL,KA | a model directory (RL teacher)"),
    episodes: int = typer.Option(None, help="number of episodes"),
    seed: int = typer.Option(0, help="dataset seed (each episode's seed derives from it)"),
    workers: int = typer.Option(1, help="worker processes, or CPUs of a local Ray instance (the data does not depend on it)"),
    batch_size: int = typer.Option(32, help="episodes stepped together, the unit of work (the data does not depend on it)"),
    executor: str = typer.Option("local", help=EXECUTOR_HELP),
    ray_address: str = typer.Option(None, help=RAY_ADDRESS_HELP),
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
    from vicdata.data.home import vicdata_home
    from vicdata.data.load import read_recipe

    if recipe is not None:
        config = read_recipe(recipe)
        out = out or vicdata_home() / "datasets" / recipe
    else:
        if surfaces is None or episodes is None or out is None:
            raise typer.BadParameter("give --surfaces, --episodes and --out, or --recipe NAME")
        teacher = "handcrafted" if teacher.strip() == "teacher" else teacher   # one name in the provenance
        config = GenerateConfig(surfaces=surfaces, episodes=episodes, seed=seed, teacher=teacher, pipeline=pipeline,
                                sim={} if duration is None else {"task": {"duration_s": duration}})
    config = dataclasses.replace(config, workers=workers, batch_size=batch_size, executor=executor,
                                 ray_address=ray_address)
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
    slim: bool = typer.Option(False, help="write only what LeRobot policies train on (state, environment state, "
                                          "action): several times faster to load in lerobot-train"),
    split: str = typer.Option(None, help="keep only these splits' episodes, e.g. train+validation (renumbered)"),
):
    """Recompute observation.state (and observation.environment_state) of a dataset with another feature pipeline."""
    from vicdata.data.featurize import featurize as run
    from vicdata.data.info import describe
    from vicdata.data.load import check_complete
    from vicdata.features.pipeline import FeaturePipeline

    fps = check_complete(path)["fps"]
    typer.echo(describe(run(path, FeaturePipeline.from_arg(pipeline, fps=fps), out, overwrite, slim=slim,
                             splits=tuple(split.split("+")) if split else None)))


@app.command()
@user_errors
def ingest(
    logs: list[Path] = typer.Argument(..., help="MCAP flight logs"),
    mapping: Path = typer.Option(None, help="topic mapping YAML (default: the default topic layout)"),
    pipeline: str = typer.Option("paper6", help="feature set or spec file for observation.state"),
    out: Path = typer.Option(..., help="output dataset directory"),
    salvage: bool = typer.Option(False, help="ingest the messages before damage in a truncated log"),
    overwrite: bool = typer.Option(False, help="replace what is at --out"),
    force: bool = typer.Option(False, help="write logs that fail the plausibility checks (recorded in the provenance)"),
):
    """Convert flight logs into a LeRobot v3.0 dataset with the sim dataset's field names."""
    from vicdata.data.info import describe
    from vicdata.flight.ingest import ingest as run

    prov = run(logs, out, mapping, pipeline, salvage, overwrite, force)
    for log in prov["logs"]:
        notes = [f"{r}: {n} non-finite sample(s) dropped, frames flagged" for r, n in log.get("nonfinite", {}).items()]
        if "salvaged" in log:
            notes.append(f"salvaged {log['salvaged']['messages']} messages ({log['salvaged']['where']})")
        if "warning" in log:
            notes.append(log["warning"])
        for n in notes:
            typer.echo(f"warning: {log['file']}: {n}", err=True)
    typer.echo(describe(out))


@app.command()
@user_errors
def inspect(
    log: Path = typer.Argument(..., help="an MCAP log"),
    plot: Path = typer.Option(None, help="write a PNG of the raw F/T, attitude and position over time"),
    suggest: Path = typer.Option(None, help="write the suggested mapping YAML here (it is printed too)"),
):
    """Topics, types, counts, rates, clock offsets, frame ids and gaps of a log; a suggested mapping."""
    from vicdata.flight.inspect_log import format_report, inspect_log, plot_log, scan, suggested_yaml

    if not log.is_file():
        raise VicdataError(f"{log}: no such file")
    scanned = scan(log)
    report = inspect_log(log, log=scanned)
    typer.echo(format_report(report))
    text = suggested_yaml(report)
    typer.echo("\n" + text.rstrip())
    if suggest is not None:
        suggest.write_text(text)
        typer.echo(f"wrote {suggest}")
    if plot is not None:
        typer.echo(f"wrote {plot_log(scanned, report, plot)}")


def _episode_list(text: str | None) -> list[int] | None:
    """``--episodes 0,3`` -> [0, 3]; None: all."""
    try:
        return None if text is None else [int(e) for e in text.split(",") if e.strip()]
    except ValueError:
        raise ConfigError(f"--episodes {text!r}: expected comma-separated integers like 0,3") from None


@app.command("export-mcap")
@user_errors
def export_mcap(
    dataset: str = typer.Argument(..., help="dataset directory or catalogue name"),
    episodes: str = typer.Option(None, help="comma-separated episode indices (default: all)"),
    out: Path = typer.Option(..., help="output .mcap file"),
):
    """Write episodes as standard ROS 2 messages (odometry, wrench, IMU, reference, gains, wall)."""
    from vicdata.data.load import resolve
    from vicdata.flight.export import export_mcap as run

    res = run(resolve(dataset), _episode_list(episodes), out)
    typer.echo(f"wrote {res['file']}: episodes {res['episodes']}, {res['messages']} messages")


@app.command("synth-flights")
@user_errors
def synth_flights(
    out: Path = typer.Option(..., help="output directory for flight-XX.mcap"),
    count: int = typer.Option(3, help="number of logs"),
    seed: int = typer.Option(0, help="seed"),
    surfaces: str = typer.Option("eval-3patch", help="suite name or surface spec file"),
    policy: str = typer.Option("teacher", help="the controller flown: teacher | constant:KL,KA | MODEL_DIR (a student)"),
    duration: float = typer.Option(10.0, help="seconds per log"),
    convention: str = typer.Option("vicdata", help="the rig's conventions: vicdata (the default mapping) | rig-b"),
):
    """Synthesise flight-like MCAP logs with a higher-fidelity model than the training sim."""
    from vicdata.flight.synth import synth_flights as run

    if count < 1:
        raise ConfigError(f"--count {count}: must be >= 1")
    for truth in run(out, count, seed, surfaces, policy, duration, convention=convention):
        typer.echo(f"wrote {truth['file']} ({truth['surface']})")
    if convention != "vicdata":
        typer.echo(f"wrote {Path(out) / f'mapping-{convention}.yaml'}: vicdata ingest LOGS --mapping it")


@app.command()
@user_errors
def compare(
    sim: str = typer.Argument(..., help="sim dataset (directory or catalogue name)"),
    flight: str = typer.Argument(..., help="flight dataset (from vicdata ingest)"),
    out: Path = typer.Option(..., help="output directory (compare.png, compare.csv, compare.md)"),
):
    """Overlay sim and flight aligned at the contact impact; tabulate RMSE and delay."""
    from vicdata.data.load import resolve
    from vicdata.flight.compare import compare as run

    res = run(resolve(sim), resolve(flight), out)
    typer.echo(res["paths"]["md"].read_text())
    typer.echo("\n".join(f"wrote {p}" for p in res["paths"].values()))


@app.command("export-policy")
@user_errors
def export_policy_cmd(
    model: str = typer.Argument(..., help="a student's model directory"),
    format: str = typer.Option("onnx,c", "--format", help="onnx | c | onnx,c"),
    out: Path = typer.Option(..., help="export directory (policy.json + policy.onnx and/or vicdata_policy.{h,c})"),
):
    """The whole onboard step of one control tick as ONNX and/or dependency-free C."""
    from vicdata.deploy.export import export_policy

    doc = export_policy(model, [f.strip() for f in format.split(",") if f.strip()], out)
    typer.echo(f"{doc['name']}: {doc['n_inputs']} inputs ({', '.join(i['signal'] for i in doc['inputs'])}), "
               f"{doc['n_state']} state floats, {doc['fps']:g} Hz")
    typer.echo("\n".join(f"wrote {Path(out) / f}" for f in doc["files"] + ["policy.json"]))


@app.command()
@user_errors
def replay(
    policy: str = typer.Argument(..., help="a model directory or an export directory"),
    dataset: str = typer.Option(..., help="recorded dataset (sim or ingested flight; directory or catalogue name)"),
    out: Path = typer.Option(..., help="output directory (replay.csv, replay.md, replay.png)"),
    episodes: str = typer.Option(None, help="episode indices, e.g. 0,3 (default: all)"),
):
    """Run a policy open loop over a recorded dataset; its gains against the applied ones."""
    from vicdata.deploy.replay import replay as run

    res = run(policy, dataset, out, _episode_list(episodes))
    typer.echo(res["paths"][1].read_text())
    typer.echo("\n".join(f"wrote {p}" for p in res["paths"]))


@app.command("train-bc")
@user_errors
def train_bc(
    dataset: str = typer.Option(..., help="dataset name or directory (with teacher actions)"),
    features: str = typer.Option("paper6", help="feature set or pipeline spec file"),
    out: Path = typer.Option(..., help="model directory to write"),
    model: str = typer.Option("mlp", help="mlp | sklearn-ridge"),
    hidden: str = typer.Option("32,32,32", help="--model mlp: hidden layer widths"),
    k_l_inputs: str = typer.Option(None, help="--model mlp: features (comma-separated names) the k_l output "
                                              "reads, in a tower of its own (half of each --hidden width); "
                                              "k_a reads all (default: one network, all features)"),
    epochs: int = typer.Option(200, help="maximum epochs (early stopping on validation loss)"),
    lr: float = typer.Option(3e-3, help="Adam learning rate"),
    loss: str = typer.Option("mse", help="mse (conditional mean of the teacher's gains) | l1 (median) | expectile"),
    expectile: str = typer.Option("0.5,0.5", help="--loss expectile: tau for k_l,k_a (0.5: MSE; > 0.5 leans up)"),
    expectile_flat: str = typer.Option(None, help="--loss expectile: tau for k_l,k_a on frames of flat walls "
                                                   "(default: --expectile everywhere)"),
    expectile_rough: str = typer.Option(None, help="--loss expectile: tau for k_l,k_a on frames of walls with "
                                                    "tilted patches (rock; default: --expectile)"),
    flat_weight: float = typer.Option(1.0, help="loss weight of frames of flat walls (others: 1)"),
    batch_size: int = typer.Option(256, help="minibatch size"),
    patience: int = typer.Option(20, help="stop after this many epochs without a better validation loss"),
    seed: int = typer.Option(0, help="seed (same seed => identical weights)"),
    dagger: int = typer.Option(0, help="DAgger rounds after the first fit"),
    dagger_episodes: int = typer.Option(8, help="student rollouts per DAgger round"),
    dagger_rollout: str = typer.Option("deployed", help="what DAgger's rollouts execute: deployed (through the "
                                                         "output low-pass, as flown) | raw (the network's output)"),
    output_filter_hz: float = typer.Option(2.0, help="low-pass on the student's commanded gains [Hz], 0: none"),
    workers: int = typer.Option(1, help="DAgger rollouts: worker processes, or CPUs of a local Ray instance"),
    executor: str = typer.Option("local", help="DAgger rollouts: " + EXECUTOR_HELP),
    ray_address: str = typer.Option(None, help=RAY_ADDRESS_HELP),
):
    """Behaviour cloning of the teacher: the study's MLP student, or a ridge baseline."""
    from vicdata.learn.bc import BCConfig, train_bc as run

    def taus_of(flag, text):
        try:
            return tuple(float(v) for v in text.split(","))
        except ValueError:
            raise VicdataError(f"{flag} {text!r}: expected two numbers, e.g. 0.8,0.5") from None
    taus = taus_of("--expectile", expectile)
    try:
        widths = tuple(int(v) for v in hidden.split(","))
    except ValueError:
        raise VicdataError(f"--hidden {hidden!r}: expected layer widths, e.g. 32,32,32") from None
    flat_taus = taus_of("--expectile-flat", expectile_flat) if expectile_flat else None
    rough_taus = taus_of("--expectile-rough", expectile_rough) if expectile_rough else None
    k_l_names = tuple(n.strip() for n in k_l_inputs.split(",") if n.strip()) if k_l_inputs is not None else None
    cfg = BCConfig(dataset=dataset, features=features, model=model, hidden=widths, k_l_inputs=k_l_names,
                   epochs=epochs, lr=lr, loss=loss, expectile=taus,
                   expectile_flat=flat_taus, expectile_rough=rough_taus, flat_weight=flat_weight,
                   batch_size=batch_size, patience=patience, seed=seed, dagger=dagger, dagger_episodes=dagger_episodes,
                   dagger_rollout=dagger_rollout,
                   output_filter_hz=output_filter_hz, workers=workers, executor=executor, ray_address=ray_address)
    student = run(cfg, out)
    m = student.config["metrics"]
    def fmt(v):
        return "undefined (constant target)" if v is None else f"{v:.3f}"
    typer.echo(f"{model} student: validation R2 k_l {fmt(m['val_r2']['k_l'])}, k_a {fmt(m['val_r2']['k_a'])} "
               f"(sliding: {fmt(m['val_sliding_r2'].get('k_l'))}, {fmt(m['val_sliding_r2'].get('k_a'))}); "
               f"val loss {m['val_loss']:.5f} on {m['val_frames']} frames")
    for r in m["dagger"]:
        typer.echo(f"  DAgger round {r['round']}: student-teacher action gap on its own states "
                   f"{r['action_gap']:.4f}, {r['frames']} frames added ({r['aggregated']} in total)")
    typer.echo(f"wrote {out}/config.json, model.safetensors, metrics.json, learning_curve.png")


@app.command()
@user_errors
def finetune(
    policy: Path = typer.Option(..., help="the BC student: a model directory or a shipped model's name"),
    surfaces: str = typer.Option("train-flat", help="suite name or surface spec file"),
    steps: int = typer.Option(30_000, help="environment steps (critic warm-up included)"),
    out: Path = typer.Option(..., help="model directory to write"),
    seed: int = typer.Option(0, help="seed"),
    from_scratch: bool = typer.Option(False, help="same network and budget from random weights with direct RL's "
                                                  "own hyperparameters (vicdata.learn.finetune.DIRECT_RL)"),
    warmup: int = typer.Option(8192, help="steps with the actor frozen while the critic learns"),
    eval_every: int = typer.Option(6_000, help="evaluate on fixed episodes every N steps (0: never)"),
    keep_best: bool = typer.Option(True, help="save the best evaluated checkpoint, not the last"),
    eval_episodes: int = typer.Option(4, help="fixed episodes per evaluation, spread over the surfaces"),
    envs: int = typer.Option(32, help="episodes stepped together (vector environment, 2 threads)"),
    select_surfaces: str = typer.Option("", help="score checkpoints here (e.g. val-flat+val-step+val-rock; "
                                                 "default: --surfaces)"),
    critic_privileged: bool = typer.Option(True, help="asymmetric critic: the value function also sees privileged signals"),
    log_std_final: float = typer.Option(-2.5, help="anneal the action noise (log std) from -1 to this instead of "
                                                   "learning it (from scratch: learnt)"),
    contact_margin: float = typer.Option(0.02, help="keep-best only among checkpoints whose mean contact loss [s] "
                                                    "on the selection episodes is at most the start's + this "
                                                    "(negative: by return alone)"),
    resume: bool = typer.Option(False, help="continue a killed run in --out from its last evaluation (same "
                                            "options); it ends with the weights of an uninterrupted run"),
):
    """PPO fine-tuning in simulation, initialised from the BC student."""
    from vicdata.learn.finetune import FinetuneConfig, direct_rl, finetune as run

    cfg = FinetuneConfig(policy=str(policy), surfaces=surfaces, steps=steps, seed=seed, envs=envs,
                         critic_warmup_steps=warmup, keep_best=keep_best, select_surfaces=select_surfaces,
                         critic_privileged=critic_privileged, log_std_final=log_std_final,
                         contact_margin_s=contact_margin if contact_margin >= 0 else None)
    res = run(direct_rl(cfg) if from_scratch else cfg, out, eval_every=eval_every, eval_episodes=eval_episodes,
              resume=resume)
    metrics = __import__("json").loads((out / "metrics.json").read_text())
    for e in metrics["evaluations"]:
        typer.echo(f"  {e['timesteps']:>7d} steps ({e['phase']}): evaluation return {e['return']:.2f}, "
                   f"contact lost {e['contact_loss_s']:.3f} s")
    k = metrics["kept_checkpoint"]
    typer.echo(f"kept the checkpoint at {k['timesteps']} steps ({k['phase']}); {metrics['env_steps']:,} env steps "
               f"in {metrics['wall_time_s'] / 60:.1f} min (a resumed run counts the time before it was killed)")
    typer.echo(f"wrote {out} ({res.name}): config.json, model.safetensors, episodes.csv, learning_curve.png")


@app.command("train-teacher")
@user_errors
def train_teacher(
    out: Path = typer.Option(..., help="model directory to write"),
    surfaces: str = typer.Option("train-flat+train-step+train-rock", help="suites joined with + (every update holds each)"),
    steps: int = typer.Option(1_000_000, help="environment steps"),
    envs: int = typer.Option(32, help="episodes stepped together (vector environment, 2 threads)"),
    seed: int = typer.Option(0, help="seed"),
    curriculum: str = typer.Option(None, help="stages as surface lists separated by ';', e.g. the study's "
                                               "'train-flat;train-flat+train-step' (equal shares of --steps)"),
    eval_every: int = typer.Option(0, help="evaluate on fixed training episodes every N steps (0: never)"),
):
    """PPO on the privileged observation: the study's RL teacher (a model directory, not deployable)."""
    from vicdata.learn.rl_teacher import TeacherConfig, train_teacher as run

    stages = tuple(s.strip() for s in curriculum.split(";") if s.strip()) if curriculum else ()
    res = run(TeacherConfig(surfaces=surfaces, steps=steps, envs=envs, seed=seed, stages=stages), out,
              eval_every=eval_every)
    metrics = __import__("json").loads((out / "metrics.json").read_text())
    for e in metrics["evaluations"]:
        typer.echo(f"  {e['timesteps']:>8d} steps: evaluation return {e['return']:.2f}")
    typer.echo(f"wrote {out} ({res.name}, {metrics['env_steps']} env steps, {metrics['episodes']} episodes): "
               "config.json, model.safetensors, episodes.csv, learning_curve.png")


def _run_study(out: Path, episodes: int | None, seed: int, workers: int, shipped: Path | None,
               executor: str = "local", ray_address: str | None = None, lerobot: str | None = None,
               lerobot_steps: int | None = None) -> None:
    from vicdata.study import StudyConfig, run_study

    extra = {"episodes": episodes} if episodes is not None else {}
    if lerobot is not None:
        extra["lerobot_policies"] = tuple(p for p in lerobot.split(",") if p.strip())
    if lerobot_steps is not None:
        extra["lerobot_steps"] = lerobot_steps
    doc = run_study(StudyConfig(seed=seed, workers=max(workers, 1), shipped=str(shipped or ""), executor=executor,
                                ray_address=ray_address, **extra), out)
    typer.echo(f"study written: {doc} (figures in {doc.parent / 'study'})")


@app.command("study")
@user_errors
def study_cmd(
    out: Path = typer.Option(..., help="output directory (STUDY.md, study/ figures, work/ cache)"),
    episodes: int = typer.Option(None, help="held-out episodes per controller and suite (default 16)"),
    seed: int = typer.Option(0, help="seed of the evaluation episodes"),
    workers: int = typer.Option(2, help="worker processes, one core each, or CPUs of a local Ray instance"),
    executor: str = typer.Option("local", help=EXECUTOR_HELP),
    ray_address: str = typer.Option(None, help=RAY_ADDRESS_HELP),
    shipped: Path = typer.Option(None, help="evaluate this fine-tuned student instead of training one"),
    lerobot: str = typer.Option(None, help="LeRobot policy types of (g), comma-separated (default act,diffusion; "
                                           "'' for none)"),
    lerobot_steps: int = typer.Option(None, help="lerobot-train updates per policy of (g) (default 3000)"),
):
    """The whole study: datasets, students, fine-tuning, held-out evaluations, STUDY.md + figures."""
    _run_study(out, episodes, seed, workers, shipped, executor, ray_address, lerobot, lerobot_steps)


@app.command("eval")
@user_errors
def eval_cmd(
    policies: list[str] = typer.Option(None, help="model dir or shipped model's name | teacher | constant:KL,KA | lerobot:CHECKPOINT_DIR | grid (repeatable)"),
    surfaces: list[str] = typer.Option(None, help="suite name or surface spec file (repeatable)"),
    episodes: int = typer.Option(None, help="episodes per controller and surface set (default 4; study 16)"),
    seed: int = typer.Option(0, help="seed of the episodes (the same for every controller)"),
    workers: int = typer.Option(1, help="worker processes, one core each, or CPUs of a local Ray instance (the numbers do not depend on it)"),
    executor: str = typer.Option("local", help=EXECUTOR_HELP),
    ray_address: str = typer.Option(None, help=RAY_ADDRESS_HELP),
    duration: float = typer.Option(None, help="episode length [s] (default 15)"),
    sim: str = typer.Option(None, help="simulator overrides: a YAML/JSON file or inline JSON, e.g. "
                                       "'{\"randomisation\": {\"friction_rel\": 0.2}}'"),
    history_episode: int = typer.Option(0, help="episode drawn in histories.png"),
    rollouts: bool = typer.Option(True, help="write the evaluation rollouts as a dataset (rollouts/)"),
    study: bool = typer.Option(False, "--study", help="the same as `vicdata study` (eval/STUDY.md)"),
    shipped: Path = typer.Option(None, help="--study: evaluate this fine-tuned student instead of training one"),
    out: Path = typer.Option(..., help="output directory"),
):
    """Evaluate controllers on surfaces: metrics.csv, summary.md, scatter.png, histories.png, rollouts/."""
    from vicdata.evaluation.run import EvalConfig, evaluate

    if study:                                   # an alias of `vicdata study`
        if policies or surfaces:
            raise typer.BadParameter("--study trains and chooses its own controllers and surfaces")
        _run_study(out, episodes, seed, workers, shipped, executor, ray_address)
        return
    if not policies or not surfaces:
        raise typer.BadParameter("give --policies and --surfaces (or --study)")
    sim = _sim_overrides(sim)
    if duration is not None:
        sim.setdefault("task", {})["duration_s"] = duration
    table = evaluate(EvalConfig(policies=tuple(policies), surfaces=tuple(surfaces), episodes=4 if episodes is None else episodes,
                                seed=seed, workers=workers, sim=sim, history_episode=history_episode,
                                rollouts=rollouts, executor=executor, ray_address=ray_address), out)
    typer.echo((out / "summary.md").read_text())
    typer.echo(f"{len(table)} episode rows; wrote {out}/metrics.csv, summary.md, scatter.png, histories.png"
               + (", rollouts/" if rollouts else ""))


def _sim_overrides(text: str | None) -> dict:
    """``--sim``: inline JSON or a YAML/JSON file of SimConfig overrides, checked against the config."""
    from vicdata import documents
    from vicdata.config import SimConfig
    if not text:
        return {}
    data, source = documents.load_option(text, "--sim", VicdataError)
    SimConfig.from_dict(data, source, "")  # names a wrong section, field or type
    return data or {}


def main() -> None:  # pragma: no cover
    app()


if __name__ == "__main__":  # pragma: no cover
    sys.exit(app())
