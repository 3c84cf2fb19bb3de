"""``--format onnx``: the onboard step as one ONNX graph, written node by node with ``onnx.helper``.

Inputs ``inputs`` (N_INPUTS) and ``state`` (N_STATE); outputs ``gains`` (2: k_l in N/m, k_a in
N m/rad, after the safety layer) and ``state_out`` (N_STATE). Float32, one tick, no batch axis
(as the C export). ``policy.json`` rides along in ``metadata_props`` (key ``vicdata_policy``).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
try:
    import onnx
    from onnx import TensorProto, helper, numpy_helper
except ImportError:     # the 'export' extra: export.py asks for it (vicdata.extras.require) before building
    onnx = TensorProto = helper = numpy_helper = None

from vicdata.control import rotations as rot
from vicdata.control.impedance import GRAVITY
from vicdata.deploy.onboard import OnboardStep
from vicdata.features.contact import RATIO_LIMIT, RATIO_MIN_NORMAL

OPSET = 17


class _Graph:
    """A tiny builder: every call adds one node and returns its output name."""

    def __init__(self):
        self.nodes, self.inits, self._n = [], [], 0

    def const(self, value, dtype=np.float32) -> str:
        self._n += 1
        name = f"c{self._n}"
        self.inits.append(numpy_helper.from_array(np.asarray(value, dtype=dtype), name))
        return name

    def op(self, kind: str, *inputs: str, **attrs) -> str:
        self._n += 1
        out = f"{kind.lower()}{self._n}"
        self.nodes.append(helper.make_node(kind, list(inputs), [out], **attrs))
        return out

    def take(self, x: str, index) -> str:
        """Elements ``index`` (a list) of the 1-D tensor ``x`` -> 1-D."""
        return self.op("Gather", x, self.const(np.asarray(index, dtype=np.int64), np.int64), axis=0)

    def clip(self, x: str, lo: float, hi: float) -> str:
        return self.op("Clip", x, self.const(lo), self.const(hi))


def _contact(g: _Graph, step: OnboardStep, inputs: str, order: list[str]) -> tuple[str, dict[str, int], int]:
    """The contact-frame quantities the features use (``order``: their components in feature
    order), as one vector, and where each sits: the forces first (in feature order; normal and
    friction always, the ratio needs them), then the ratio and the moment (3) if used."""
    needed = set(order)
    w = next(i["offset"] for i in step.inputs if i["signal"] == "wrench")
    q = next(i["offset"] for i in step.inputs if i["signal"] == "quaternion")
    # R = reshape(C^T (q_I q_J)): the quadratic form of control/rotations.py
    qq = g.op("Mul", g.take(inputs, list(q + rot._I)), g.take(inputs, list(q + rot._J)))
    R = g.op("Reshape", g.op("MatMul", qq, g.const(rot._C)), g.const(np.array([3, 3], dtype=np.int64), np.int64))
    # the tool's weight in body axes, R^T (0, 0, -g) m = m (-g) R[2, :], straight from qq
    weight = g.op("MatMul", qq, g.const(rot._C[:, 6:9] * (-GRAVITY * step.tool_mass)))
    # u = R (f + weight) = -(the wall's force on the tool): normal = u_x, friction = u_z, lateral = -u_y
    u = g.op("MatMul", R, g.op("Add", g.take(inputs, [w, w + 1, w + 2]), weight))
    axes = {"normal": (0, 1.0), "friction": (2, 1.0), "lateral": (1, -1.0)}
    first = [c for c in order if c in axes] + [c for c in ("normal", "friction") if c not in order]
    forces = g.take(u, [axes[c][0] for c in first])
    signs = [axes[c][1] for c in first]
    parts = [forces if all(v == 1.0 for v in signs) else g.op("Mul", forces, g.const(signs))]
    slots = {c: k for k, c in enumerate(first)}
    if "ratio" in needed:
        normal, friction = g.take(parts[0], [slots["normal"]]), g.take(parts[0], [slots["friction"]])
        pressing = g.op("Greater", normal, g.const([RATIO_MIN_NORMAL]))
        safe = g.op("Where", pressing, normal, g.const([1.0]))
        parts.append(g.op("Where", pressing, g.clip(g.op("Div", friction, safe), -RATIO_LIMIT, RATIO_LIMIT),
                          g.const([0.0])))
        slots["ratio"] = len(first)
    if "moment" in needed:
        arm_cross = g.op("Mul", g.take(weight, [0, 2, 1]), g.const([0.0, step.tool_arm, -step.tool_arm]))  # -(arm x w)
        mb = g.op("Sub", arm_cross, g.take(inputs, [w + 3, w + 4, w + 5]))
        slots["moment"] = len(first) + len(parts) - 1
        parts.append(g.op("MatMul", R, mb))
    size = len(first) + (1 if "ratio" in needed else 0) + (3 if "moment" in needed else 0)
    return (g.op("Concat", *parts, axis=0) if len(parts) > 1 else parts[0]), slots, size


def build(step: OnboardStep) -> onnx.ModelProto:
    g = _Graph()
    nf = step.n_features
    inputs, state = "inputs", "state"
    direct = [f["input"] for f in step.features if f["kind"] == "input"]
    needed = [f["component"] for f in step.features if f["kind"] == "contact"]
    pieces, order = [], []
    if direct:
        pieces.append(g.take(inputs, direct))
    slots, size = {}, len(direct)
    if needed:
        vec, slots, n = _contact(g, step, inputs, needed)
        pieces.append(vec)
        size += n
    k = 0
    for f in step.features:                   # where each feature sits in Concat(direct, contact)
        if f["kind"] == "input":
            order.append(k)
            k += 1
        else:
            order.append(len(direct) + slots[f["component"]] + (f["index"] if f["component"] == "moment" else 0))
    joined = g.op("Concat", *pieces, axis=0) if len(pieces) > 1 else pieces[0]
    raw = joined if order == list(range(size)) else g.take(joined, order)
    # the state in one Split: feature filter, its flag, output filter, its flag, applied gains
    # (then the high-pass references, if any)
    hp = step.highpassed
    fs, started, os_, ostarted, prev, hs = (f"state_{k}" for k in range(6))
    sizes, outs = [nf, 1, 2, 1, 2], [fs, started, os_, ostarted, prev]
    if hp:
        sizes.append(len(hp))
        outs.append(hs)
    line = "state_line"
    if step.window:
        sizes.append(step.line_length * nf)
        outs.append(line)
    g.nodes.append(helper.make_node("Split", [state, g.const(np.array(sizes, dtype=np.int64), np.int64)],
                                    outs, axis=0))

    # the pipeline's low-pass, started at the first tick: a = 1 - (1 - alpha) started (a = 1 at the start)
    def lowpass(x_prev: str, x: str, alpha: np.ndarray, flag: str) -> str:
        a = g.op("Sub", g.const(np.ones_like(alpha)), g.op("Mul", g.const(1.0 - alpha), flag))
        return g.op("Add", x_prev, g.op("Mul", a, g.op("Sub", x, x_prev)))

    if hp:                                    # x - slow mean on the high-passed features: x - M ref
        hs_new = lowpass(hs, g.take(raw, hp), np.array([step.features[j]["highpass_alpha"] for j in hp]), started)
        scatter = np.zeros((nf, len(hp)))
        scatter[hp, range(len(hp))] = 1.0
        raw = g.op("Sub", raw, g.op("MatMul", g.const(scatter), hs_new))
    square = np.array([f.get("power", 1) == 2 for f in step.features], dtype=float)
    if square.any():                          # x^p as x * (m x + 1 - m), m = 1 where p = 2
        raw = g.op("Mul", raw, g.op("Add", g.op("Mul", g.const(square), raw), g.const(1.0 - square)))

    fs_new = lowpass(fs, raw, np.array([f["alpha"] for f in step.features]), started)
    feat = fs_new
    divs = [(j, f["divide"]) for j, f in enumerate(step.features) if f.get("divide")]
    if divs:                                  # x / max(D x + c, floor)^p; D picks each divisor, c = 1 elsewhere
        pick, one, floor, power = np.zeros((nf, nf)), np.ones(nf), np.full(nf, 1.0), np.ones(nf)
        for j, d in divs:
            pick[j, d["by"]], one[j], floor[j], power[j] = 1.0, 0.0, d["floor"], d["power"]
        den = g.op("Max", g.op("Add", g.op("MatMul", g.const(pick), fs_new), g.const(one)), g.const(floor))
        if (power == 2).any():                # den^p as den * (m den + 1 - m), m = 1 where p = 2
            m = (power == 2).astype(float)
            den = g.op("Mul", den, g.op("Add", g.op("Mul", g.const(m), den), g.const(1.0 - m)))
        feat = g.op("Div", feat, den)
    logs = np.array([f.get("log_floor", 0.0) > 0.0 for f in step.features], dtype=float)
    if logs.any():                            # m log(max(x, floor)) + (1 - m) x, floor 1 where unused
        floor = np.array([f["log_floor"] if f.get("log_floor", 0.0) > 0.0 else 1.0 for f in step.features])
        logged = g.op("Log", g.op("Max", feat, g.const(floor)))
        feat = g.op("Add", g.op("Mul", g.const(logs), logged), g.op("Mul", g.const(1.0 - logs), feat))
    if step.window:                           # the history window from the delay line (newest first)
        n_line = step.line_length
        fresh = g.op("Tile", feat, g.const(np.array([n_line], dtype=np.int64), np.int64))
        past = g.op("Add", g.op("Mul", line, started), g.op("Mul", fresh, g.op("Sub", g.const([1.0]), started)))
        full = g.op("Concat", feat, past, axis=0)            # full[m F + j]: feature j, m ticks ago
        lags = [k * step.window["stride"] for k in range(step.window["taps"])]
        line_new = g.take(full, list(range(n_line * nf)))
        feat = g.take(full, [m * nf + j for m in lags for j in range(nf)])
    # the network, the input normalisation folded into its first layer (W / std, b - W mean / std)
    h = g.op("Unsqueeze", feat, g.const(np.array([0], dtype=np.int64), np.int64))
    for k, (W, b) in enumerate(step.layers):
        if k == 0:
            W, b = W / step.std, b - (W / step.std) @ step.mean
        h = g.op("Gemm", h, g.const(W), g.const(b), transB=1)
        if k < len(step.layers) - 1:
            h = g.op("LeakyRelu", h, alpha=float(step.negative_slope))
    h = g.op("Squeeze", h, g.const(np.array([0], dtype=np.int64), np.int64))
    y = g.op("Sigmoid", h) if step.model == "mlp" else g.clip(h, 0.0, 1.0)
    # the model's output low-pass, started at the first command
    cmd = lowpass(os_, y, np.full(2, step.output_alpha), ostarted)
    # the safety layer (control/gains.py): hold on a NaN command (the only non-finite value a
    # bounded output can take), bounds, low-pass, slew
    c = g.op("Where", g.op("IsNaN", cmd), prev, g.clip(cmd, 0.0, 1.0))
    change = g.clip(g.op("Mul", g.const([step.gain_alpha] * 2), g.op("Sub", c, prev)), -step.slew_step, step.slew_step)
    applied = g.op("Add", prev, change)
    g.nodes.append(helper.make_node("Add", [g.const(step.gain_low),
                                            g.op("Mul", applied, g.const(step.gain_high - step.gain_low))], ["gains"]))
    one = g.const([1.0])
    g.nodes.append(helper.make_node("Concat", [fs_new, one, cmd, one, applied] + ([hs_new] if hp else [])
                                    + ([line_new] if step.window else []),
                                    ["state_out"], axis=0))
    graph = helper.make_graph(
        g.nodes, f"vicdata_policy_{step.name}",
        [helper.make_tensor_value_info("inputs", TensorProto.FLOAT, [step.n_inputs]),
         helper.make_tensor_value_info("state", TensorProto.FLOAT, [step.n_state])],
        [helper.make_tensor_value_info("gains", TensorProto.FLOAT, [2]),
         helper.make_tensor_value_info("state_out", TensorProto.FLOAT, [step.n_state])],
        initializer=g.inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", OPSET)],
                              producer_name="vicdata export-policy")
    model.ir_version = 8
    doc = step.document()
    helper.set_model_props(model, {"vicdata_policy": json.dumps(doc, sort_keys=True),
                                   "n_inputs": str(step.n_inputs), "n_state": str(step.n_state),
                                   "fps": f"{step.fps:g}", "initial_state": json.dumps(doc["initial_state"])})
    onnx.checker.check_model(model)
    return model


def write_onnx(step: OnboardStep, out: Path) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / "policy.onnx"
    onnx.save(build(step), str(path))
    return path
