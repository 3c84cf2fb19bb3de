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
from typing import Literal

import numpy as np

from vicdata import documents
from vicdata.errors import VicdataError
from vicdata.features import history, lowpass
from vicdata.features.contact import contact_frame_wrench, tool_params

CONTACT_SOURCES = ("contact.normal", "contact.friction", "contact.lateral", "contact.moment", "contact.ratio")
"""Derived signals: the F/T wrench projected into the contact frame (needs ``wrench`` and
``quaternion``)."""

PAPER6 = {
    "name": "paper6", "version": 1,
    "doc": "The study's six student inputs: low-pass pitch rate, pitch error, sliding-direction "
           "position error and velocity, low-pass friction and normal force in the contact frame.",
    "features": [
        {"name": "pitch_rate_lp", "source": "angular_velocity", "index": 1, "cutoff_hz": 5.0},
        {"name": "pitch_error", "source": "attitude_error", "index": 1},
        {"name": "position_error_slide", "source": "position_error", "index": 2},
        {"name": "velocity_slide", "source": "linear_velocity", "index": 2},
        {"name": "force_friction_lp", "source": "contact.friction", "cutoff_hz": 5.0},
        {"name": "force_normal_lp", "source": "contact.normal", "cutoff_hz": 5.0},
    ],
}
RICH = {
    "name": "rich", "version": 1,
    "doc": "paper6 plus normal position error, pitch, low-pass body accelerations along the "
           "normal and sliding axes, low-pass pitch moment at the sensor, applied gains.",
    "features": PAPER6["features"] + [
        {"name": "normal_error", "source": "position_error", "index": 0},
        {"name": "pitch", "source": "attitude_rpy", "index": 1},
        {"name": "accel_normal_lp", "source": "imu_accel", "index": 0, "cutoff_hz": 5.0},
        {"name": "accel_slide_lp", "source": "imu_accel", "index": 2, "cutoff_hz": 5.0},
        {"name": "moment_pitch_lp", "source": "contact.moment", "index": 1, "cutoff_hz": 5.0},
        {"name": "gain_k_l", "source": "gains", "index": 0},
        {"name": "gain_k_a", "source": "gains", "index": 1},
    ],
}
PAPER6_MU = {
    "name": "paper6-mu", "version": 1,
    "doc": "paper6 plus the low-pass friction ratio F_par / F_perp (0 while not pressing): an "
           "online estimate of the friction coefficient, which an MLP finds hard to form from "
           "the two forces when the normal force is small.",
    "features": PAPER6["features"] + [{"name": "friction_ratio_lp", "source": "contact.ratio", "cutoff_hz": 5.0}],
}

CONTEXT = {
    "name": "context", "version": 1,
    "doc": "paper6-mu plus signals that tell a flat wall from uneven ground and a resting from a "
           "lifting contact: normal position error, pitch, low-pass normal acceleration and "
           "low-pass pitch moment at the sensor (rich without the applied gains, which feed the "
           "student's own past actions back and drift in the closed loop).",
    "features": PAPER6_MU["features"] + [
        {"name": "normal_error", "source": "position_error", "index": 0},
        {"name": "pitch", "source": "attitude_rpy", "index": 1},
        {"name": "accel_normal_lp", "source": "imu_accel", "index": 0, "cutoff_hz": 5.0},
        {"name": "moment_pitch_lp", "source": "contact.moment", "index": 1, "cutoff_hz": 5.0},
    ],
}


def _unfiltered(features: list[dict]) -> list[dict]:
    """``features`` with their low-pass removed (no ``cutoff_hz``) and named for it: ``X_lp`` -> ``X``."""
    return [{**{k: v for k, v in f.items() if k != "cutoff_hz"},
             "name": f["name"].removesuffix("_lp") if "cutoff_hz" in f else f["name"]} for f in features]


