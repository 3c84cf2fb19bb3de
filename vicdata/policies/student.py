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

from vicdata import documents
from vicdata.data.home import resolve_model, shipped_models
from vicdata.errors import VicdataError
from vicdata.features import lowpass
from vicdata.data.schema import _DIMS
from vicdata.features.pipeline import FeaturePipeline
from vicdata.features.spec import CONTACT_SOURCES
from vicdata.sim.episode import DEPLOYABLE_KEYS, PRIVILEGED_KEYS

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


ARCHITECTURES = ("mlp", "sklearn-ridge")
MAX_WIDTH = 1 << 16
"""The widest layer (inputs, hidden, outputs) a model's config may declare."""


def check_architecture(arch, source: str) -> dict:
    """``config.json``'s ``architecture``, checked: a known type and the sizes it needs (positive
    integers up to ``MAX_WIDTH``); ``source`` (the config file) names it in errors."""
    where = f"{source}: architecture"
    if not isinstance(arch, dict):
        raise ModelError(f"{where}: expected a mapping, got {documents.kind(arch)}")
    if arch.get("type") not in ARCHITECTURES:
        raise ModelError(f"{where}.type: {arch.get('type')!r}: expected one of {list(ARCHITECTURES)}")

    def width(value) -> bool:
        return isinstance(value, int) and not isinstance(value, bool) and 0 < value <= MAX_WIDTH
    for key in ("inputs", "outputs"):
        if not width(arch.get(key)):
            raise ModelError(f"{where}.{key}: expected an integer in [1, {MAX_WIDTH}], got {arch.get(key)!r}")
    if arch["type"] == "mlp":
        hidden = arch.get("hidden")
        if not isinstance(hidden, list) or not hidden or not all(width(h) for h in hidden):
            raise ModelError(f"{where}.hidden: expected a non-empty list of integers in [1, {MAX_WIDTH}], "
                             f"got {hidden!r:.60}")
        slope = arch.get("negative_slope", 0.01)
        if not isinstance(slope, (int, float)) or isinstance(slope, bool):
            raise ModelError(f"{where}.negative_slope: expected a number, got {slope!r}")
        towers = arch.get("towers")
        if towers is not None and not (isinstance(towers, list) and all(
                isinstance(t, list) and all(isinstance(c, int) and not isinstance(c, bool) for c in t) for t in towers)):
            raise ModelError(f"{where}.towers: expected a list of lists of input columns, got {towers!r:.60}")
        try:
            if towers is not None:
                tower_masks(arch["inputs"], tuple(hidden), arch["outputs"], towers)
        except ModelError as exc:
            raise ModelError(f"{where}.{exc}") from None
    return arch


def signal_size(source: str) -> int | None:
    """The size of the observation signal a feature reads (None: no such signal)."""
    if source in CONTACT_SOURCES:
        return 3                               # (up to: its columns are checked where it is computed)
    if source in DEPLOYABLE_KEYS:
        return _DIMS.get(source, 1)
    if source in PRIVILEGED_KEYS:
        return _DIMS.get(source[len("privileged_"):], 1)
    return None


def check_sources(features: list[dict], source: str) -> None:
    """One line naming ``source`` when a feature reads a signal the simulator does not give, or a
    column past its end."""
    for i, f in enumerate(features):
        size = signal_size(f["source"])
        if size is None:
            known = sorted({*DEPLOYABLE_KEYS, *PRIVILEGED_KEYS, *CONTACT_SOURCES})
            raise ModelError(f"{source}: features[{i}].source: {f['source']!r} is not a signal (expected one of {known})")
        if f.get("index", 0) >= size:
            raise ModelError(f"{source}: features[{i}].index: {f['index']}, but {f['source']} has {size} column(s)")


