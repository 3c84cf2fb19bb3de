"""The whole onboard step of one control tick, as data: what ``vicdata export-policy`` writes.

One tick, exactly as the simulator runs a student (``Student.act`` then the controller's safety
layer ``control.gains.filter_gains``):

1. raw features from the raw signals (the pipeline's sources, before any filtering): components
   of a signal, or the F/T wrench projected into the contact frame (tool weight removed); for
   a feature with ``highpass_hz``, minus its own first-order low-pass (started at the first
   tick); then the square where ``power`` is 2;
2. the pipeline's first-order low-pass per feature (started at the first tick); then, where a
   feature has ``divide_by``, its filtered value over the divisor's (floored, to ``divide_power``),
   and where it has ``log_floor``, the log of that (floored);
3. with a history window (``window``: taps, stride), the features now and at the window's past
   taps from a delay line of the last ``(taps - 1) stride`` feature vectors (filled with the first
   tick's at the start of an episode);
   then normalisation by the training data's mean and std, the MLP (or ridge), the sigmoid;
4. the model's output low-pass on the commanded gains (started at the first command);
5. the safety layer on the applied gains: a non-finite command holds them, clip to [0, 1],
   a first-order low-pass (``gain_cutoff_hz``), a slew limit (``gain_slew_per_s``);
6. the map to physical units: k_l in N/m, k_a in N m/rad.

State (``N_STATE`` floats): the feature filter (F), its started flag, the output filter (2), its
started flag, the applied normalised gains (2), then the high-pass references of the H
high-passed features (none for most pipelines; they share the feature filter's flag), then the
history window's delay line (L x F, newest first; none without a window).
``initial_state``: zeros, the applied gains at the simulator's start (0.5, 0.5).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from vicdata.version import __version__
from vicdata.config import ControllerConfig, SimConfig
from vicdata.control.gains import filter_gains, lowpass_alpha
from vicdata.control.impedance import GRAVITY
from vicdata.features.pipeline import CONTACT_SOURCES
from vicdata.policies.exported import ExportError
from vicdata.data.schema import _DIMS, _NAMES

SIGNALS = {
    "position": "m, body position in the wall frame (x into the wall, y lateral, z up the slide)",
    "tip_position": "m, ball centre in the wall frame",
    "quaternion": "w, x, y, z: body attitude in the wall frame (unit quaternion)",
    "attitude_rpy": "rad, roll, pitch, yaw of the body in the wall frame (R = Rz Ry Rx)",
    "linear_velocity": "m/s, body velocity in the wall frame",
    "angular_velocity": "rad/s, body rate in body axes",
    "imu_accel": "m/s^2, specific force in body axes",
    "imu_gyro": "rad/s, gyro in body axes",
    "wrench": "N, N m: F/T at the pole root in body axes, the force and moment the body exerts on "
              "the tool, bias removed",
    "reference_position": "m, reference body position in the wall frame",
    "reference_velocity": "m/s, reference body velocity in the wall frame",
    "position_error": "m, body position minus reference, wall frame",
    "attitude_error": "rad, rotation vector from the reference attitude to the body attitude",
    "gains": "normalised [0, 1] k_l, k_a applied during the last control period",
}
"""Units and frames of every deployable signal an export may take as input."""


@dataclass
class OnboardStep:
    """Everything one tick needs, as arrays and numbers (float64 here; the exports use float32)."""

    name: str
    inputs: list[dict]                    # [{"signal", "offset", "size", "names", "doc"}]
    features: list[dict]                  # [{"name", "kind": "input"|"contact", "input" | "component", "power",
                                          #   "alpha", "highpass_alpha" (None: no high-pass),
                                          #   "divide" ({"by", "floor", "power"} | None), "log_floor" (0: none)}]
    mean: np.ndarray
    std: np.ndarray
    model: str                            # "mlp" | "sklearn-ridge"
    layers: list[tuple[np.ndarray, np.ndarray]]   # (W (out, in), b (out,)), hidden then head
    negative_slope: float
    output_alpha: float
    gain_alpha: float
    slew_step: float
    gain_low: np.ndarray
    gain_high: np.ndarray
    initial_gains: np.ndarray
    tool_mass: float
    tool_arm: float
    fps: float
    provenance: dict = field(default_factory=dict)
    window: dict | None = None
    """The history window: ``{"taps", "stride", "spacing_s"}`` (None: the features of one tick)."""

    @property
    def n_inputs(self) -> int:
        return sum(i["size"] for i in self.inputs)

    @property
    def n_features(self) -> int:
        return len(self.features)

    @property
    def highpassed(self) -> list[int]:
        """Indices of the features with a high-pass, in order (their references' order in the state)."""
        return [j for j, f in enumerate(self.features) if f.get("highpass_alpha") is not None]

    @property
    def n_network_inputs(self) -> int:
        """What the network reads: the features, times the window's taps."""
        return self.n_features * (self.window["taps"] if self.window else 1)

    @property
    def line_length(self) -> int:
        """Feature vectors the history window's delay line keeps (0 without a window)."""
        return (self.window["taps"] - 1) * self.window["stride"] if self.window else 0

    @property
    def line_offset(self) -> int:
        return self.n_features + 6 + len(self.highpassed)

    @property
    def n_state(self) -> int:
        return self.line_offset + self.line_length * self.n_features

    def initial_state(self) -> np.ndarray:
        s = np.zeros(self.n_state)
        f = self.n_features
        s[f + 4:f + 6] = self.initial_gains
        return s

    def state_layout(self) -> list[dict]:
        f = self.n_features
        return [{"name": "feature_filter", "offset": 0, "size": f},
                {"name": "feature_filter_started", "offset": f, "size": 1},
                {"name": "output_filter", "offset": f + 1, "size": 2},
                {"name": "output_filter_started", "offset": f + 3, "size": 1},
                {"name": "applied_gains", "offset": f + 4, "size": 2,
                 "doc": "normalised k_l, k_a after the safety layer (the simulator's applied gains)"}] + (
                [{"name": "highpass_reference", "offset": f + 6, "size": len(self.highpassed),
                  "doc": "the slow mean subtracted from each high-passed feature, in feature order "
                         f"(features {self.highpassed}; started with feature_filter_started)"}]
                if self.highpassed else []) + (
                [{"name": "history_line", "offset": self.line_offset, "size": self.line_length * f,
                  "doc": f"the feature vectors of the last {self.line_length} ticks, newest first "
                         f"({f} each; filled with the first tick's when feature_filter_started is 0); "
                         f"the network reads ticks {[k * self.window['stride'] for k in range(self.window['taps'])]} "
                         "ago, tap-major"}] if self.window else [])

    def document(self) -> dict:
        """``policy.json``: inputs, outputs, state, initial state, fps, gain ranges, provenance."""
        return {
            "format": "vicdata policy export 1", "name": self.name, "vicdata_version": __version__,
            "fps": self.fps, "n_inputs": self.n_inputs, "n_state": self.n_state,
            "history_window": self.window,
            "inputs": [{k: v for k, v in i.items()} for i in self.inputs],
            "outputs": {"gains": [{"name": "k_l", "unit": "N/m", "range": [float(self.gain_low[0]), float(self.gain_high[0])]},
                                  {"name": "k_a", "unit": "N m/rad", "range": [float(self.gain_low[1]), float(self.gain_high[1])]}],
                        "state_out": "the next state (same layout)"},
            "state": self.state_layout(),
            "initial_state": [float(v) for v in self.initial_state()],
            "features": [{k: v for k, v in f.items()} for f in self.features],
            "safety_layer": {"output_filter_alpha": self.output_alpha, "gain_lowpass_alpha": self.gain_alpha,
                             "slew_per_tick": self.slew_step, "bounds": [0.0, 1.0],
                             "non_finite_command": "holds the applied gains"},
            "model": self.model, "provenance": self.provenance,
        }


def from_student(student, cfg: SimConfig | None = None) -> OnboardStep:
    """The onboard step of a trained student (``vicdata.policies.student.Student``) in the
    simulator configuration ``cfg`` (default: the student's own, else the defaults)."""
    cfg = cfg or SimConfig()
    pipe = student.pipeline
    sources = pipe.sources
    bad = [s for s in sources if s not in SIGNALS]
    if bad:
        raise ExportError(f"{student.name}: its pipeline reads {bad}, which a vehicle does not measure "
                          f"(deployable signals: {', '.join(SIGNALS)}); it cannot be exported")
    inputs, offset = [], 0
    for s in sources:
        size = _DIMS[s]
        inputs.append({"signal": s, "offset": offset, "size": size, "names": _NAMES.get(s), "doc": SIGNALS[s]})
        offset += size
    where = {i["signal"]: i["offset"] for i in inputs}
    feats = []
    for f, a, hp, ha in zip(pipe.spec["features"], pipe.alphas, pipe.highpass, pipe.highpass_alphas):
        if f["source"] in CONTACT_SOURCES:
            comp = f["source"].split(".", 1)[1]
            entry = {"name": f["name"], "kind": "contact", "component": comp, "index": int(f.get("index", 0))}
        else:
            entry = {"name": f["name"], "kind": "input", "input": where[f["source"]] + int(f.get("index", 0))}
        entry["power"] = int(f.get("power", 1))
        entry["alpha"] = float(a)
        entry["highpass_alpha"] = float(ha) if hp else None
        entry["divide"] = ({"by": pipe.base_names.index(f["divide_by"]), "floor": float(f["divide_floor"]),
                            "power": int(f.get("divide_power", 1))} if f.get("divide_by") else None)
        entry["log_floor"] = float(f.get("log_floor", 0.0))
        feats.append(entry)
    module = student.module
    arch = student.config["architecture"]
    sd = {k: v.detach().double().numpy() for k, v in module.state_dict().items()}
    if arch["type"] == "mlp":
        linears = [m for m in list(module.body) + [module.head] if hasattr(m, "weight")]
        layers = [(lin.weight.detach().double().numpy(), lin.bias.detach().double().numpy()) for lin in linears]
        slope = float(arch.get("negative_slope", 0.01))
    elif arch["type"] == "sklearn-ridge":
        layers = [(sd["weight"], sd["bias"])]
        slope = 0.0
    else:  # pragma: no cover - build() refuses other types
        raise ExportError(f"{student.name}: architecture {arch['type']!r} cannot be exported")
    ctrl: ControllerConfig = cfg.controller
    dt = cfg.task.control_dt
    if abs(1.0 / dt - pipe.fps) > 1e-6:
        raise ExportError(f"{student.name}: pipeline at {pipe.fps} Hz but the controller runs at {1 / dt:g} Hz")
    return OnboardStep(
        name=student.name, inputs=inputs, features=feats,
        mean=sd["mean"], std=sd["std"],
        model=arch["type"], layers=layers, negative_slope=slope,
        output_alpha=float(student.output_alpha),
        gain_alpha=lowpass_alpha(ctrl.gain_cutoff_hz, dt),
        slew_step=float(ctrl.gain_slew_per_s * dt),
        gain_low=np.array([ctrl.k_l_range[0], ctrl.k_a_range[0]], dtype=float),
        gain_high=np.array([ctrl.k_l_range[1], ctrl.k_a_range[1]], dtype=float),
        initial_gains=np.array([0.5, 0.5]),
        tool_mass=float(pipe.spec["contact"]["tool_mass"]), tool_arm=float(pipe.spec["contact"]["tool_arm"]),
        fps=float(pipe.fps),
        window=({"taps": pipe.history[0], "stride": pipe.history[1], "spacing_s": pipe.spec["history"]["spacing_s"]}
                if pipe.history else None),
        provenance={"model": student.name, "training": student.config.get("training"),
                    "dataset": student.config.get("dataset"), "pipeline": pipe.to_dict(),
                    "gravity": GRAVITY})


def python_gains(student, step: OnboardStep, signals: dict[str, np.ndarray], cfg: SimConfig | None = None) -> np.ndarray:
    """The Python reference over one recorded episode (signals (T, ...)): ``Student.act`` tick by
    tick (batch 1), then the simulator's safety layer, in physical units (T, 2)."""

    cfg = cfg or SimConfig()
    T = len(next(iter(signals.values())))
    applied = step.initial_gains[None].copy()
    out = np.empty((T, 2))                  # time 0 on the first tick restarts the student's filters
    for k in range(T):
        obs = {i["signal"]: np.asarray(signals[i["signal"]][k:k + 1], dtype=np.float64) for i in step.inputs}
        obs["time"] = np.array([[k / step.fps]])
        command = student.act(obs)
        applied = filter_gains(applied, command, cfg.controller, cfg.task.control_dt)
        out[k] = step.gain_low + applied[0] * (step.gain_high - step.gain_low)
    return out


def pack_inputs(inputs: list[dict], signals: dict[str, np.ndarray]) -> np.ndarray:
    """(T, N_INPUTS) input rows from recorded signals (T, ...) in an export's input order
    (``OnboardStep.inputs`` or ``policy.json["inputs"]``)."""
    return np.concatenate([np.asarray(signals[i["signal"]], dtype=np.float64).reshape(-1, i["size"])
                           for i in inputs], 1)