ROUGH = {
    "name": "paper6-rough", "version": 2,
    "doc": "paper6 unfiltered (the shipped student's inputs) plus three slow statistics that tell a "
           "flat wall from uneven ground: the normal force, its square and the squared pitch rate, "
           "each through a 0.5 Hz low-pass (their mean over the last ~0.3 s; the normal force's "
           "variance is the second minus the first squared). On a flat wall the teacher's k_l while "
           "sliding is predictable; on steps and rock it stiffens before ground that no input shows, "
           "and a student that cannot tell the two apart leans the same way on both.",
    "features": _unfiltered(PAPER6["features"]) + [
        {"name": "force_normal_slow", "source": "contact.normal", "cutoff_hz": 0.5},
        {"name": "force_normal_sq_slow", "source": "contact.normal", "power": 2, "cutoff_hz": 0.5},
        {"name": "pitch_rate_sq_slow", "source": "angular_velocity", "index": 1, "power": 2, "cutoff_hz": 0.5},
    ],
}


def _no_lowpass(spec: dict) -> dict:
    return {"name": f"{spec['name']}-nolowpass", "version": spec["version"] + 1,
            "doc": f"{spec['name']} with every low-pass removed (cutoff 0): the filtering ablation.",
            "features": _unfiltered(spec["features"])}


NAMED = {s["name"]: s for s in (PAPER6, RICH, PAPER6_MU, CONTEXT)}
NAMED.update({f"{k}-nolowpass": _no_lowpass(v) for k, v in list(NAMED.items())})
NAMED[ROUGH["name"]] = ROUGH


def _paper6_lowpass_twin(spec: dict) -> dict:
    """``spec`` with paper6's 5 Hz low-pass on its first six signals (the filtering ablation's
    twin of a set that reads paper6 unfiltered); its extra statistics stay as they are."""
    n = len(PAPER6["features"])
    return {"name": f"{spec['name']}-lowpass", "version": spec["version"],
            "doc": f"{spec['name']} with paper6's 5 Hz low-pass on its six signals (the filtering "
                   "ablation's twin; the slow statistics are the same).",
            "features": PAPER6["features"] + spec["features"][n:]}


ROUGH_LOWPASS = _paper6_lowpass_twin(ROUGH)
NAMED[ROUGH_LOWPASS["name"]] = ROUGH_LOWPASS
FORCE = {
    "name": "paper6-force", "version": 2,
    "doc": "paper6 unfiltered plus the two slow statistics of the normal force (its 0.5 Hz low-pass "
           "and that of its square: mean and variance over the last ~0.3 s) that tell a flat wall "
           "from uneven ground; paper6-rough without the squared pitch rate, which grows with friction "
           "on a flat wall as it does on rock (the shipped student's inputs).",
    "features": ROUGH["features"][:len(PAPER6["features"]) + 2],
}
FORCE_LOWPASS = _paper6_lowpass_twin(FORCE)
NAMED[FORCE["name"]] = FORCE
NAMED[FORCE_LOWPASS["name"]] = FORCE_LOWPASS
TERRAIN = {
    "name": "paper6-terrain", "version": 2,
    "doc": "paper6-force plus the running RMS of the normal position error about its own 0.5 Hz "
           "mean (high-pass at 0.5 Hz, squared, low-pass at 0.5 Hz). On a flat wall the tip rests on "
           "a plane and the normal error stays put (train-all, teacher: median 0.15 mm) whatever "
           "force the policy holds; on rock it follows the ground (median 2.0 mm). The force's "
           "statistics cannot tell the two apart once a student presses harder than its teacher: "
           "its own chatter raises them.",
    "features": FORCE["features"] + [
        {"name": "normal_error_hp_sq_slow", "source": "position_error", "index": 0, "highpass_hz": 0.5,
         "power": 2, "cutoff_hz": 0.5},
    ],
}
TERRAIN_LOWPASS = _paper6_lowpass_twin(TERRAIN)
NAMED[TERRAIN["name"]] = TERRAIN
NAMED[TERRAIN_LOWPASS["name"]] = TERRAIN_LOWPASS

def _normal_error_var_log(name: str, cutoff_hz: float) -> dict:
    """The log running variance of the normal position error about its 0.5 Hz mean, averaged
    through a low-pass at ``cutoff_hz`` (its memory)."""
    return {"name": name, "source": "position_error", "index": 0, "highpass_hz": 0.5, "power": 2,
            "cutoff_hz": cutoff_hz, "log_floor": 1e-10}


