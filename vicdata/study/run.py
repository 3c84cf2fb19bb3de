"""The study's claims as one command: ``vicdata study`` (``vicdata eval --study`` is an alias).

Every step writes into ``out/work`` and is skipped when its result is already there, so an
interrupted study resumes; ``out/STUDY.md`` and the figures in ``out/study/`` are rewritten from
the results at the end (:mod:`vicdata.study.report`). The comparisons:

(a) tilt on high-friction patches, learned vs constant (held-out flat walls);
(b) the learned policy vs all nine constant-gain controllers on rock-like walls;
(c) BC vs BC + PPO vs direct RL at an equal budget of simulator steps (every teacher-labelled
    step counts), and the privileged RL teacher beside the handcrafted one: learning curves;
(d) the low-pass ablation: the student trained with and without filtered inputs;
(e) noise-free vs noisy training, evaluated on the flight-like model (lag actuator, rotor
    vibration, F/T bias drift: the model of ``vicdata synth-flights``);
(f) one student trained on all surface families vs one per family;
(g) LeRobot's ACT and diffusion policies trained by ``lerobot-train`` on the MLP's teacher data
    (:mod:`vicdata.study.lerobot_stage`).
"""
from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import pandas as pd

from vicdata import documents, outputs
from vicdata.errors import VicdataError
from vicdata.executor import Executor, TaskError, run_tasks
from vicdata.study.config import FLIGHT_LIKE, HELDOUT, StudyConfig, lowpass_twin, seed_label, twin_label
from vicdata.study.lerobot_stage import (LABELS, LEROBOT_ARGS, return_by_term, seconds_per_update, step_times,
                                        train_all, training_copy)
from vicdata.generate import generate, older_schema, read_recipe
from vicdata.data.home import vicdata_home
from vicdata.evaluation.run import EvalConfig, evaluate
from vicdata.evaluation.selection import CriterionJudge
from vicdata.data.provenance import model_sha256
from vicdata.policies.student import ModelError
import shutil
import tempfile
import torch
from vicdata.learn.bc import BCConfig, train_bc
from vicdata.learn.rl_teacher import TeacherConfig, train_teacher
from vicdata.learn.finetune import FinetuneConfig, direct_rl, finetune

TERM_EPISODES = 4
"""Episodes per held-out suite (its first walls, the evaluation's seeds) of (g)'s return-by-term table."""

VALIDATION = ("val-flat", "val-step", "val-rock")
VALIDATION_EPISODES = 8
"""One episode on each of a validation suite's 8 walls (walls the teacher was tuned on, never held-out ones)."""
from vicdata.study.report import write_study


def model_budget(model: Path) -> dict:
    """Simulator steps behind a model: teacher-labelled (its BC data and DAgger rollouts, the
    parent's for a fine-tuned model) and RL environment steps."""
    config = documents.load_mapping(Path(model) / "config.json", ModelError, "model config")
    labelled = config.get("metrics", {}).get("teacher_labelled_steps")
    if labelled is None and config.get("parent"):
        parent = Path(config["parent"])
        labelled = model_budget(parent)["labelled"] if (parent / "config.json").is_file() else None
    rl = int(config["finetune"]["steps"]) if "finetune" in config else 0
    if config.get("finetune", {}).get("from_scratch"):
        labelled = 0
    return {"labelled": labelled, "rl_steps": rl}


def equal_budget(cfg: StudyConfig, bc_all: Path) -> dict:
    """The budgets of (c) in simulator steps: BC is its teacher-labelled steps; BC + PPO adds
    ``ppo_steps``; direct RL gets the same total as RL steps."""
    labelled = model_budget(bc_all)["labelled"] or 0
    return {"BC": {"labelled": labelled, "rl_steps": 0},
            "BC + PPO": {"labelled": labelled, "rl_steps": cfg.ppo_steps},
            "direct RL": {"labelled": 0, "rl_steps": labelled + cfg.ppo_steps}}


