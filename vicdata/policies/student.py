"""The deployable student and its HuggingFace-style checkpoints.

An MLP with three hidden layers of 32, leaky ReLU and a sigmoid output (bounded gains),
fed the feature pipeline's output normalised by the training data's statistics. A model
directory holds ``config.json`` (architecture, pipeline spec, normalisation, training config,
dataset provenance, metrics) and ``model.safetensors`` — no pickle anywhere.

As a policy (``act``), a student runs its feature pipeline online: the filter state restarts
whenever the observation's time is 0 (a new episode) or the batch size changes.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import torch
from safetensors.torch import load_file, save_file

from vicdata.data.home import resolve_model, shipped_models
from vicdata.errors import VicdataError
from vicdata.features import lowpass
from vicdata.features.pipeline import FeaturePipeline

CONFIG = "config.json"
WEIGHTS = "model.safetensors"


class ModelError(VicdataError):
    """A model directory that is incomplete or whose config does not match its weights."""


class MLP(torch.nn.Module):
    """Normalise -> [Linear, LeakyReLU] x len(hidden) -> Linear -> (sigmoid in ``forward``).

    ``towers`` (optional, one list of input columns per output): the network is one tower per
    output, each of ``hidden[i] / outputs`` units per layer, that reads only its own input columns
    and feeds only its own output. It is stored (and exported) as the plain MLP of widths
    ``hidden`` whose weights between towers are zero: a training step keeps them zero (their
    gradients are masked, see :func:`tower_masks`), so every consumer of an MLP runs it as it is.
    Why: a gain must not read the consequences of itself (a k_l reading the normal force
    and the pitch error it causes runs away to twice the teacher's stiffness on high-friction flat
    walls)."""

    def __init__(self, inputs: int, hidden=(32, 32, 32), outputs: int = 2, slope: float = 0.01,
                 towers: list[list[int]] | None = None):
        super().__init__()
        layers, width = [], inputs
        for h in hidden:
            layers += [torch.nn.Linear(width, h), torch.nn.LeakyReLU(slope)]
            width = h
        self.body = torch.nn.Sequential(*layers)
        self.head = torch.nn.Linear(width, outputs)
        self.register_buffer("mean", torch.zeros(inputs))
        self.register_buffer("std", torch.ones(inputs))
        self.towers = towers
        if towers is not None:
            linears = [m for m in self.body if isinstance(m, torch.nn.Linear)] + [self.head]
            mask_weights(linears, tower_masks(inputs, tuple(hidden), outputs, towers))

    def logits(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.body((x - self.mean) / self.std))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(self.logits(x))


def tower_masks(inputs: int, hidden: tuple, outputs: int, towers) -> list[torch.Tensor]:
    """The 0/1 masks (out, in) of each Linear of a towered MLP (see :class:`MLP`): the first layer
    connects tower k's units to its input columns, hidden layers are block-diagonal, the head
    connects output k to tower k."""
    if len(towers) != outputs:
        raise ModelError(f"towers: expected one list of input columns per output ({outputs}), got {len(towers)}")
    for k, cols in enumerate(towers):
        if not cols or any(not 0 <= int(c) < inputs for c in cols):
            raise ModelError(f"towers[{k}]: expected input columns in [0, {inputs}), got {list(cols)}")
    for h in hidden:
        if h % outputs:
            raise ModelError(f"towers: each hidden width must split into {outputs} towers, got {list(hidden)}")

    def block_diagonal(n_out: int, n_in: int) -> torch.Tensor:
        m, a, b = torch.zeros(n_out, n_in), n_out // outputs, n_in // outputs
        for k in range(outputs):
            m[k * a:(k + 1) * a, k * b:(k + 1) * b] = 1.0
        return m

    first, a = torch.zeros(hidden[0], inputs), hidden[0] // outputs
    for k, cols in enumerate(towers):
        first[k * a:(k + 1) * a, [int(c) for c in cols]] = 1.0
    return ([first] + [block_diagonal(hidden[i], hidden[i - 1]) for i in range(1, len(hidden))]
            + [block_diagonal(outputs, hidden[-1])])


def towers_over(towers, inputs: int) -> list[list[int]]:
    """A student's towers over ``inputs`` columns, the first ones its own: k_l's tower reads what
    it read, k_a's every column (the extra inputs fine-tuning appends too)."""
    return [list(towers[0]), list(range(inputs))]


def mask_weights(linears, masks) -> None:
    """Zero each Linear's weights outside its mask and keep them zero: their gradients are masked
    (Adam then moves them by exactly 0)."""
    for lin, mask in zip(linears, masks):
        with torch.no_grad():
            lin.weight.mul_(mask)
        lin.weight.register_hook(lambda g, m=mask: g * m)


class Ridge(torch.nn.Module):
    """The scikit-learn ridge baseline as arrays: y = clip(((x - mean) / std) W^T + b, 0, 1)."""

    def __init__(self, inputs: int, outputs: int = 2):
        super().__init__()
        self.register_buffer("weight", torch.zeros(outputs, inputs))
        self.register_buffer("bias", torch.zeros(outputs))
        self.register_buffer("mean", torch.zeros(inputs))
        self.register_buffer("std", torch.ones(inputs))

    def forward(self, x):
        return torch.clamp(((x - self.mean) / self.std) @ self.weight.T + self.bias, 0.0, 1.0)