TOWERS = {
    "name": "paper6-towers", "version": 1,
    "doc": "paper6-force plus two inputs that do not scale with the normal stiffness: the friction "
           "ratio F_par / F_perp (the friction coefficient while sliding, 0 while not pressing) and the "
           "log of the running variance of the normal position error about its 0.5 Hz mean (the "
           "terrain under the tip: flat walls and rock lie decades apart, at any force). For a student "
           "whose k_l reads only the gain-invariant inputs (train-bc --k-l-inputs "
           "position_error_slide,velocity_slide,friction_ratio,normal_error_var_log): every force, and "
           "the pitch error the friction torque makes, grows with the k_l that causes it, and a k_l "
           "that reads them runs away on high-friction flat walls.",
    "features": FORCE["features"] + [
        {"name": "friction_ratio", "source": "contact.ratio"},
        _normal_error_var_log("normal_error_var_log", 0.5),
    ],
}
TOWERS_K_L = ("position_error_slide", "velocity_slide", "friction_ratio", "normal_error_var_log")
"""The inputs of the k_l tower of a ``paper6-towers`` student (``train-bc --k-l-inputs``)."""
TOWERS_LOWPASS = _paper6_lowpass_twin(TOWERS)
NAMED[TOWERS["name"]] = TOWERS
NAMED[TOWERS_LOWPASS["name"]] = TOWERS_LOWPASS
MEMORY = {
    "name": "paper6-memory", "version": 1,
    "doc": "paper6-towers plus the same running variance of the normal position error with a slow "
           "memory (its low-pass at 0.1 Hz, ~1.6 s, instead of 0.5 Hz). Rock is a mosaic of tilted "
           "flat patches: within a patch the 0.5 Hz variance falls to a flat wall's within a second, "
           "and a k_l that reads only it eases off on rock between transitions; the slow one stays "
           "decades above a flat wall's across a rock wall (and for a few seconds after a step). For a "
           "k_l tower over MEMORY_K_L (no friction ratio: the teacher's k_l does not depend on "
           "friction).",
    "features": TOWERS["features"] + [
        _normal_error_var_log("normal_error_var_slow_log", 0.1),
    ],
}
MEMORY_K_L = ("position_error_slide", "velocity_slide", "normal_error_var_log", "normal_error_var_slow_log")
"""The inputs of the k_l tower of a ``paper6-memory`` student (``train-bc --k-l-inputs``)."""
MEMORY_LOWPASS = _paper6_lowpass_twin(MEMORY)
NAMED[MEMORY["name"]] = MEMORY
NAMED[MEMORY_LOWPASS["name"]] = MEMORY_LOWPASS
MOTION = {
    "name": "paper6-motion", "version": 1,
    "doc": "paper6-memory plus two signals of the tip's motion normal to the wall that react within "
           "a control period or two and let go of a step sooner: the running variance of the normal "
           "position error through a 5 Hz low-pass (its log; in the first periods after a step it reads "
           "~7x the 0.5 Hz one, which then holds the step for seconds) and the vehicle's velocity "
           "along the wall normal (world x; ~0 on a flat wall and between steps, a few cm/s on rock, "
           "towards the wall when the wall falls away under it). Neither grows with the normal stiffness in steady contact. "
           "For a k_l tower over MOTION_K_L: a k_l that reads no force could not see the tool leave a "
           "wall that steps down.",
    "features": MEMORY["features"] + [
        _normal_error_var_log("normal_error_var_fast_log", 5.0),
        {"name": "velocity_normal", "source": "linear_velocity", "index": 0},
    ],
}
MOTION_K_L = MEMORY_K_L + ("normal_error_var_fast_log", "velocity_normal")
"""The inputs of the k_l tower of a ``paper6-motion`` student (``train-bc --k-l-inputs``)."""
MOTION_LOWPASS = _paper6_lowpass_twin(MOTION)
NAMED[MOTION["name"]] = MOTION
NAMED[MOTION_LOWPASS["name"]] = MOTION_LOWPASS
WINDOW = {
    "name": "paper6-force-window", "version": 1,
    "doc": "paper6-force with its own last second: the eight features now and 0.1, 0.2, ..., 1.0 s "
           "ago (88 inputs, tap-major). The friction under the tip and the wall's unevenness show in "
           "how the forces and errors moved over the last second, not in one instant; the network's "
           "first layer over the window is a 1-D convolution whose kernel spans it.",
    "features": FORCE["features"],
    "history": {"window_s": 1.0, "spacing_s": 0.1},
}
NAMED[WINDOW["name"]] = WINDOW
ENV_STATE = {
    "name": "environment-state", "version": 1,
    "doc": "LeRobot's observation.environment_state: what the vehicle feels of the wall and of its "
           "own motion, deployable signals only, unfiltered: the F/T wrench in the contact frame (the "
           "wall's force on the tool along the normal, the friction direction and laterally [N]; its "
           "moment about the sensor [N m]) and the IMU (specific force [m/s^2], rate [rad/s], body frame).",
    "features": [
        {"name": "force_normal", "source": "contact.normal"},
        {"name": "force_friction", "source": "contact.friction"},
        {"name": "force_lateral", "source": "contact.lateral"},
        {"name": "moment_x", "source": "contact.moment", "index": 0},
        {"name": "moment_y", "source": "contact.moment", "index": 1},
        {"name": "moment_z", "source": "contact.moment", "index": 2},
        {"name": "imu_accel_x", "source": "imu_accel", "index": 0},
        {"name": "imu_accel_y", "source": "imu_accel", "index": 1},
        {"name": "imu_accel_z", "source": "imu_accel", "index": 2},
        {"name": "imu_gyro_x", "source": "imu_gyro", "index": 0},
        {"name": "imu_gyro_y", "source": "imu_gyro", "index": 1},
        {"name": "imu_gyro_z", "source": "imu_gyro", "index": 2},
    ],
}
NAMED[ENV_STATE["name"]] = ENV_STATE
POWERS = (1, 2)
"""``power``: the raw value (1, default) or its square (2) before the low-pass — a low-passed
square is a running mean square, from which a model can form a running variance.
``highpass_hz``: subtract the signal's own first-order low-pass at this cutoff first (its
deviation from the recent mean; the reference starts at the first sample), so that a low-passed
square is a running variance about a slow mean that needs no subtraction by the model.
``divide_by`` (another feature's name), ``divide_power`` (1, 2), ``divide_floor`` (> 0): the
low-passed value divided by that feature's low-passed value (floored, to this power) — a ratio
of two forces does not scale with the stiffness that makes them (a force over its own slow mean
reads 1 in steady contact at any gain, 0 when the tool lifts off; a mean square over the squared
mean is 1 + the squared coefficient of variation).
``log_floor``: the natural log of the result, floored at this (0: off) — a running mean square
spans decades between a flat wall and rock, its log does not (and needs no large weights).
Order per feature: select, high-pass, power, low-pass, divide, log."""