def finetuned_label(model: Path) -> str:
    """'BC + PPO', or what it is when PPO kept its start (the weights are the BC parent's)."""
    try:
        config = documents.load_mapping(Path(model) / "config.json", ModelError, "model config")
    except ModelError:
        return "BC + PPO"
    return "BC + PPO (kept its start: = its BC parent)" if config.get("same_weights_as_parent") else "BC + PPO"


class Study:
    def __init__(self, cfg: StudyConfig, out: str | Path, progress: bool = True):
        self.cfg, self.out, self.progress = cfg, Path(out), progress
        self.work = self.out / "work"
        self.figs = self.out / "study"
        self.log: list[str] = []

    # -- steps ---------------------------------------------------------------------------
    def say(self, text: str) -> None:
        self.log.append(text)
        print(f"[study] {text}", flush=True)

    def dataset(self, recipe: str) -> str:
        """A catalogue dataset, generated from its recipe unless it already is."""

        path = vicdata_home() / "datasets" / recipe
        config = dataclasses.replace(read_recipe(recipe), workers=self.cfg.workers, executor=self.cfg.executor,
                                     ray_address=self.cfg.ray_address)
        if older_schema(path, config):     # the same episodes and signals; the study reads no derived column
            self.say(f"dataset {recipe}: {path} (reused as an older vicdata wrote it: the same episodes and "
                     "signals, without observation.environment_state, which the study does not read)")
            return str(path)
        t0 = time.perf_counter()
        generate(config, path, resume=True, progress=self.progress)      # an interrupted study completes its datasets
        self.say(f"dataset {recipe}: {path} ({time.perf_counter() - t0:.0f} s)")
        return str(path)

    def train(self, jobs: dict[str, tuple]) -> dict[str, Path]:
        """Train the models named in ``jobs`` that are not cached yet, ``workers`` at a time
        (one process or Ray task and one torch thread each); ``jobs[name] = (kind, *args)`` with
        kind ``bc`` (dataset, features, dagger rounds), ``rl`` (parent model, from scratch) or
        ``teacher`` (RL steps). Training runs on this machine under every executor (it reads the
        datasets and parent models written here); a job returns its model directory's files,
        which this process moves into place only when complete."""
        paths = {name: self.work / "models" / name for name in jobs}
        keys = {n: _job_key(self.cfg, jobs[n]) for n in jobs}
        todo = [n for n in jobs if not _same_model(paths[n], keys[n])]
        reused = [n for n in jobs if n not in todo]
        if reused:
            self.say(f"models reused from {self.work / 'models'} (trained by an earlier run): "
                     + ", ".join(f"{n}{_stage_time(paths[n])}" for n in reused))
        tasks = [(self.cfg, jobs[n], n) for n in todo]
        try:
            # always on this machine: training reads the datasets and parent models written here
            local = Executor("local", max(1, min(self.cfg.workers, len(todo))))
            for i, (files, seconds) in run_tasks(_train_job, tasks, local, lambda t: f"training {t[2]}"):
                _write_model(paths[todo[i]], {**files, STAGE: json.dumps({"seconds": round(seconds, 1),
                                                                           "job": keys[todo[i]]}).encode()})
                self.say(f"{_describe(jobs[todo[i]])} {todo[i]}: {seconds:.0f} s")
        except TaskError as exc:
            raise VicdataError(f"study: {exc} (finished models are kept in {self.work / 'models'}; rerun to resume)") from None
        return paths

    def executor(self) -> Executor:
        """Where the study's datasets and evaluations run."""
        return Executor(self.cfg.executor, self.cfg.workers, self.cfg.ray_address)

    def evaluate(self, name: str, policies: list[str], sim: dict | None = None, surfaces=HELDOUT,
                 episodes: int | None = None) -> pd.DataFrame:

        out = self.work / "eval" / name
        cfg = EvalConfig(policies=tuple(policies), surfaces=tuple(surfaces),
                         episodes=self.cfg.episodes if episodes is None else episodes,
                         seed=self.cfg.seed, workers=self.cfg.workers, sim=sim or {}, rollouts=False,
                         executor=self.cfg.executor, ray_address=self.cfg.ray_address)
        if _same_evaluation(out, cfg):
            self.say(f"evaluation {name} reused from {out}{_stage_time(out)} (the same controllers, suites, "
                     "episodes, seed and sim)")
        else:
            t0 = time.perf_counter()
            evaluate(cfg, out, progress=self.progress, overwrite=True)     # its own earlier attempt
            (out / STAGE).write_text(json.dumps({"seconds": round(time.perf_counter() - t0, 1),
                                                 "weights": _weights(cfg.policies)}))
            self.say(f"evaluation {name}: {out} ({time.perf_counter() - t0:.0f} s)")
        return pd.read_csv(out / "metrics.csv", keep_default_na=False, na_values=[""])

    def lerobot(self, data_all: str) -> dict[str, tuple[Path, float]]:
        """(g)'s LeRobot policies: the training copy, then ``lerobot-train`` for each type."""
        cfg = self.cfg
        # absolute: the checkpoints' train_config.json names it, and vicdata finds the pipeline there
        copy = (self.work / "lerobot" / f"{Path(data_all).name}-{cfg.lerobot_features}-slim").resolve()
        t0 = time.perf_counter()
        training_copy(data_all, cfg.lerobot_features, copy)
        self.say(f"LeRobot training copy: {copy} ({time.perf_counter() - t0:.0f} s)")
        return train_all(cfg.lerobot_policies, copy, copy.parent, cfg.lerobot_steps,
                         cfg.lerobot_batch_size, cfg.seed, cfg.workers, self.say)

    def lerobot_figures(self, lerobot: dict, mlps: dict) -> dict:
        """Per (g) controller: training wall time [s] and per-step inference time (measured now)."""
        info = {}
        for kind, (ckpt, seconds) in lerobot.items():
            info[LABELS[kind]] = {"train_s": seconds, "step": step_times(f"lerobot:{ckpt}"),
                                  "args": LEROBOT_ARGS[kind],
                                  "update_s": seconds_per_update(self.work / "lerobot" / f"{kind}.log")}
        for label, model in mlps.items():
            try:
                seconds = float(documents.load_mapping(Path(model) / STAGE)["seconds"])
            except (VicdataError, KeyError, TypeError, ValueError):
                seconds = None                   # trained by a vicdata that did not record it
            info[label] = {"train_s": seconds, "step": step_times(str(model))}
        specs = {**{LABELS[k]: f"lerobot:{c}" for k, (c, _) in lerobot.items()}, "BC": str(mlps["BC"]),
                 "teacher": "teacher"}
        t0 = time.perf_counter()
        info["_terms"] = {"episodes": TERM_EPISODES,
                          "by": return_by_term(specs, HELDOUT, TERM_EPISODES, self.cfg.seed)}
        self.say(f"return by reward term, {TERM_EPISODES} episodes per suite: {time.perf_counter() - t0:.0f} s")
        self.say("per-step inference [ms, mean / p99 / max]: " + "; ".join(
            f"{k} {v['step']['mean_ms']:.2f} / {v['step']['p99_ms']:.2f} / {v['step']['max_ms']:.2f}"
            for k, v in info.items() if not k.startswith("_")))
        return info

    # -- the whole study -----------------------------------------------------------------
    def run(self) -> Path:
        cfg = self.cfg
        t0 = time.perf_counter()
        with self.executor().session():            # one Ray session for every stage
            return self._run(cfg, t0)

    def _run(self, cfg: StudyConfig, t0: float) -> Path:
        outputs.claim(self.out, "study", continues=True)     # a rerun carries on in its own study
        self.work.mkdir(parents=True, exist_ok=True)
        outputs.mark(self.out, "study", files=["STUDY.md", "study.json", "study", "work"])
        self.figs.mkdir(parents=True, exist_ok=True)
        (self.out / "study.json").write_text(json.dumps(dataclasses.asdict(cfg), indent=1))
        data_all = self.dataset(cfg.all_dataset)
        fams = {f: self.dataset(d) for f, d in cfg.family_datasets.items()}
        data_noisy = self.dataset(cfg.noisy_dataset)
        # every student is trained the same way (BC + cfg.dagger DAgger rounds) except the
        # plain-BC row; the models train workers-at-a-time, then the two RL runs
        bc = self.train({"bc-all": ("bc", data_all, cfg.features, cfg.dagger),
                         **{f"bc-all-s{seed}": ("bc", data_all, cfg.features, cfg.dagger, seed) for seed in cfg.bc_seeds},
                         "bc-all-nodagger": ("bc", data_all, cfg.features, 0),
                         "bc-all-twin": ("bc", data_all, lowpass_twin(cfg.features), cfg.dagger),
                         "bc-all-noisy": ("bc", data_noisy, cfg.features, cfg.dagger),
                         **{f"bc-{f}": ("bc", d, cfg.features, cfg.dagger) for f, d in fams.items()}})
        budget = equal_budget(cfg, bc["bc-all"])
        rl = self.train({**({} if cfg.shipped else {"ppo-all": ("rl", str(bc["bc-all"]), False, cfg.ppo_steps)}),
                         "rl-scratch": ("rl", str(bc["bc-all"]), True, budget["direct RL"]["rl_steps"]),
                         **({"rl-teacher": ("teacher", cfg.rl_teacher_steps)} if cfg.rl_teacher_steps else {})})
        bc_all, twin, noisy, plain = bc["bc-all"], bc["bc-all-twin"], bc["bc-all-noisy"], bc["bc-all-nodagger"]
        lerobot = self.lerobot(data_all) if cfg.lerobot_policies else {}
        fam = {f: bc[f"bc-{f}"] for f in fams}
        ppo_all = Path(cfg.shipped) if cfg.shipped else rl["ppo-all"]
        scratch = rl["rl-scratch"]
        rl_teacher = [str(rl["rl-teacher"])] if "rl-teacher" in rl else []
        names = {str(ppo_all): finetuned_label(ppo_all), str(bc_all): "BC", str(scratch): "direct RL",
                 **{p: "RL teacher" for p in rl_teacher},
                 str(plain): "BC, no DAgger", str(twin): twin_label(cfg), str(noisy): "BC, noisy training",
                 **{str(p): f"BC, {f} only" for f, p in fam.items()},
                 **{str(bc[f"bc-all-s{seed}"]): seed_label(seed) for seed in cfg.bc_seeds}}
        main = self.evaluate("heldout", ["grid", "teacher", "teacher:reactive", str(ppo_all), str(bc_all), str(plain), str(scratch),
                                         str(twin)]
                             + [str(p) for p in fam.values()] + rl_teacher
                             + [str(bc[f"bc-all-s{seed}"]) for seed in cfg.bc_seeds])
        flight = self.evaluate("heldout-flight-like", [str(bc_all), str(noisy), str(twin), "constant:0,0.5"],
                               sim=FLIGHT_LIKE)
        # the RL teacher against the handcrafted one where the choice of teacher is made: the validation walls
        validation = self.evaluate("validation-teachers", ["teacher"] + rl_teacher, surfaces=VALIDATION,
                                   episodes=VALIDATION_EPISODES) if rl_teacher else None
        # (g): its own evaluation of the same episodes (seeds depend on suite and episode only), paired with main
        lerobot_eval = self.evaluate("heldout-lerobot", [f"lerobot:{c}" for c, _ in lerobot.values()]) \
            if lerobot else None
        names.update({f"lerobot:{c}": LABELS[k] for k, (c, _) in lerobot.items()})
        lerobot_info = self.lerobot_figures(lerobot, {"BC": bc_all, "BC, no DAgger": plain}) if lerobot else None
        for t in (main, flight) + tuple(x for x in (validation, lerobot_eval) if x is not None):
            t["controller"] = [names.get(s, p) for s, p in zip(t["policy_spec"], t["policy"])]
        curves = {label: pd.read_csv(d / "learning_curve.csv") for label, d in
                  ((finetuned_label(ppo_all), ppo_all), ("direct RL", scratch),
                   *((("RL teacher", rl["rl-teacher"]),) if rl_teacher else ()))
                  if (d / "learning_curve.csv").is_file()}
        if cfg.shipped:
            budget["BC + PPO"] = model_budget(ppo_all)
        if rl_teacher:
            budget["RL teacher"] = {"labelled": 0, "rl_steps": cfg.rl_teacher_steps}
        text = write_study(main, flight, curves, cfg, self.figs, self.out, budget=budget,
                           minutes=(time.perf_counter() - t0) / 60, log=self.log, validation=validation,
                           lerobot=(lerobot_eval, lerobot_info) if lerobot else None)
        (self.out / "STUDY.md").write_text(text)
        self.say(f"wrote {self.out / 'STUDY.md'} and {self.figs}/ in {(time.perf_counter() - t0) / 60:.1f} min")
        return self.out / "STUDY.md"


