"""``vicdata eval``: any set of controllers on any surfaces, same episodes for all.

Episode e of a surface set gets the seed drawn from (seed, e) and the surface e mod n, for
every controller alike. Jobs (one per controller and surface set, each given its controller and
surfaces by value) run in this process on one thread (``workers=1``), in ``workers`` processes
of one thread each, or as Ray tasks (``executor="ray"``, :mod:`vicdata.executor`); an episode
does not depend on its batch or where it ran, so the numbers do not depend on either. A
controller that crashes is recorded as such (``error``) and the others go on.
"""
from __future__ import annotations

from typing import ClassVar

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from vicdata import documents, outputs
from vicdata.config import COUNT, SEED, SimConfig, check_ranges
from vicdata.data.home import resolve_model
from vicdata.data.publish import staged_dataset, writer_lock
from vicdata.errors import VicdataError
from vicdata.executor import Executor, TaskError, run_tasks
from vicdata.evaluation.metrics import METRICS, episode_metrics
from vicdata.policies.exported import read_export
from vicdata.policies.factory import GRID_LEVELS, expand_policies, parse_policy, resolve_export
from vicdata.policies.lerobot_policy import lerobot_label
from vicdata.surfaces import load_surfaces
from vicdata.sim.table import step_table
from vicdata.sim.batched import run_batch
from vicdata.generate import episode_seed
from tqdm import tqdm
from vicdata.evaluation.report import write_report