@dataclass(frozen=True)
class FeatureSpec:
    """One feature of a pipeline spec: ``source`` (column ``index`` of a vector), then the
    optional high-pass, power and low-pass (0: off; see ``POWERS``)."""

    name: str
    source: str
    index: int = 0
    highpass_hz: float = 0.0
    cutoff_hz: float = 0.0
    power: Literal[1, 2] = 1
    divide_by: str | None = None
    divide_power: Literal[1, 2] = 1
    divide_floor: float = 0.0
    log_floor: float = 0.0


@dataclass(frozen=True)
class ToolSpec:
    """What the contact-frame projection needs of the tool (``contact.tool_params``)."""

    tool_mass: float
    tool_arm: float


@dataclass(frozen=True)
class HistorySpec:
    """A window over the features' own past: taps ``spacing_s`` apart over the last ``window_s``
    seconds (both multiples of the control period; ``window_s`` a multiple of ``spacing_s``)."""

    window_s: float
    spacing_s: float


@dataclass(frozen=True)
class PipelineSpec:
    """The keys of a pipeline spec (``FeaturePipeline`` keeps the spec itself as the dict it was)."""

    name: str
    features: tuple[FeatureSpec, ...]
    contact: ToolSpec
    version: int = 1
    doc: str = ""
    fps: float | None = None
    history: HistorySpec | None = None


