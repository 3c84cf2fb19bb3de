"""DAgger: roll the student out in simulation, label the states it visits with the teacher,
aggregate, refit — K rounds, reporting the student-teacher action gap on the student's own
states each round (before that round's refit)."""
from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from vicdata.config import SimConfig
from vicdata.errors import VicdataError
from vicdata.executor import Executor, TaskError, run_tasks
from vicdata.learn.data import Frames, frame_mask
from vicdata.policies.teacher import HandcraftedTeacher
from vicdata.sim.batched import default_record, run_batch
from vicdata.surfaces import load_surfaces


def dataset_teacher(prov: dict, root) -> object:
    """The teacher that labelled a dataset, from its provenance (``generate.teacher``): DAgger
    must ask the same one."""
    from vicdata.policies import parse_policy

    name = (prov or {}).get("generate", {}).get("teacher")
    if name is None:
        raise VicdataError(f"{root}: meta/vicdata.json names no teacher (generate.teacher), so DAgger cannot "
                           "label with the teacher of the data; regenerate it with vicdata generate")
    if name != "handcrafted" and not name.startswith("constant:") and not Path(name).is_dir():
        raise VicdataError(f"{root}: its teacher {name!r} is not here (a model directory); DAgger needs it")
    return parse_policy("teacher" if name == "handcrafted" else name)


def student_rollouts(student, surfaces, seeds, sim: SimConfig, frames: str = "observable",
                     teacher=None, executor: Executor = Executor()) -> tuple[Frames, int]:
    """The student in the loop; each step records its features and the teacher's label
    (``teacher``: default the handcrafted one). Returns the kept frames and the number of control
    steps the teacher labelled (all of them, kept or not: what a budget counts). In this process
    the episodes step as one batch; with workers or on Ray (``executor``) they are split into one
    unit of work per worker (each given the student and teacher by value), and the frames are
    put back in episode order."""
    teacher = teacher or HandcraftedTeacher()
    n = len(surfaces)
    parts = executor.workers if executor.parallel else 1
    bounds = [(n * k) // parts for k in range(parts + 1)]
    tasks = [(student, teacher, surfaces[a:b], seeds[a:b], a, sim, frames) for a, b in zip(bounds, bounds[1:]) if b > a]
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


def _label_episodes(student, teacher, surfaces, seeds, offset: int, sim: SimConfig, frames: str) -> tuple[Frames, int]:
    """A unit of work: episodes ``offset ...`` of a DAgger round, labelled by the teacher."""
    last = {}

    class Recording:
        """The student, keeping the features it acted on for the record below."""
        name = student.name

        def act(self, obs):
            last["features"] = student.features(obs)
            return student.predict(last["features"])

    def record(batch, obs, action, terms):
        row = default_record(batch, obs, action, terms)
        row["features"] = last["features"]
        row["teacher"] = teacher.act(obs)
        return row

    results = run_batch(surfaces, seeds, Recording(), sim, record=record)
    from vicdata.learn.data import is_flat

    xs, ys, es, fs = [], [], [], []
    slide = sim.task.slide_start_s
    for i, r in enumerate(results):
        cols = {"action": r.steps["teacher"], "privileged.in_contact": r.steps["privileged_in_contact"]}
        m = frame_mask(cols, frames, slide, sim.task.control_hz)
        xs.append(r.steps["features"][m]), ys.append(r.steps["teacher"][m])
        es.append(np.full(int(m.sum()), -1 - offset - i))
        fs.append(np.full(int(m.sum()), is_flat(surfaces[i])))
    return (Frames(np.concatenate(xs), np.concatenate(ys), np.concatenate(es), np.concatenate(fs)),
            int(sum(r.length for r in results)))


def dagger(student, train: Frames, val: Frames, cfg, ds, progress: bool = True):
    from vicdata.learn.bc import fit
    from vicdata.learn.student import Student

    prov = ds.provenance or {}
    teacher = dataset_teacher(prov, ds.root)
    gen = prov.get("generate", {})
    sim = SimConfig.from_dict(gen.get("sim", {}))
    surfaces = load_surfaces(gen["surfaces"])
    rounds = []
    for k in range(1, cfg.dagger + 1):
        seeds = [int(np.random.SeedSequence([cfg.seed, 0xDA66E5, k, i]).generate_state(1)[0])
                 for i in range(cfg.dagger_episodes)]
        picks = [surfaces[(k * cfg.dagger_episodes + i) % len(surfaces)] for i in range(cfg.dagger_episodes)]
        visited, labelled = student_rollouts(student, picks, seeds, sim, cfg.frames, teacher,
                                             Executor(cfg.executor, cfg.workers, cfg.ray_address))
        gap = float(np.abs(student.predict(visited.x) - visited.y).mean())
        train = train + visited
        module, _ = fit(train, val, dataclasses.replace(cfg, seed=cfg.seed + k), progress)
        student = Student(module, student.pipeline, student.config)
        rounds.append({"round": k, "action_gap": gap, "frames": len(visited.y), "labelled_steps": labelled,
                       "aggregated": len(train.y)})
    return student, train, rounds
