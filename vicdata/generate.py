"""``vicdata generate``: teacher rollouts -> a LeRobot v3.0 dataset, never half-written.

Episodes are planned up front (episode e gets its own seed from (seed, e) and the surface
e mod n) and stepped with the batched stepper in units of ``batch_size`` episodes — in this
process, in worker processes or as Ray tasks (:mod:`vicdata.executor`); an episode does not
depend on its batch or where it ran, so every executor and worker count gives the same bytes.
The driver writes each finished episode atomically to a staging directory beside the output
(``.<name>.partial``). Only when every episode is there is the dataset assembled in the
staging directory and moved into place. An interrupted run (Ctrl-C, SIGKILL, a full disk, a
failing unit of work) therefore leaves the previous state of the output untouched plus a
staging directory that ``--resume`` completes.
"""
from __future__ import annotations

from typing import ClassVar

import dataclasses
import json
import os
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from tqdm import tqdm

from vicdata import documents, outputs
from vicdata.version import __version__
from vicdata.config import COUNT, SEED, ConfigError, SimConfig, check_ranges
from vicdata.data.home import resolve_model
from vicdata.data.lerobot_v3 import DatasetFiles, column_array, column_matrix, data_schema
from vicdata.data.load import DatasetError, catalogue, catalogue_dir
from vicdata.data.schema import SCHEMA_VERSION, env_state_pipeline, episode_columns, sim_features
from vicdata.features.contact import tool_params
from vicdata.data.provenance import dataset_key, model_sha256, register
from vicdata.data.publish import staged_dataset, staging_dir, writer_lock
from vicdata.data.splits import make_splits
from vicdata.errors import VicdataError
from vicdata.executor import Executor, TaskError, run_tasks
from vicdata.features.pipeline import FeaturePipeline
from vicdata.policies.factory import teacher_policy
from vicdata.policies.teacher import HandcraftedTeacher
from vicdata.sim.batched import default_record, run_batch
from vicdata.surfaces import load_surfaces


class GenerateError(VicdataError):
    """The output or staging directory is not in a state this run may write to."""


