"""``vicdata train-bc``: behaviour cloning of the teacher, MLP or ridge baseline.

Loss (``BCConfig.loss``) to the teacher's action: squared error (``mse``, the default),
absolute error (``l1``) or the expectile loss (a tau per gain, optionally another on frames of
flat walls); the fitting itself is :mod:`vicdata.learn.fit`, shared with DAgger. Inputs
normalised by the training split's statistics (stored in the model), train/validation split by
episode, early stopping on the validation loss, optional DAgger rounds, a learning-curve plot
and ``metrics.json`` (losses, R² per action dimension).
"""
from __future__ import annotations

from typing import ClassVar

import dataclasses
import json
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vicdata import outputs
from vicdata.version import __version__
from vicdata.config import COUNT, SEED, ConfigError, check_ranges
from vicdata.data.publish import staged_dataset
from vicdata.errors import VicdataError
from vicdata.features.pipeline import FeaturePipeline
from vicdata.learn.data import load_frames
from vicdata.learn.fit import LOSSES, fit
from vicdata.policies.student import Student
from vicdata.executor import Executor
from vicdata.data.load import load_dataset
from vicdata.learn.dagger import dagger, rollout_setup
import pandas as pd
from vicdata.plotting import plot_learning_curve


@dataclass(frozen=True)
class BCConfig:
    """What ``vicdata train-bc`` trains."""

    dataset: str
    features: str = "paper6"
    model: str = "mlp"
    """``mlp`` (the study's student) or ``sklearn-ridge`` (the linear baseline)."""
    hidden: tuple[int, ...] = (32, 32, 32)
    """The MLP's hidden layer widths (the study's student: three of 32); with ``k_l_inputs``, the
    widths of the whole network, half of each per gain's tower."""
    k_l_inputs: tuple[str, ...] | None = None
    """Names of the features the k_l output reads: the MLP becomes one tower per gain (see
    :class:`vicdata.policies.student.MLP`), k_l's reading only these, k_a's every feature. None:
    one network reading every feature for both gains."""
    epochs: int = 200
    lr: float = 3e-3
    loss: str = "mse"
    """``mse`` (the conditional mean of the teacher's gains) or ``l1`` (their
    conditional median: where the inputs cannot tell two situations apart, e.g. a flat wall
    from uneven ground, the median keeps the gain the majority of them wants instead of
    averaging them); ``expectile``: the asymmetric square (weight 2 tau on an under-prediction,
    2 (1 - tau) on an over-prediction, per gain; tau 0.5 is MSE) with ``expectile`` giving tau
    for (k_l, k_a). tau > 0.5 on k_l leans the student to the upper side of what the teacher
    does where the inputs cannot tell it when (e.g. stiffening before ground it cannot see
    falls away), and not where the teacher's label is predictable."""
    expectile: tuple[float, float] = (0.5, 0.5)
    expectile_flat: tuple[float, float] | None = None
    """tau (k_l, k_a) for frames recorded on flat walls (no patch offset or tilt; known when
    training, never an input); None: ``expectile`` on every frame. The lean that keeps contact over
    ground falling away is not wanted on a flat wall, where the label's spread comes from friction
    changes the inputs see a moment late."""
    expectile_rough: tuple[float, float] | None = None
    """tau (k_l, k_a) for frames recorded on walls with tilted patches (rock-like; known when
    training, never an input); None: ``expectile``. The lean that keeps contact on rock
    is wanted there and not on steps, whose walls are flat between the steps."""
    flat_weight: float = 1.0
    """Weight of a frame of a flat wall in the loss, relative to the other frames' 1 (the loss of
    a batch is the weighted mean). Against the all-families student's over-pressing on
    high-friction flat walls, 2 and 4 are tied with 1 on the validation walls and break a rock bar
    (research/README.md). With a k_l tower (``k_l_inputs``) 2 and 4
    bring validation flat walls and steps to the teacher's level and lose 0.07-0.12 s more contact
    on rock."""
    batch_size: int = 256
    seed: int = 0
    patience: int = 20
    """Stop after this many epochs without a better validation loss."""
    frames: str = "observable"
    """``observable``: free flight and contact once sliding, i.e. every frame except resting
    contact before the slide (where no force reveals the friction the teacher sees);
    ``sliding``: contact once sliding only; ``all``."""
    dagger: int = 0
    """DAgger rounds after the first fit (see :mod:`vicdata.learn.dagger`)."""
    dagger_episodes: int = 8
    dagger_rollout: str = "deployed"
    """What DAgger's rollouts execute: ``deployed``, the student as it flies (its output low-pass
    included: the states DAgger should label); ``raw``, the network's output without the
    low-pass (as older models were trained, among them the shipped student
    ``models/bc-force-all``)."""
    workers: int = 1
    """Where DAgger's student rollouts run (``executor``, ``workers``, ``ray_address``: one unit of
    work per worker); the labels do not depend on it beyond float rounding of batched MLP calls."""
    executor: str = "local"
    ray_address: str | None = None
    output_filter_hz: float = 2.0
    """First-order low-pass on the student's commanded gains [Hz] (0: none), part of the model
    (``config.json`` ``output_filter``), wherever the student flies (in DAgger's rollouts with
    ``dagger_rollout="deployed"``). The reward's
    action term prices every turn of the command: unfiltered, a cloned student's jitter cost
    74 / 350 / 160 per episode on the validation walls (flat / rock / step; the teacher 5 / 13 /
    5); through 2 Hz 7 / 23 / 9 at the same contact and tilt (4 Hz: 14 / 54 / 20)."""

    ranges: ClassVar[dict[str, str]] = dict(hidden="[1, 65536]", epochs="[1, 1000000]", lr="(0, 10]",
                                            expectile="[0, 1]", expectile_flat="[0, 1]", expectile_rough="[0, 1]",
                                            flat_weight="(0, 1e6]", batch_size="[1, 1e8]", seed=SEED,
                                            patience="[1, 1000000]", dagger="[0, 1000]", dagger_episodes=COUNT,
                                            workers="[1, 1024]", output_filter_hz="[0, 50]")
    """Each numeric field's range (:func:`vicdata.config.parse_range`), checked at construction."""

    def __post_init__(self):
        _check(self)
        check_ranges(self, **self.ranges)