def weight_shapes(arch: dict) -> dict[str, tuple[int, ...]]:
    """The name and shape of every tensor a module of (checked) ``arch`` holds."""
    n_in, n_out = arch["inputs"], arch["outputs"]
    shapes = {"mean": (n_in,), "std": (n_in,)}
    if arch["type"] == "sklearn-ridge":
        return {"weight": (n_out, n_in), "bias": (n_out,), **shapes}
    width = n_in
    for i, h in enumerate(arch["hidden"]):
        shapes[f"body.{2 * i}.weight"], shapes[f"body.{2 * i}.bias"] = (h, width), (h,)
        width = h
    shapes["head.weight"], shapes["head.bias"] = (n_out, width), (n_out,)
    return shapes


def check_weights(arch: dict, got: dict[str, tuple[int, ...]], path: Path) -> None:
    """One line naming ``path`` (the weights) when the tensors it holds are not those of ``arch``
    (from ``config.json``): the tensor and both shapes."""
    want = weight_shapes(arch)
    sizes = (f"inputs {arch['inputs']}, " + (f"hidden {arch['hidden']}, " if "hidden" in arch and arch["type"] == "mlp"
                                             else "") + f"outputs {arch['outputs']}")
    for name, shape in want.items():
        if name not in got:
            raise ModelError(f"{path}: weights do not match {CONFIG}'s architecture ({sizes}): no tensor {name!r}")
        if got[name] != shape:
            raise ModelError(f"{path}: weights do not match {CONFIG}'s architecture ({sizes}): {name} has shape "
                             f"{list(got[name])}, the architecture makes it {list(shape)}")
    extra = sorted(set(got) - set(want))
    if extra:
        raise ModelError(f"{path}: weights do not match {CONFIG}'s architecture ({sizes}): a tensor {extra[0]!r} "
                         "it does not have")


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
        where = directory / CONFIG
        config = documents.load_mapping(where, ModelError, "model config")
        for key in ("architecture", "pipeline"):
            if key not in config:
                raise ModelError(f"{where}: missing key {key!r}")
        arch = check_architecture(config["architecture"], str(where))
        try:
            weights = load_file(str(directory / WEIGHTS))
        except Exception as exc:  # noqa: BLE001 - any safetensors failure is a damaged file
            raise ModelError(f"{directory / WEIGHTS}: cannot be read ({type(exc).__name__})") from None
        check_weights(arch, {k: tuple(v.shape) for k, v in weights.items()}, directory / WEIGHTS)
        module = build(arch)
        module.load_state_dict(weights)
        pipe = FeaturePipeline(config["pipeline"], source=f"{where}: pipeline")
        check_sources(pipe.spec["features"], f"{where}: pipeline")
        if len(pipe.names) != arch["inputs"]:
            raise ModelError(f"{where}: pipeline has {len(pipe.names)} features but the "
                             f"architecture takes {arch['inputs']} inputs")
        norm = config.get("normalization")
        if norm is not None:
            if not isinstance(norm, dict):
                raise ModelError(f"{where}: normalization: expected a mapping, got {documents.kind(norm)}")
            for key in ("mean", "std"):
                value = norm.get(key)
                if value is not None and (not isinstance(value, list) or len(value) != arch["inputs"]):
                    got = f"{len(value)} values" if isinstance(value, list) else documents.kind(value)
                    raise ModelError(f"{where}: normalization.{key}: expected a list of {arch['inputs']} numbers "
                                     f"(the architecture's inputs), got {got}")
        filt = config.get("output_filter", {})
        if not isinstance(filt, dict) or not isinstance(filt.get("cutoff_hz", 0.0), (int, float)) \
                or isinstance(filt.get("cutoff_hz"), bool):
            raise ModelError(f"{where}: output_filter: expected a mapping with a number cutoff_hz, got {filt!r:.60}")
        return cls(module, pipe, config)


def is_model_dir(text: str) -> bool:
    """A model directory, or the name of a shipped model."""
    p = resolve_model(text)
    return p.is_dir() and ((p / CONFIG).exists() or (p / WEIGHTS).exists())


def _unbatched(observation: dict) -> bool:
    """One environment's observation: ``time`` is a scalar or of shape ``(1,)`` (batched: ``(B, 1)``)."""
    return np.ndim(observation["time"]) < 2