def build(arch: dict) -> torch.nn.Module:
    kind = arch.get("type")
    if kind == "mlp":
        return MLP(arch["inputs"], tuple(arch["hidden"]), arch["outputs"], arch.get("negative_slope", 0.01),
                   arch.get("towers"))
    if kind == "sklearn-ridge":
        return Ridge(arch["inputs"], arch["outputs"])
    raise ModelError(f"architecture type {kind!r}: expected 'mlp' or 'sklearn-ridge'")


class Student:
    """A trained student: module + feature pipeline + config; a policy (``act``)."""

    def __init__(self, module: torch.nn.Module, pipeline: FeaturePipeline, config: dict):
        self.module, self.pipeline, self.config = module.eval(), pipeline, config
        self.name = config.get("name", "student")
        self._state = None
        self._batch = None
        self._out = None
        cutoff = float(config.get("output_filter", {}).get("cutoff_hz", 0.0))
        self.output_alpha = lowpass.alpha(cutoff, pipeline.fps)
        """First-order low-pass on the commanded gains (1: none); ``config["output_filter"]``."""

    # -- policy ----------------------------------------------------------------------------
    def features(self, observation: dict) -> np.ndarray:
        t = np.asarray(observation["time"])
        b = t.shape[0]
        if self._state is None or self._batch != b or float(t[0, 0]) == 0.0:
            self._state, self._batch, self._out = self.pipeline.start(), b, None
        return self.pipeline.step(observation, self._state)

    def predict(self, features: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return self.module(torch.as_tensor(np.asarray(features, dtype=np.float32))).numpy().astype(np.float64)

    def act(self, observation: dict) -> np.ndarray:
        """The network's gains, through the model's output low-pass (state per episode, started
        at the first command; none when ``output_filter`` is absent).

        ``observation``: a batched dict (every value ``(B, ...)``, ``time`` ``(B, 1)``) -> ``(B, 2)``;
        or one environment's own observation (``env.reset().observation`` of the dm_control
        environment, ``time`` of shape ``(1,)``) -> ``(2,)``."""
        if _unbatched(observation):
            return self.step({k: np.asarray(v)[None] for k, v in observation.items()})[0][0]
        return self.step(observation)[0]

    def step(self, observation: dict) -> tuple[np.ndarray, np.ndarray]:
        """One control tick: the commanded gains (what :meth:`act` returns) and the features the
        network read (what DAgger labels)."""
        x = self.features(observation)
        y = self.predict(x)
        if self.output_alpha >= 1.0:
            return y, x
        self._out = lowpass.step(self._out, y, self.output_alpha)
        return self._out.copy(), x

    # -- checkpoints -------------------------------------------------------------------------
    def save_pretrained(self, directory: str | Path) -> Path:
        directory = Path(directory)
        directory.mkdir(parents=True, exist_ok=True)
        tensors = {k: v.detach().contiguous().clone() for k, v in self.module.state_dict().items()}
        save_file(tensors, str(directory / WEIGHTS))
        (directory / CONFIG).write_text(json.dumps(self.config, indent=1, sort_keys=True))
        return directory

    @classmethod
    def from_pretrained(cls, directory: str | Path) -> "Student":
        """A model directory, or the name of a shipped model (``"bc-force-all"``) from anywhere."""
        directory = resolve_model(directory)
        if not directory.is_dir():
            raise ModelError(f"{directory}: not a model directory (shipped models: "
                             f"{', '.join(shipped_models()) or 'none'})")
        for name in (CONFIG, WEIGHTS):
            if not (directory / name).is_file():
                raise ModelError(f"{directory / name}: missing (a model directory holds {CONFIG} and {WEIGHTS})")
        try:
            config = json.loads((directory / CONFIG).read_text())
        except json.JSONDecodeError as exc:
            raise ModelError(f"{directory / CONFIG}: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        for key in ("architecture", "pipeline"):
            if key not in config:
                raise ModelError(f"{directory / CONFIG}: missing key {key!r}")
        module = build(config["architecture"])
        try:
            weights = load_file(str(directory / WEIGHTS))
        except Exception as exc:  # noqa: BLE001 - any safetensors failure is a damaged file
            raise ModelError(f"{directory / WEIGHTS}: cannot be read ({type(exc).__name__})") from None
        expected = {k: tuple(v.shape) for k, v in module.state_dict().items()}
        got = {k: tuple(v.shape) for k, v in weights.items()}
        if expected != got:
            diff = sorted(set(expected.items()) ^ set(got.items()))[:2]
            raise ModelError(f"{directory / WEIGHTS}: weights do not match {CONFIG}'s architecture "
                             f"(e.g. {diff})")
        module.load_state_dict(weights)
        pipe = FeaturePipeline(config["pipeline"])
        if len(pipe.names) != config["architecture"]["inputs"]:
            raise ModelError(f"{directory / CONFIG}: pipeline has {len(pipe.names)} features but the "
                             f"architecture takes {config['architecture']['inputs']}")
        return cls(module, pipe, config)


def is_model_dir(text: str) -> bool:
    """A model directory, or the name of a shipped model."""
    p = resolve_model(text)
    return p.is_dir() and ((p / CONFIG).exists() or (p / WEIGHTS).exists())


def _unbatched(observation: dict) -> bool:
    """One environment's observation: ``time`` is a scalar or of shape ``(1,)`` (batched: ``(B, 1)``)."""
    return np.ndim(observation["time"]) < 2