def r2(y: np.ndarray, pred: np.ndarray) -> list[float | None]:
    """Coefficient of determination per output; None where the target does not vary (R2 is
    undefined there)."""
    ss_res = ((y - pred) ** 2).sum(0)
    ss_tot = ((y - y.mean(0)) ** 2).sum(0)
    return [None if t < 1e-12 * len(y) else float(1.0 - r / t) for r, t in zip(ss_res, ss_tot)]


def towers(cfg: BCConfig, names: list[str]) -> list[list[int]] | None:
    """The input columns of each gain's tower (k_l's: ``cfg.k_l_inputs``; k_a's: all), None
    without ``k_l_inputs``."""
    if cfg.k_l_inputs is None:
        return None
    unknown = [n for n in cfg.k_l_inputs if n not in names]
    if unknown or not cfg.k_l_inputs:
        raise VicdataError(f"--k-l-inputs {','.join(cfg.k_l_inputs)}: expected names of the feature set's "
                           f"features ({', '.join(names)})" + (f"; unknown: {', '.join(unknown)}" if unknown else ""))
    if any(int(h) % 2 for h in cfg.hidden):
        raise VicdataError(f"--hidden {','.join(map(str, cfg.hidden))}: with --k-l-inputs each width is split "
                           "between two towers and must be even")
    return [[names.index(n) for n in cfg.k_l_inputs], list(range(len(names)))]


def architecture(cfg: BCConfig, names: list[str]) -> dict:
    inputs = len(names)
    if cfg.model == "mlp":
        arch = {"type": "mlp", "inputs": inputs, "hidden": [int(h) for h in cfg.hidden], "outputs": 2,
                "activation": "leaky_relu", "negative_slope": 0.01, "output": "sigmoid"}
        cols = towers(cfg, names)
        if cols is not None:
            arch["towers"] = cols
        return arch
    return {"type": "sklearn-ridge", "inputs": inputs, "outputs": 2, "alpha": 1.0, "output": "clip[0,1]"}


def _check(cfg: "BCConfig") -> None:
    """The settings' own consistency (the dataset's are checked when it is read)."""
    if cfg.model not in ("mlp", "sklearn-ridge"):
        raise ConfigError(f"--model {cfg.model!r}: expected 'mlp' or 'sklearn-ridge'")
    if not cfg.hidden or any(int(h) < 1 for h in cfg.hidden):
        raise ConfigError(f"--hidden {','.join(map(str, cfg.hidden))}: expected layer widths >= 1, e.g. 32,32,32")
    if cfg.loss not in LOSSES:
        raise ConfigError(f"--loss {cfg.loss!r}: expected one of {', '.join(LOSSES)}")
    for flag, taus in (("--expectile", cfg.expectile), ("--expectile-flat", cfg.expectile_flat),
                       ("--expectile-rough", cfg.expectile_rough)):
        if taus is not None and (len(taus) != 2 or not all(0.0 < float(t) < 1.0 for t in taus)):
            raise ConfigError(f"{flag} {','.join(map(str, taus))}: expected two values in (0, 1) "
                               "(tau for k_l, k_a)")
    if cfg.dagger_rollout not in ("deployed", "raw"):
        raise ConfigError(f"--dagger-rollout {cfg.dagger_rollout!r}: expected 'deployed' or 'raw'")
    if not cfg.flat_weight > 0.0:
        raise ConfigError(f"--flat-weight {cfg.flat_weight}: expected a weight > 0")
    for name in ("epochs", "batch_size", "patience"):
        if getattr(cfg, name) < 1:
            raise ConfigError(f"--{name.replace('_', '-')} {getattr(cfg, name)}: must be >= 1")