def _describe(job: tuple) -> str:
    if job[0] == "bc":
        seed = f", seed {job[4]}" if len(job) > 4 else ""
        return f"BC{f' + DAgger {job[3]}' if job[3] else ''} ({job[2]}{seed}) on {Path(job[1]).name}:"
    if job[0] == "teacher":
        return f"RL teacher ({job[1]} RL steps, privileged inputs):"
    return f"{'direct RL' if job[2] else 'BC + PPO'} ({job[3]} RL steps) from {Path(job[1]).name}:"


STAGE = "study_stage.json"
"""Written beside a stage's result: its wall time, reported again when a later run reuses it."""


def _job_key(cfg: StudyConfig, job: tuple) -> dict:
    """What a training stage was asked, as JSON data: the job and the whole config it trains with
    (:func:`_job_config`), so a model is reused only when an earlier run trained it the same way (a
    changed recipe, seed or fine-tuning setting retrains)."""
    config, extra = _job_config(cfg, job)
    return json.loads(json.dumps({"job": list(job), "config": dataclasses.asdict(config), **extra},
                                 default=str))


def _same_model(path: Path, key: dict) -> bool:
    """Whether ``path`` holds a model an earlier run trained for ``key`` (models from before the
    key was recorded are trained again)."""
    if not (path / "model.safetensors").is_file():
        return False
    try:
        return documents.load_mapping(path / STAGE).get("job") == key
    except VicdataError:
        return False


