"""The feature pipeline: contact-frame projection, selection, low-pass, scaling.

A pipeline is data — a JSON-able spec saved with every dataset and model — and one object
runs it both ways:

* online, inside the control loop: ``state = pipe.start()``, then ``pipe.step(obs, state)``
  once per control step on batched observation dicts;
* offline, over recorded episodes: ``pipe.transform(signals)`` on (T, ...) arrays.

A spec with ``history`` adds the features' own past: the network then reads a window of the
last ``window_s`` seconds, one tap every ``spacing_s`` (:mod:`vicdata.features.history`).

Both compute the same per-row raw features (batch-first: rows are episodes online, time
offline) and the same first-order filter, so they agree to float precision (tested).
Normalisation is separate (``normalize``): it needs dataset statistics.
"""
from __future__ import annotations

import copy
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vicdata import documents
from vicdata.config import VehicleConfig
from vicdata.features import catalogue, history, lowpass
from vicdata.features.contact import contact_frame_wrench, tool_params
from vicdata.features.spec import CONTACT_SOURCES, PipelineError, history_taps, validate_spec

@dataclass
class FilterState:
    """Per-episode state of the online filters: the low-pass outputs (B, F), the high-pass
    references (B, F; columns without ``highpass_hz`` unused) and the history window's delay line
    (B, L, F; pipelines with ``history``), None before the first step."""

    value: np.ndarray | None = None
    slow: np.ndarray | None = None
    line: np.ndarray | None = None

    def take(self, rows) -> "FilterState":
        """A copy of the state of ``rows``."""
        return FilterState(*(None if a is None else a[rows].copy() for a in (self.value, self.slow, self.line)))

    def put(self, rows, other: "FilterState") -> None:
        """Overwrite the state of ``rows`` with ``other`` (as many rows)."""
        self.value[rows] = other.value
        if self.slow is not None:
            self.slow[rows] = other.slow
        if self.line is not None:
            self.line[rows] = other.line

    def state_dict(self) -> dict:
        """The state as plain arrays (None where not started)."""
        return {k: None if a is None else a.copy() for k, a in (("value", self.value), ("slow", self.slow),
                                                                 ("line", self.line))}

    def load_state_dict(self, state: dict) -> None:
        """Restore :meth:`state_dict`."""
        for k in ("value", "slow", "line"):
            setattr(self, k, None if state[k] is None else np.array(state[k]))