@dataclass(frozen=True)
class EvalConfig:
    policies: tuple[str, ...]
    surfaces: tuple[str, ...]
    episodes: int = 4
    seed: int = 0
    workers: int = 1
    sim: dict = field(default_factory=dict)
    executor: str = "local"
    """``local`` or ``ray`` (does not change the numbers)."""
    ray_address: str | None = None
    history_episode: int = 0
    rollouts: bool = True
    """Write the evaluation rollouts as a dataset (``rollouts/``)."""

    ranges: ClassVar[dict[str, str]] = dict(episodes=COUNT, seed=SEED, workers="[1, 1024]",
                                            history_episode="[0, 1000000]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        check_ranges(self, **self.ranges)


def label(policy: str) -> str:
    if policy.startswith("constant:"):
        kl, ka = (float(v) for v in policy.split(":", 1)[1].split(","))
        names = {v: k for k, v in GRID_LEVELS.items()}
        if kl in names and ka in names:
            return f"const {names[kl]} k_l / {names[ka]} k_a"
    if policy.startswith("lerobot:"):
        return lerobot_label(policy[len("lerobot:"):])
    kind, _, rest = policy.partition(":")
    if kind in ("onnx", "c") and rest:
        return f"{kind}:{read_export(resolve_export(rest)).get('name', Path(rest).name)}"
    directory = resolve_model(policy)
    if directory.is_dir():
        return model_label(directory)
    return policy


def model_label(directory: Path) -> str:
    """A model directory's name; a fine-tuned model whose weights equal its parent's (PPO kept
    its start) is labelled as the parent, since that is what it is."""
    try:
        config = documents.load_mapping(directory / "config.json", what="model config")
    except VicdataError:                      # loading the model names what is wrong with it
        return directory.name
    kept = config.get("kept_checkpoint") if isinstance(config.get("kept_checkpoint"), dict) else {}
    same = config.get("same_weights_as_parent", kept.get("phase") == "start" and "parent" in config)
    if same and config.get("parent"):
        return f"{Path(config['parent']).name} (= {directory.name}: PPO kept its start)"
    return directory.name


def family(surfaces: str) -> str:
    return Path(surfaces).stem if Path(surfaces).suffix in (".yaml", ".yml") else surfaces


def check(cfg: EvalConfig, out: Path) -> tuple[list[str], dict]:
    """Every input checked before any rollout: policies, surfaces, episodes, output dir."""

    if cfg.episodes < 1:
        raise VicdataError(f"--episodes {cfg.episodes}: must be >= 1")
    Executor(cfg.executor, cfg.workers, cfg.ray_address)
    if not cfg.policies or not cfg.surfaces:
        raise VicdataError("give at least one --policies and one --surfaces")
    policies = expand_policies(cfg.policies)
    for p in policies:
        if not (p in ("teacher", "handcrafted") or p.startswith(("teacher:", "constant:", "lerobot:", "onnx:", "c:"))
                or resolve_model(p).is_dir()):
            raise VicdataError(f"policy {p!r}: not a model directory or a shipped model's name, 'teacher', 'teacher:KEY=VALUE', "
                               "'constant:KL,KA', 'grid', lerobot:CHECKPOINT_DIR, onnx:EXPORT_DIR or c:EXPORT_DIR")
        parse_policy(p)
    sim = SimConfig.from_dict(cfg.sim)
    families = {}
    for s in cfg.surfaces:
        surfs = load_surfaces(s)
        for surf in surfs:
            surf.check_travel(sim.task.travel)
        families[family(s)] = s
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        probe = out.parent / f".{out.name}.write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as exc:
        raise VicdataError(f"{out}: output directory is not writable ({exc.strerror or exc})") from None
    return policies, families


def evaluate_job(policy_spec: str, policy, surfaces_spec: str, surfaces: list, cfg_dict: dict, nthread: int) -> dict:
    """A unit of work: one controller on one surface set, per-episode metrics and per-step records."""

    cfg = EvalConfig(**{**cfg_dict, "policies": tuple(cfg_dict["policies"]), "surfaces": tuple(cfg_dict["surfaces"])})
    sim = SimConfig.from_dict(cfg.sim)
    picks = [surfaces[e % len(surfaces)] for e in range(cfg.episodes)]
    seeds = [episode_seed(cfg.seed, e) for e in range(cfg.episodes)]
    base = {"policy": label(policy_spec), "policy_spec": policy_spec, "surface_family": family(surfaces_spec)}
    try:
        results = run_batch(picks, seeds, policy, sim, nthread=nthread)
    except Exception as exc:  # noqa: BLE001 - a crashing controller is a result, not the end
        return {"rows": [{**base, "surface": s.name, "episode": e, "seed": seed, "error": f"{type(exc).__name__}: {exc}",
                          **{m: np.nan for m in METRICS}, "unstable": True}
                         for e, (s, seed) in enumerate(zip(picks, seeds))], "steps": {}}
    rows, steps = [], {}
    contact = sim.task.hover_s + sim.task.approach_s
    for e, r in enumerate(results):
        table = step_table(r.steps, sim)
        m = episode_metrics(table, r.steps, r.terminated, sim.task.slide_start_s, contact, sim.task.control_dt,
                            sim.contact.in_contact_gap)
        rows.append({**base, "surface": r.surface.name, "episode": e, "seed": r.seed, "error": "", **m})
        steps[e] = r.steps
    return {"rows": rows, "steps": steps}


def input_paths(cfg: EvalConfig) -> list[str]:
    """What an evaluation reads from files: model and export directories, surface spec files."""
    policies = [p.split(":", 1)[1] if p.startswith(("lerobot:", "onnx:", "c:")) else p
                for p in expand_policies(cfg.policies)]
    return [*policies, *(p for s in cfg.surfaces for p in s.split("+"))]


def evaluate(cfg: EvalConfig, out: str | Path, progress: bool = True, overwrite: bool = False) -> pd.DataFrame:
    """Every controller of ``cfg`` on every surface list; the results directory ``out`` (an
    evaluation vicdata wrote there before is replaced only with ``overwrite``)."""
    with writer_lock(out, "eval"), Executor(cfg.executor, cfg.workers, cfg.ray_address).session():
        return _evaluate(cfg, out, progress, overwrite)


def _evaluate(cfg: EvalConfig, out: str | Path, progress: bool = True, overwrite: bool = False) -> pd.DataFrame:
    out = Path(out)
    outputs.claim(out, "evaluation", overwrite, inputs=input_paths(cfg))
    policies, families = check(cfg, out)
    cfg_dict = asdict(cfg)

    # one worker = one core: the in-process path steps on one thread, W workers are W processes
    jobs = [(p, s, cfg_dict, 1) for p in policies for s in families.values()]
    tasks = [(p, parse_policy(p), s, load_surfaces(s), cfg_dict, 1) for p, s, _, _ in jobs]
    bar = tqdm(total=len(jobs) * cfg.episodes, unit="ep", desc="eval", disable=not progress)
    results = [None] * len(jobs)
    executor = Executor(cfg.executor, cfg.workers, cfg.ray_address)
    try:
        for i, r in run_tasks(evaluate_job, tasks, executor, lambda t: f"{t[0]} on {t[2]}"):
            results[i] = r
            bar.update(cfg.episodes)
    except TaskError as exc:
        raise VicdataError(f"eval: {exc}") from None
    bar.close()
    table = pd.DataFrame([row for r in results for row in r["rows"]])
    cols = ["policy", "surface_family", "surface", "episode", "seed"] + list(METRICS) + ["steps", "error", "policy_spec"]
    table = table[[c for c in cols if c in table.columns]]
    with staged_dataset(out, kind="evaluation") as final:          # the results appear whole, or not at all
        final.mkdir(parents=True)
        table.to_csv(final / "metrics.csv", index=False)
        write_report(table, results, jobs, cfg, final)
        (final / "eval.json").write_text(json.dumps({"config": cfg_dict, "policies": policies, "surfaces": families,
                                                     "sim": SimConfig.from_dict(cfg.sim).to_dict()}, indent=1))
    return table