def _stage_time(path: Path) -> str:
    try:
        return f" ({float(documents.load_mapping(Path(path) / STAGE)['seconds']):.0f} s)"
    except (VicdataError, KeyError, TypeError, ValueError):
        return ""


def _weights(policies) -> dict[str, str]:
    """SHA-256 of every model a list of policy strings names (a model directory or ``lerobot:DIR``)."""

    out = {}
    for spec in policies:
        path = Path(spec[len("lerobot:"):] if spec.startswith("lerobot:") else spec)
        if path.is_dir():
            out[spec] = model_sha256(path)
    return out


def _same_evaluation(out: Path, cfg) -> bool:
    """Whether ``out`` holds a finished evaluation of what ``cfg`` asks (how it ran aside), of
    the same model weights where the run recorded them (a model retrained under the same path
    is evaluated again; an evaluation from before weights were recorded is taken as it is)."""
    try:
        done = documents.load_mapping(out / "eval.json")["config"]
    except (VicdataError, KeyError):
        return False
    if not isinstance(done, dict):
        return False
    try:
        recorded = documents.load_mapping(out / STAGE).get("weights")
    except VicdataError:
        recorded = None
    if recorded is not None and recorded != _weights(cfg.policies):
        return False
    want = json.loads(json.dumps(dataclasses.asdict(cfg)))          # tuples as the JSON lists they were saved as
    return (out / "metrics.csv").is_file() and all(done.get(k) == want[k]
                                                   for k in ("policies", "surfaces", "episodes", "seed", "sim"))