def train_bc(cfg: BCConfig, out: str | Path, progress: bool = True, overwrite: bool = False) -> Student:
    """Train, evaluate on the validation split, save the model directory at ``out`` (a model
    vicdata wrote there before is replaced only with ``overwrite``)."""
    outputs.claim(out, "model", overwrite, inputs=[cfg.dataset, cfg.features])
    Executor(cfg.executor, cfg.workers, cfg.ray_address)              # checked before any training
    ds = load_dataset(cfg.dataset, split="all")
    setup = None
    if cfg.dagger:
        setup = rollout_setup(ds)                                     # refused before any training
    pipe = FeaturePipeline.from_arg(cfg.features, fps=ds.fps)
    if cfg.k_l_inputs is not None and cfg.model != "mlp":
        raise VicdataError("--k-l-inputs: towers are an MLP's (--model mlp)")
    tower_cols = towers(cfg, pipe.names)                              # refused before any training
    train = load_frames(cfg.dataset, pipe, "train", cfg.frames)
    val = load_frames(cfg.dataset, pipe, "validation", cfg.frames)
    for flag, set_, mask, kind in (("--expectile-flat", cfg.expectile_flat, train.flat, "flat walls"),
                                   ("--flat-weight", cfg.flat_weight != 1.0, train.flat, "flat walls"),
                                   ("--expectile-rough", cfg.expectile_rough, train.rough, "walls with tilted patches")):
        if set_ and not mask.any():
            warnings.warn(f"{flag}: {cfg.dataset} has no training frame of {kind} (or its provenance names no "
                          "surfaces), so it changes nothing", stacklevel=2)
    module, curve = fit(train, val, cfg, progress, tower_cols)
    out_filter = {"output_filter": {"cutoff_hz": cfg.output_filter_hz}} if cfg.output_filter_hz > 0 else {}
    student = Student(module, pipe, out_filter)
    rounds = []
    if cfg.dagger:
        student, train, rounds = dagger(student, train, val, cfg, setup, progress)
        module = student.module
    pred_v, pred_t = student.predict(val.x), student.predict(train.x)
    # the decisions that matter in the task, and that the F/T can explain: in contact, sliding
    # (on a flat wall the teacher's k_l is its constant floor there, so its R2 is undefined and
    # the mean absolute error says more)
    slide = load_frames(cfg.dataset, pipe, "validation", "sliding")
    pred_s = student.predict(slide.x) if len(slide.y) else slide.y
    metrics = {"train_loss": float(((pred_t - train.y) ** 2).sum(-1).mean()),
               "val_loss": float(((pred_v - val.y) ** 2).sum(-1).mean()),
               "val_r2": dict(zip(["k_l", "k_a"], r2(val.y, pred_v))),
               "train_r2": dict(zip(["k_l", "k_a"], r2(train.y, pred_t))),
               "val_sliding_r2": dict(zip(["k_l", "k_a"], r2(slide.y, pred_s))) if len(slide.y) else {},
               "val_sliding_mae": dict(zip(["k_l", "k_a"], np.abs(pred_s - slide.y).mean(0).tolist()))
               if len(slide.y) else {},
               "train_frames": len(train.y), "val_frames": len(val.y),
               "epochs_run": len(curve), "dagger": rounds,
               # every step the teacher labelled: the whole dataset, then each DAgger round's
               # rollouts (what an "equal budget" comparison with RL counts)
               "teacher_labelled_steps": len(ds) + sum(r["labelled_steps"] for r in rounds)}
    config = {"name": Path(out).name, "vicdata_version": __version__,
              "architecture": architecture(cfg, pipe.names), "pipeline": pipe.to_dict(),
              "normalization": {"mean": module.mean.tolist(), "std": module.std.tolist()},
              "training": {k: v for k, v in dataclasses.asdict(cfg).items()
                           if k not in ("workers", "executor", "ray_address")},   # not what was learnt
              "dataset": {"path": str(ds.root), "provenance": _dataset_summary(ds.provenance)},
              "metrics": metrics, **out_filter}
    student = Student(module, pipe, config)
    with staged_dataset(Path(out), kind="model") as final:     # the model directory appears whole, or not at all
        student.save_pretrained(final)
        (final / "metrics.json").write_text(json.dumps(metrics, indent=1))
        if curve:
            pd.DataFrame(curve).to_csv(final / "learning_curve.csv", index=False)
            plot_learning_curve(curve, final / "learning_curve.png", title=f"BC {cfg.model} on {Path(cfg.dataset).name}")
    return student


def _dataset_summary(prov: dict | None) -> dict | None:
    if not prov:
        return None
    keep = ("vicdata_version", "generate", "pipeline", "splits")
    return {k: prov[k] for k in keep if k in prov}
