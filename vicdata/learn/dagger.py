"""DAgger: roll the student out in simulation, label the states it visits with the teacher,
aggregate, refit — K rounds, reporting the student-teacher action gap on the student's own
states each round (before that round's refit).

The teacher, the surfaces and the simulation are the dataset's own (``meta/vicdata.json``
``generate``): the labels DAgger adds are the ones the dataset's teacher gives in the task it
was recorded in. A dataset that does not say which, or names one vicdata cannot build, is
refused before any training (:func:`rollout_setup`).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vicdata.config import SimConfig
from vicdata.data.home import resolve_model
from vicdata.errors import VicdataError
from vicdata.executor import Executor, TaskError, run_tasks
from vicdata.learn.data import Frames, frame_mask, is_flat, is_rough
from vicdata.learn.fit import fit
from vicdata.policies.student import Student
from vicdata.policies.base import Policy
from vicdata.sim.batched import default_record, run_batch
from vicdata.surfaces import load_surfaces
from vicdata.policies.factory import teacher_policy
from vicdata.data.provenance import model_sha256
from vicdata.policies.teacher import HandcraftedTeacher


@dataclass(frozen=True)
class RolloutSetup:
    """What DAgger's rollouts run in, from the dataset's provenance."""

    teacher: Policy
    """The policy that labelled the dataset."""
    surfaces: list
    """The walls the dataset was generated on (round k's episode i: wall (k n + i) mod len)."""
    sim: SimConfig


def _refuse(root, field: str, why: str) -> VicdataError:
    return VicdataError(f"{root}: meta/vicdata.json {field} {why}; DAgger labels with the teacher of the data "
                        "in its own task (regenerate the dataset with vicdata generate)")


def dataset_teacher(prov: dict | None, root) -> Policy:
    """The teacher that labelled a dataset, from its provenance (``generate.teacher``, and for the
    handcrafted teacher the rule's ``generate.teacher_params``): DAgger must ask the same one."""

    gen = (prov or {}).get("generate") or {}
    name = gen.get("teacher")
    if not isinstance(name, str):
        raise _refuse(root, "generate.teacher", "is missing" if name is None else f"is not a policy string: {name!r}")
    if name == "handcrafted":
        return _handcrafted(gen.get("teacher_params"), root)
    if not name.startswith("constant:") and not resolve_model(name).is_dir():
        raise _refuse(root, "generate.teacher", f"{name!r} is not here (a model directory) or not a teacher "
                      "vicdata can build ('handcrafted', 'constant:KL,KA' or a model directory)")
    if "teacher_sha256" in gen:
        if model_sha256(resolve_model(name)) != gen["teacher_sha256"]:
            raise _refuse(root, "generate.teacher_sha256", f"differs from {name}'s weights now: not the model "
                          "that labelled the data")
    try:
        return teacher_policy(name)
    except VicdataError as exc:
        raise _refuse(root, "generate.teacher", f"{name!r} cannot be built ({exc})") from None


def _handcrafted(params: dict | None, root):
    """The handcrafted teacher with the rule's parameters the dataset records (absent in older
    datasets: the current rule)."""

    if params is None:
        return HandcraftedTeacher()
    current = HandcraftedTeacher().params()
    unknown = sorted(set(params) - set(current))
    if unknown:
        raise _refuse(root, "generate.teacher_params", f"has {unknown[0]!r}, not a parameter of this vicdata's "
                      "handcrafted teacher")
    return HandcraftedTeacher(**{k: tuple(v) if isinstance(v, list) else v for k, v in params.items()})


def dataset_surfaces(prov: dict | None, root) -> list:
    """The walls a dataset was generated on (``generate.surfaces``, a suite or spec file)."""
    name = ((prov or {}).get("generate") or {}).get("surfaces")
    if not isinstance(name, str):
        raise _refuse(root, "generate.surfaces", "is missing" if name is None else f"is not a suite or file: {name!r}")
    try:
        return load_surfaces(name)
    except VicdataError as exc:
        raise _refuse(root, "generate.surfaces", f"{name!r} cannot be loaded ({exc})") from None


def rollout_setup(ds) -> RolloutSetup:
    """Teacher, surfaces and simulation of DAgger's rollouts, from the dataset ``ds``'s provenance;
    a one-line error naming the dataset and the field where one is missing or cannot be built."""
    prov = ds.provenance or {}
    teacher = dataset_teacher(prov, ds.root)
    surfaces = dataset_surfaces(prov, ds.root)
    try:
        sim = SimConfig.from_dict(prov["generate"].get("sim", {}))
    except VicdataError as exc:
        raise _refuse(ds.root, "generate.sim", f"is not this vicdata's simulation config ({exc})") from None
    return RolloutSetup(teacher, surfaces, sim)


def student_rollouts(student, surfaces, seeds, sim: SimConfig, frames: str, teacher,
                     executor: Executor = Executor(), rollout: str = "deployed") -> tuple[Frames, int]:
    """The student in the loop; each step records its features and ``teacher``'s label. Returns
    the kept frames and the number of control steps the teacher labelled (all of them, kept or
    not: what a budget counts). In this process the episodes step as one batch; with workers or
    on Ray (``executor``) they are split into one unit of work per worker (each given the student
    and teacher by value), and the frames are put back in episode order."""
    n = len(surfaces)
    parts = executor.workers if executor.parallel else 1
    bounds = [(n * k) // parts for k in range(parts + 1)]
    tasks = [(student, teacher, surfaces[a:b], seeds[a:b], a, sim, frames, rollout)
             for a, b in zip(bounds, bounds[1:]) if b > a]
    out = [None] * len(tasks)
    try:
        for i, res in run_tasks(_label_episodes, tasks, executor,
                                lambda t: f"DAgger rollouts {t[4]}-{t[4] + len(t[2]) - 1}"):
            out[i] = res
    except TaskError as exc:
        raise VicdataError(str(exc)) from None
    frames_, labelled = out[0]
    for more, count in out[1:]:
        frames_, labelled = frames_ + more, labelled + count
    return frames_, labelled


def _label_episodes(student, teacher, surfaces, seeds, offset: int, sim: SimConfig, frames: str,
                    rollout: str = "deployed") -> tuple[Frames, int]:
    """A unit of work: episodes ``offset ...`` of a DAgger round, labelled by the teacher; the
    student executes its deployed command or its raw output (``BCConfig.dagger_rollout``)."""
    last = {}

    class Recording:
        """The student as deployed (its output low-pass included) or its raw network output
        (``rollout``), keeping the features it acted on for the record below."""
        name = student.name

        def act(self, obs):
            if rollout == "raw":
                last["features"] = student.features(obs)
                return student.predict(last["features"])
            gains, last["features"] = student.step(obs)
            return gains

    def record(batch, obs, action, terms):
        row = default_record(batch, obs, action, terms)
        row["features"] = last["features"]
        row["teacher"] = teacher.act(obs)
        return row

    results = run_batch(surfaces, seeds, Recording(), sim, record=record)
    xs, ys, es, fs, rs = [], [], [], [], []
    slide = sim.task.slide_start_s
    for i, r in enumerate(results):
        cols = {"action": r.steps["teacher"], "privileged.in_contact": r.steps["privileged_in_contact"]}
        m = frame_mask(cols, frames, slide, sim.task.control_hz)
        xs.append(r.steps["features"][m]), ys.append(r.steps["teacher"][m])
        es.append(np.full(int(m.sum()), -1 - offset - i))
        fs.append(np.full(int(m.sum()), is_flat(surfaces[i])))
        rs.append(np.full(int(m.sum()), is_rough(surfaces[i])))
    return (Frames(np.concatenate(xs), np.concatenate(ys), np.concatenate(es), np.concatenate(fs), np.concatenate(rs)),
            int(sum(r.length for r in results)))


def dagger(student, train: Frames, val: Frames, cfg, setup: RolloutSetup, progress: bool = True):
    """``cfg.dagger`` rounds from ``student`` (fitted to ``train``): roll out, label with
    ``setup.teacher``, aggregate into ``train``, refit (:func:`vicdata.learn.fit.fit`, seed
    ``cfg.seed + k``). Returns the last student, the aggregated frames and one record per round."""
    teacher, surfaces, sim = setup.teacher, setup.surfaces, setup.sim
    rounds = []
    for k in range(1, cfg.dagger + 1):
        seeds = [int(np.random.SeedSequence([cfg.seed, 0xDA66E5, k, i]).generate_state(1)[0])
                 for i in range(cfg.dagger_episodes)]
        picks = [surfaces[(k * cfg.dagger_episodes + i) % len(surfaces)] for i in range(cfg.dagger_episodes)]
        visited, labelled = student_rollouts(student, picks, seeds, sim, cfg.frames, teacher,
                                             Executor(cfg.executor, cfg.workers, cfg.ray_address), cfg.dagger_rollout)
        gap = float(np.abs(student.predict(visited.x) - visited.y).mean())
        train = train + visited
        module, _ = fit(train, val, dataclasses.replace(cfg, seed=cfg.seed + k), progress,
                        getattr(student.module, "towers", None))
        student = Student(module, student.pipeline, student.config)
        rounds.append({"round": k, "action_gap": gap, "frames": len(visited.y), "labelled_steps": labelled,
                       "aggregated": len(train.y)})
    return student, train, rounds