def _write_model(path: Path, files: dict[str, bytes]) -> None:
    """A model directory from its files, moved into place only when complete."""

    tmp = path.with_name(f".{path.name}.partial")
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir(parents=True)
    for name, data in files.items():
        (tmp / name).write_bytes(data)
    shutil.rmtree(path, ignore_errors=True)
    tmp.rename(path)


def _train_job(cfg: StudyConfig, job: tuple, name: str) -> tuple[dict[str, bytes], float]:
    """A unit of work (in process, a worker process or a Ray task): one study model, trained in
    a scratch directory; returns its files and its wall time [s]."""


    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    t0 = time.perf_counter()
    try:
        with tempfile.TemporaryDirectory() as tmp:
            out = str(Path(tmp) / name)
            _train(cfg, job, out)
            files = {p.name: p.read_bytes() for p in Path(out).iterdir() if p.is_file()}
    finally:
        torch.set_num_threads(threads)
    return files, time.perf_counter() - t0


def _job_config(cfg: StudyConfig, job: tuple):
    """The config a study job trains with (``BCConfig``, ``TeacherConfig`` or ``FinetuneConfig``)
    and the run settings beside it: the one place a stage's settings come from."""
    if job[0] == "bc":
        _, dataset, features, rounds, *seed = job
        return BCConfig(dataset=dataset, features=features, seed=seed[0] if seed else cfg.seed, epochs=cfg.bc_epochs,
                        hidden=tuple(cfg.bc_hidden),
                        k_l_inputs=tuple(cfg.bc_k_l_inputs) if cfg.bc_k_l_inputs else None,
                        batch_size=cfg.bc_batch_size, patience=cfg.bc_patience, loss=cfg.bc_loss,
                        expectile=tuple(cfg.bc_expectile),
                        expectile_flat=tuple(cfg.bc_expectile_flat) if cfg.bc_expectile_flat else None,
                        expectile_rough=tuple(cfg.bc_expectile_rough) if cfg.bc_expectile_rough else None,
                        flat_weight=cfg.bc_flat_weight, dagger=rounds,
                        dagger_episodes=cfg.dagger_episodes, dagger_rollout=cfg.dagger_rollout), {}
    if job[0] == "teacher":
        return (TeacherConfig(surfaces=cfg.ppo_surfaces, steps=job[1], seed=cfg.seed),
                {"eval_every": cfg.eval_every, "eval_episodes": cfg.curve_episodes})
    _, parent, scratch, steps = job
    # about the same number of learning-curve points for every budget
    every = max(cfg.eval_every, steps // max(1, cfg.ppo_steps // cfg.eval_every)) if cfg.eval_every else 0
    ft = FinetuneConfig(policy=parent, surfaces=cfg.ppo_surfaces, steps=steps, seed=cfg.seed,
                        select_surfaces=cfg.select_surfaces)
    return (direct_rl(ft) if scratch else ft), {"eval_every": every, "eval_episodes": cfg.curve_episodes}


def _train(cfg: StudyConfig, job: tuple, out: str) -> None:
    config, extra = _job_config(cfg, job)
    if job[0] == "bc":
        train_bc(config, out, progress=False)
    elif job[0] == "teacher":
        train_teacher(config, out, progress=False, **extra)
    else:
        finetune(config, out, progress=False, judge_factory=CriterionJudge.factory(), **extra)


def run_study(cfg: StudyConfig, out: str | Path, progress: bool = True) -> Path:
    if cfg.episodes < 1:
        raise VicdataError(f"--episodes {cfg.episodes}: must be >= 1")
    return Study(cfg, out, progress).run()