class PipelineError(VicdataError):
    """An invalid pipeline spec, or inputs that lack what the pipeline needs."""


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


class FeaturePipeline:
    def __init__(self, spec: dict, fps: float = 100.0, source: str = "pipeline spec"):
        self.spec = validate_spec(spec, source)
        self.spec.setdefault("fps", fps)
        self.fps = float(self.spec["fps"])
        self.base_names = [f["name"] for f in self.spec["features"]]
        """The features of one instant (what ``history`` stacks)."""
        self.history = _history(self.spec.get("history"), self.fps, source)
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
        if name not in NAMED:
            raise PipelineError(f"feature set {name!r}: unknown (available: {', '.join(NAMED)})")
        if vehicle is None:
            from vicdata.config import VehicleConfig
            vehicle = VehicleConfig()
        spec = copy.deepcopy(NAMED[name])
        spec["contact"] = tool_params(vehicle)
        return cls(spec, fps)

    @classmethod
    def from_arg(cls, text: str, fps: float = 100.0, vehicle=None) -> "FeaturePipeline":
        """A named set (``paper6``) or a JSON/YAML spec file."""
        if text in NAMED:
            return cls.named(text, fps, vehicle)
        from pathlib import Path
        path = Path(text)
        if not path.exists():
            raise PipelineError(f"pipeline {text!r}: neither a named set ({', '.join(NAMED)}) nor a file")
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


def _history(spec: dict | None, fps: float, source: str) -> tuple[int, int] | None:
    """(taps, stride) of a ``history`` spec at ``fps``, checked; None without one."""
    if spec is None:
        return None
    window, spacing = float(spec["window_s"]), float(spec["spacing_s"])
    stride = round(spacing * fps)
    if not spacing > 0 or stride < 1 or abs(stride - spacing * fps) > 1e-6:
        raise PipelineError(f"{source}: history.spacing_s: expected a multiple of the control period "
                            f"(1/{fps:g} s), got {spec['spacing_s']!r}")
    taps = round(window / spacing)
    if not window > 0 or abs(taps * spacing - window) > 1e-9 * max(1.0, window):
        raise PipelineError(f"{source}: history.window_s: expected a positive multiple of spacing_s "
                            f"({spacing:g} s), got {spec['window_s']!r}")
    return taps + 1, stride


def normalize(x: np.ndarray, mean: np.ndarray, std: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """(x - mean) / std with a floor on std (constant features stay finite)."""
    return (x - mean) / np.maximum(std, eps)


def validate_spec(spec, source: str = "pipeline spec") -> dict:
    """A copy of the pipeline spec ``spec``, checked strictly (``source`` names it in errors)."""
    parsed = documents.from_dict(PipelineSpec, spec, source, error=PipelineError)
    if not parsed.features:
        raise PipelineError(f"{source}: features: expected a non-empty list")
    names = set()
    for i, f in enumerate(parsed.features):
        where = f"{source}: features[{i}]"
        if f.name in names:
            raise PipelineError(f"{where}.name: {f.name!r} appears twice")
        names.add(f.name)
        for key in ("cutoff_hz", "highpass_hz", "log_floor", "divide_floor"):
            if getattr(f, key) < 0:
                raise PipelineError(f"{where}.{key}: expected a number >= 0, got {spec['features'][i][key]!r}")
        if f.divide_by is not None:
            if f.divide_by not in [g.name for g in parsed.features] or f.divide_by == f.name:
                raise PipelineError(f"{where}.divide_by: {f.divide_by!r} is not another feature of this pipeline")
            if not f.divide_floor > 0:
                raise PipelineError(f"{where}.divide_floor: expected a number > 0 with divide_by "
                                    f"(the divisor's floor), got {f.divide_floor!r}")
        if f.index < 0:
            raise PipelineError(f"{where}.index: expected an integer >= 0, got {f.index!r}")
    return copy.deepcopy(spec)