class FeaturePipeline:
    def __init__(self, spec: dict, fps: float = 100.0, source: str = "pipeline spec"):
        self.spec = validate_spec(spec, source)
        self.spec.setdefault("fps", fps)
        self.fps = float(self.spec["fps"])
        self.base_names = [f["name"] for f in self.spec["features"]]
        """The features of one instant (what ``history`` stacks)."""
        self.history = history_taps(self.spec.get("history"), self.fps, source)
        """(taps, stride in control periods) of the history window, or None."""
        self.names = (history.names(self.base_names, self.history[0], self.spec["history"]["spacing_s"])
                      if self.history else list(self.base_names))
        """What the network reads: the features, then their past taps (with ``history``)."""
        self.alphas = np.array([lowpass.alpha(f.get("cutoff_hz", 0.0), self.fps)
                                for f in self.spec["features"]])
        self.highpass = np.array([f.get("highpass_hz", 0.0) > 0 for f in self.spec["features"]])
        self.highpass_alphas = np.array([lowpass.alpha(f.get("highpass_hz", 0.0), self.fps)
                                         for f in self.spec["features"]])
        self.square = np.array([f.get("power", 1) == 2 for f in self.spec["features"]])
        floors = np.array([float(f.get("log_floor", 0.0)) for f in self.spec["features"]])
        self.logged = floors > 0
        self.log_floor = np.where(self.logged, floors, 1.0)
        """Where ``log_floor`` applies, and each feature's floor (1 where it does not: never read)."""
        self.divisions = [(j, self.base_names.index(f["divide_by"]), float(f["divide_floor"]), int(f.get("divide_power", 1)))
                          for j, f in enumerate(self.spec["features"]) if f.get("divide_by")]
        """(feature, divisor feature, floor, power) of every ``divide_by``."""
        contact = self.spec["contact"]
        self._mass, self._arm = float(contact["tool_mass"]), float(contact["tool_arm"])

    @classmethod
    def named(cls, name: str, fps: float = 100.0, vehicle=None) -> "FeaturePipeline":
        """A named feature set; the contact projection takes the tool's mass and arm from
        ``vehicle`` (default: the simulated vehicle)."""
        spec = catalogue.feature_set(name)
        spec["contact"] = tool_params(VehicleConfig() if vehicle is None else vehicle)
        return cls(spec, fps)

    @classmethod
    def from_arg(cls, text: str, fps: float = 100.0, vehicle=None) -> "FeaturePipeline":
        """A named set (``paper6``) or a JSON/YAML spec file."""
        if text in catalogue.set_names():
            return cls.named(text, fps, vehicle)
        path = Path(text)
        if not path.exists():
            raise PipelineError(f"pipeline {text!r}: neither a named set ({', '.join(catalogue.set_names())}) "
                                "nor a file")
        return cls(documents.load(path, PipelineError, "pipeline spec"), fps, str(path))

    @property
    def sources(self) -> list[str]:
        """Raw observation keys this pipeline reads."""
        out = []
        for f in self.spec["features"]:
            keys = ["wrench", "quaternion"] if f["source"] in CONTACT_SOURCES else [f["source"]]
            out += [k for k in keys if k not in out]
        return out

    def selected(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """The selected signal of every feature (N, F) from per-row signals (N, ...): N
        episodes or N frames; before the high-pass, the power and the low-pass."""
        missing = [k for k in self.sources if k not in signals]
        if missing:
            raise PipelineError(f"pipeline {self.spec['name']}: missing signals {missing} "
                                f"(available: {sorted(signals)})")
        contact = None
        cols = []
        for f in self.spec["features"]:
            src = f["source"]
            if src in CONTACT_SOURCES:
                if contact is None:
                    contact = contact_frame_wrench(np.asarray(signals["wrench"], dtype=np.float64),
                                                   np.asarray(signals["quaternion"], dtype=np.float64),
                                                   self._mass, self._arm)
                x = contact[src.split(".", 1)[1]]
            else:
                x = np.asarray(signals[src], dtype=np.float64)
            if x.ndim == 2:
                x = x[:, f.get("index", 0)]
            cols.append(x)
        return np.stack(cols, -1)

    def raw(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """Unfiltered features (N, F) of a memoryless pipeline (no ``highpass_hz``): selected,
        then the power. A high-passed feature has no value without its history."""
        if self.history:
            raise PipelineError(f"pipeline {self.spec['name']}: raw() of a history window needs the "
                                "episode's past: use step() or transform()")
        if self.highpass.any():
            raise PipelineError(f"pipeline {self.spec['name']}: raw() of high-passed features "
                                f"({[n for n, h in zip(self.base_names, self.highpass) if h]}) needs their "
                                "history: use step() or transform()")
        x = self.selected(signals)
        return self._post(np.where(self.square, x * x, x))

    def _post(self, x: np.ndarray) -> np.ndarray:
        """``divide_by`` then ``log_floor`` applied to the filtered features (..., F)."""
        if self.divisions:
            out = x.copy()
            for j, k, floor, power in self.divisions:
                out[..., j] = x[..., j] / np.maximum(x[..., k], floor) ** power
            x = out
        if not self.logged.any():
            return x
        return np.where(self.logged, np.log(np.maximum(x, self.log_floor)), x)

    # -- online ----------------------------------------------------------------------------
    def start(self) -> FilterState:
        return FilterState()

    def step(self, observation: dict[str, np.ndarray], state: FilterState) -> np.ndarray:
        """Features (B, F) for this control step; updates the filter state in place."""
        x = self.selected(observation)
        if self.highpass.any():
            state.slow = lowpass.step(state.slow, x, self.highpass_alphas)
            x = np.where(self.highpass, x - state.slow, x)
        x = np.where(self.square, x * x, x)
        state.value = lowpass.step(state.value, x, self.alphas)
        out = self._post(state.value.copy())
        if self.history:
            out, state.line = history.step(state.line, out, *self.history)
        return out

    def restart(self, observation: dict[str, np.ndarray], state: FilterState, rows) -> np.ndarray:
        """Start the filters of ``rows`` again at their observation (``observation`` holds only
        those rows); returns their features."""
        fresh = FilterState()
        out = self.step(observation, fresh)
        state.put(rows, fresh)
        return out

    # -- offline ---------------------------------------------------------------------------
    def transform(self, signals: dict[str, np.ndarray]) -> np.ndarray:
        """Features (T, F) of one recorded episode (signals (T, ...))."""
        x = self.selected(signals)
        out = np.empty_like(x)
        for j, a in enumerate(self.alphas):
            col = x[:, j]
            if self.highpass[j]:
                col = col - lowpass.filter_offline(col, float(self.highpass_alphas[j]))
            if self.square[j]:
                col = col * col
            out[:, j] = lowpass.filter_offline(col, float(a))
        out = self._post(out)
        return history.offline(out, *self.history) if self.history else out

    def to_dict(self) -> dict:
        return copy.deepcopy(self.spec)


def normalize(x: np.ndarray, mean: np.ndarray, std: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """(x - mean) / std with a floor on std (constant features stay finite)."""
    return (x - mean) / np.maximum(std, eps)