@dataclass(frozen=True)
class GenerateConfig:
    """What ``vicdata generate`` produces; saved in ``meta/vicdata.json``."""

    surfaces: str
    """Suite name or surface spec file."""
    episodes: int
    seed: int = 0
    teacher: str = "handcrafted"
    """``handcrafted`` (the privileged teacher) or any policy string (``constant:KL,KA``)."""
    pipeline: str = "paper6"
    """Feature set (or spec file) computed online into ``observation.state``."""
    sim: dict = field(default_factory=dict)
    """Overrides of the simulation config, e.g. ``{"task": {"duration_s": 6}}``."""
    workers: int = 1
    """Worker processes, or CPUs of a local Ray instance (does not change the data)."""
    batch_size: int = 32
    """Episodes stepped together per batch, the unit of work (does not change the data)."""
    executor: str = "local"
    """``local`` or ``ray`` (:mod:`vicdata.executor`; does not change the data)."""
    ray_address: str | None = None
    """The Ray cluster for ``executor: ray`` (default ``RAY_ADDRESS``, else a local instance)."""

    def identity(self) -> dict:
        """The fields that define the dataset's content (not how it was made)."""
        d = dataclasses.asdict(self)
        for k in ("workers", "batch_size", "executor", "ray_address"):
            d.pop(k)
        d["schema"] = SCHEMA_VERSION           # a dataset of an older schema is not this one
        if self.teacher == "handcrafted":
            # the rule's parameters too: a re-tuned teacher is a different dataset, never reused
            d["teacher_params"] = json.loads(json.dumps(HandcraftedTeacher().params()))
        elif resolve_model(self.teacher).is_dir():
            # a model directory (an RL teacher): its weights, not its path, define the labels
            d["teacher_sha256"] = model_sha256(resolve_model(self.teacher))
        return d

    ranges: ClassVar[dict[str, str]] = dict(episodes=COUNT, seed=SEED, workers="[1, 1024]", batch_size="[1, 100000]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


@dataclass(frozen=True)
class Recipe:
    """A catalogue recipe (``datasets/NAME/recipe.yaml``): what ``vicdata generate --recipe NAME``
    produces."""

    generate: GenerateConfig


def read_recipe(name: str):
    """The ``GenerateConfig`` of the catalogue recipe ``name``, checked strictly: a wrong key or
    value is a one-line error naming the recipe file and the key."""
    entries = catalogue()
    if name not in entries:
        raise DatasetError(f"recipe {name!r}: not in the catalogue {catalogue_dir()} "
                           f"(available: {', '.join(entries) or 'none'})")
    path = entries[name] / "recipe.yaml"
    try:
        recipe = documents.from_dict(Recipe, documents.load(path, DatasetError, "recipe"), str(path), error=DatasetError)
    except ConfigError as exc:            # a value outside its range, said as the option would be
        raise DatasetError(f"{path}: generate: {exc}") from None
    SimConfig.from_dict(recipe.generate.sim, str(path), "generate.sim")
    return recipe.generate


def older_schema(out: str | Path, config: GenerateConfig) -> bool:
    """Whether ``out`` holds the dataset ``config`` describes, written with an older schema (the
    same episodes, teacher labels and signals; fewer derived columns)."""
    try:
        gen = documents.load_mapping(Path(out) / "meta" / "vicdata.json", DatasetError).get("generate", {})
    except DatasetError:
        return False
    want = config.identity()
    return isinstance(gen, dict) and isinstance(gen.get("schema", 1), int) and gen.get("schema", 1) < SCHEMA_VERSION and {k: v for k, v in gen.items() if k != "schema"} == \
        {k: v for k, v in want.items() if k != "schema"}


def inputs_of(config: GenerateConfig) -> list[str]:
    """The files and folders a run of ``config`` reads (its surface specs and teacher, where
    they are paths), which its output must stay clear of."""
    return [*config.surfaces.split("+"), config.teacher]


def _recorded(path: Path, overwrite: bool, what: str = "dataset provenance") -> dict:
    """What a dataset's ``meta/vicdata.json`` (or a staged run's ``plan.json``) records; a damaged
    one is a one-line error naming it (with --overwrite: nothing recorded, it is replaced)."""
    try:
        return documents.load_mapping(path, GenerateError, what)
    except GenerateError as exc:
        if overwrite:
            return {}
        raise GenerateError(f"{exc}; pass --overwrite to replace it") from None


def episode_seed(seed: int, index: int) -> int:
    """The seed of episode ``index`` of a run seeded ``seed`` (generate, eval, synth-flights: the same draw)."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0])


def check(config: GenerateConfig) -> tuple[SimConfig, list, FeaturePipeline]:
    """Validate everything before any episode is stepped."""
    if config.episodes < 1:
        raise GenerateError(f"--episodes {config.episodes}: must be >= 1")
    if config.workers < 1:
        raise GenerateError(f"--workers {config.workers}: must be >= 1")
    if config.batch_size < 1:
        raise GenerateError(f"--batch-size {config.batch_size}: must be >= 1")
    Executor(config.executor, config.workers, config.ray_address)
    sim = SimConfig.from_dict(config.sim)
    surfaces = load_surfaces(config.surfaces)
    for s in surfaces:
        s.check_travel(sim.task.travel)
    teacher_policy(config.teacher)
    pipe = FeaturePipeline.from_arg(config.pipeline, fps=sim.task.control_hz, vehicle=sim.vehicle)
    return sim, surfaces, pipe


def _episode_file(staging: Path, index: int) -> Path:
    return staging / "episodes" / f"ep-{index:06d}.parquet"


@dataclass(frozen=True)
class Work:
    """What a unit of work needs, by value (surfaces, teacher and feature pipeline as the driver
    read them): a Ray node needs vicdata, not the driver's files."""

    seed: int
    sim: SimConfig
    surfaces: list
    policy: object
    pipeline: FeaturePipeline
    env_pipeline: FeaturePipeline
    """``observation.environment_state``'s fixed pipeline, with the simulated tool's parameters."""
    key: int = 0
    """The run's provenance key (:mod:`vicdata.data.provenance`)."""


def _run_episodes(work: Work, indices: list[int], nthread: int) -> list[tuple[dict, pa.Table]]:
    """A unit of work (in process, a local worker or a Ray task): step a batch of planned episodes
    and return each as its metadata and table; only the driver writes files (:func:`_stage`)."""

    sim, surfaces, policy = work.sim, work.surfaces, work.policy
    pipe = work.pipeline
    env_pipe = work.env_pipeline
    state, env_state = pipe.start(), env_pipe.start()

    def record(batch, obs, action, terms):
        row = default_record(batch, obs, action, terms)
        row["state"] = pipe.step(obs, state)
        row["env_state"] = env_pipe.step(obs, env_state)
        return row

    picks = [surfaces[i % len(surfaces)] for i in indices]
    seeds = [episode_seed(work.seed, i) for i in indices]
    results = run_batch(picks, seeds, policy, sim, nthread=nthread, record=record)
    features = sim_features(pipe.names)
    done = []
    for i, res in zip(indices, results):
        cols = episode_columns(res.steps, res.steps["state"], res.steps["env_state"], (work.key, i))
        table = pa.Table.from_arrays(
            [_column(cols[n], f) for n, f in features.items()],
            schema=pa.schema([data_schema(features).field(n) for n in features]))
        meta = {"index": i, "seed": res.seed, "surface": res.surface.name, "length": res.length,
                "terminated": res.terminated,
                "params": {k: np.asarray(v).tolist() for k, v in res.params.items()}}
        done.append((meta, table.replace_schema_metadata({b"vicdata": json.dumps(meta).encode()})))
    return done


def _stage(staging: Path, episodes: list[tuple[dict, pa.Table]]) -> list[dict]:
    """Write finished episodes to the staging directory, each atomically."""
    for meta, table in episodes:
        path = _episode_file(staging, meta["index"])
        tmp = path.with_suffix(".parquet.tmp")
        pq.write_table(table, tmp)
        os.replace(tmp, path)
    return [meta for meta, _ in episodes]


def _describe_batch(task: tuple) -> str:
    indices = task[1]
    return f"episodes {indices[0]}-{indices[-1]}" if len(indices) > 1 else f"episode {indices[0]}"


def _column(values, feature):
    return column_array(values, feature)


def generate(config: GenerateConfig, out: str | Path, resume: bool = False, overwrite: bool = False,
             progress: bool = True) -> Path:
    """Generate the dataset at ``out``; see the module docstring for the guarantees."""
    with writer_lock(out, "generate"), Executor(config.executor, config.workers, config.ray_address).session():
        return _generate(config, out, resume, overwrite, progress)


def _generate(config: GenerateConfig, out: str | Path, resume: bool = False, overwrite: bool = False,
             progress: bool = True) -> Path:
    out = Path(out)
    sim, surfaces, pipe = check(config)
    executor = Executor(config.executor, config.workers, config.ray_address)
    staging = staging_dir(out)
    plan = {"vicdata_version": __version__, "generate": config.identity()}
    existing = out / "meta" / "vicdata.json"
    if outputs.claim(out, "dataset", overwrite, inputs=inputs_of(config), continues=True):
        same = existing.exists() and _recorded(existing, overwrite).get("generate") == config.identity()
        if same and not overwrite:
            return out                                        # already complete: nothing to do
        if not overwrite:
            if older_schema(out, config):
                raise GenerateError(f"{out}: holds this dataset as an older vicdata wrote it (dataset schema "
                                    f"< {SCHEMA_VERSION}); pass --overwrite to generate it again")
            what = "a different vicdata dataset" if existing.exists() else "files that are not this dataset"
            raise GenerateError(f"{out}: holds {what}; pass --overwrite to replace it")
    if staging.exists():
        plan_file = staging / "plan.json"
        old = _recorded(plan_file, overwrite, "plan of an interrupted run") if resume and plan_file.exists() else None
        if overwrite and not resume:
            shutil.rmtree(staging)
        elif not resume:
            raise GenerateError(f"{out}: an interrupted run left {staging}; pass --resume to complete "
                                "it or --overwrite to start over")
        elif old != plan:
            raise GenerateError(f"{staging}: holds an interrupted run with a different configuration; "
                                "rerun it with its own options or pass --overwrite")
    (staging / "episodes").mkdir(parents=True, exist_ok=True)
    (staging / "plan.json").write_text(json.dumps(plan, sort_keys=True))

    todo = [i for i in range(config.episodes) if not _episode_file(staging, i).exists()]
    batches = [todo[k:k + config.batch_size] for k in range(0, len(todo), config.batch_size)]
    bar = tqdm(total=config.episodes, initial=config.episodes - len(todo), unit="ep",
               desc="generate", disable=not progress)
    t0, frames = time.perf_counter(), 0

    def advance(metas):
        nonlocal frames
        frames += sum(m["length"] for m in metas)
        bar.update(len(metas))
        bar.set_postfix(fps=f"{frames / max(time.perf_counter() - t0, 1e-9):.0f}")

    # in-process the batched stepper uses both cores; a worker process or a Ray task one
    nthread = 1 if executor.parallel else 2
    work = Work(config.seed, sim, surfaces, teacher_policy(config.teacher), pipe,
                env_state_pipeline(tool_params(sim.vehicle), sim.task.control_hz),
                dataset_key(config.identity()))
    try:
        tasks = [(work, b, nthread) for b in batches]
        for _, episodes in run_tasks(_run_episodes, tasks, executor, _describe_batch):
            advance(_stage(staging, episodes))
        bar.close()
        _assemble(config, sim, surfaces, pipe, staging, out, plan)
    except OSError as exc:   # e.g. a full disk: what is staged stays, the output is untouched
        raise GenerateError(f"{out}: writing failed ({exc.strerror or exc}); finished episodes are kept in "
                            f"{staging}: fix the cause and rerun with --resume") from None
    except TaskError as exc:  # a unit of work failed for a reason of its own: stop, keep the staging
        raise GenerateError(f"{out}: {exc}; finished episodes are kept in {staging}: fix the cause and rerun "
                            "with --resume") from None
    return out


def _assemble(config, sim, surfaces, pipe, staging: Path, out: Path, plan: dict) -> None:
    """The dataset from the staged episodes, built beside them and published to ``out``."""
    with staged_dataset(out, keep_staging=True) as final:
        _write_dataset(config, sim, surfaces, pipe, staging, final)


def _write_dataset(config, sim, surfaces, pipe, staging: Path, final: Path) -> None:
    features = sim_features(pipe.names)
    files = DatasetFiles(final, features, fps=sim.task.control_hz, robot_type="omnidirectional-aerial-vehicle")
    episodes = []
    for i in range(config.episodes):
        table = pq.read_table(_episode_file(staging, i))
        meta = json.loads(table.schema.metadata[b"vicdata"])
        cols = {n: column_matrix(table, n) for n in features}
        files.add_episode(cols, task=f"slide the tool up the wall ({meta['surface']})")
        episodes.append(meta)
    files.finish()
    provenance = {
        "vicdata_version": __version__,
        "format": "vicdata dataset 1",
        "generate": config.identity(),
        "sim": sim.to_dict(),
        "pipeline": pipe.to_dict(),
        "surfaces": [s.spec for s in surfaces],
        "episodes": episodes,
        "splits": make_splits(config.episodes, config.seed),
        "complete": True,
    }
    key = dataset_key(config.identity())
    provenance["key"] = str(key)
    (final / "meta" / "vicdata.json").write_text(json.dumps(provenance, indent=1, sort_keys=True))
    register(key, provenance)          # so that episodes keep their provenance through other tools
