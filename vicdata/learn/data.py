"""Training data for students: features from raw signals, teacher actions, episode splits."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from vicdata.config import TaskConfig
from vicdata.data.featurize import episode_signals
from vicdata.data.load import load_dataset
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline, PipelineError
from vicdata.surfaces import load_surfaces


class TrainingDataError(VicdataError):
    """A dataset that cannot train a student (missing features, non-finite values)."""


@dataclass
class Frames:
    x: np.ndarray          # (N, F) features
    y: np.ndarray          # (N, 2) teacher actions
    episode: np.ndarray    # (N,) episode index of each frame
    flat: np.ndarray | None = None
    """(N,) True where the frame's wall is flat (no patch offset or tilt): training-time knowledge
    a loss may use to weight frames (``BCConfig.expectile_flat``), never a student input."""
    rough: np.ndarray | None = None
    """(N,) True where the frame's wall has tilted patches (rock-like ground;
    ``BCConfig.expectile_rough``): training-time knowledge, never a student input."""

    def __post_init__(self):
        if self.flat is None:
            self.flat = np.zeros(len(self.y), dtype=bool)
        if self.rough is None:
            self.rough = np.zeros(len(self.y), dtype=bool)

    def __add__(self, other: "Frames") -> "Frames":
        return Frames(np.concatenate([self.x, other.x]), np.concatenate([self.y, other.y]),
                      np.concatenate([self.episode, other.episode]), np.concatenate([self.flat, other.flat]),
                      np.concatenate([self.rough, other.rough]))


def is_flat(surface) -> bool:
    """A wall with no patch offset or tilt (patches may differ in friction only)."""
    return all(p.offset == 0.0 and p.tilt_deg == 0.0 for p in surface.patches)


def is_rough(surface) -> bool:
    """A wall with at least one tilted patch (rock-like ground; steps have offsets only)."""
    return any(p.tilt_deg != 0.0 for p in surface.patches)


def _wall_kinds(ds) -> dict[str, tuple[bool, bool]]:
    """Surface name -> (flat, rough), for the walls a generated dataset's provenance names ({} if none)."""
    gen = (ds.provenance or {}).get("generate", {})
    if "surfaces" not in gen:
        return {}
    try:
        return {s.name: (is_flat(s), is_rough(s)) for s in load_surfaces(gen["surfaces"])}
    except VicdataError:
        return {}


def slide_start_s(provenance: dict | None) -> float:
    """When a dataset's reference starts to slide [s]: ``task.slide_start_s`` of the simulation it
    was generated in (provenance ``sim.task``), else the config's default (no ``sim``: e.g. flight)."""
    task = (provenance or {}).get("sim", {}).get("task")
    if task is None:
        return TaskConfig().slide_start_s
    timing = {k: task[k] for k in ("hover_s", "approach_s", "settle_s") if k in task}
    return dataclasses.replace(TaskConfig(), **timing).slide_start_s


def _contact_and_time(cols: dict[str, np.ndarray], fps: int) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(len(cols["action"])) / fps
    contact = cols["privileged.in_contact"].reshape(-1).astype(bool) if "privileged.in_contact" in cols \
        else np.ones(len(t), dtype=bool)
    return contact, t


def sliding_mask(cols: dict[str, np.ndarray], slide_start_s: float, fps: int) -> np.ndarray:
    """Frames in contact once sliding: where the friction the teacher sees shows in the F/T."""
    contact, t = _contact_and_time(cols, fps)
    return contact & (t >= slide_start_s)


def observable_mask(cols: dict[str, np.ndarray], slide_start_s: float, fps: int) -> np.ndarray:
    """Frames whose teacher decision a deployable sensor can explain: contact once sliding, and
    free flight (no contact force) at any time. Left out: resting contact before the slide
    starts, where the teacher already sees a friction that no force reveals yet."""
    contact, t = _contact_and_time(cols, fps)
    return ~contact | (t >= slide_start_s)


MASKS = {"sliding": sliding_mask, "observable": observable_mask,
         "all": lambda cols, slide_start_s, fps: np.ones(len(cols["action"]), dtype=bool)}


def frame_mask(cols: dict[str, np.ndarray], frames: str, slide_start_s: float, fps: int) -> np.ndarray:
    """The training frames of one episode under the rule ``frames`` (a key of ``MASKS``)."""
    if frames not in MASKS:
        raise TrainingDataError(f"frames {frames!r}: expected one of {', '.join(MASKS)}")
    return MASKS[frames](cols, slide_start_s, fps)


def load_frames(dataset, pipeline: FeaturePipeline, split: str, frames: str = "observable") -> Frames:
    """Features recomputed from the raw signals with ``pipeline`` (offline), and the teacher's
    actions, for the frames of ``split``."""
    ds = load_dataset(dataset, split=split)
    if "action" not in ds.features:
        raise TrainingDataError(f"{ds.root}: no 'action' (teacher) to clone; available: {sorted(ds.features)}")
    needed = [f"observation.{k}" for k in pipeline.sources]
    lacking = [c for c in needed if c not in ds.features]
    if lacking:
        raise TrainingDataError(f"{ds.root}: features {pipeline.spec['name']} need {lacking}; the dataset has "
                                f"{sorted(c for c in ds.features if c.startswith('observation.'))}")
    slide_start = slide_start_s(ds.provenance)
    xs, ys, es, fs, rs, bad = [], [], [], [], [], []
    kinds = _wall_kinds(ds)
    surface_of = {int(ep["index"]): ep.get("surface") for ep in (ds.provenance or {}).get("episodes", [])}
    for e in ds.episodes:
        cols = ds.episode_frames(e)
        try:
            x = pipeline.transform(episode_signals(cols))
        except PipelineError as exc:
            raise TrainingDataError(str(exc)) from None
        y = cols["action"].astype(np.float64)
        if not (np.isfinite(x).all() and np.isfinite(y).all()):
            bad.append(e)
            continue
        m = frame_mask(cols, frames, slide_start, ds.fps)
        xs.append(x[m]), ys.append(y[m]), es.append(np.full(int(m.sum()), e))
        flat, rough = kinds.get(surface_of.get(int(e)), (False, False))
        fs.append(np.full(int(m.sum()), flat)), rs.append(np.full(int(m.sum()), rough))
    if bad:
        raise TrainingDataError(f"{ds.root}: NaN or inf in the training data of episode(s) {bad}")
    if not xs or sum(len(x) for x in xs) == 0:
        raise TrainingDataError(f"{ds.root}: split {split!r} has no training frames")
    return Frames(np.concatenate(xs), np.concatenate(ys), np.concatenate(es), np.concatenate(fs), np.concatenate(rs))
