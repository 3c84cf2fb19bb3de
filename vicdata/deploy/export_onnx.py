"""``--format onnx``: the onboard step as one ONNX graph, written node by node with ``onnx.helper``.

Inputs ``inputs`` (N_INPUTS) and ``state`` (N_STATE); outputs ``gains`` (2: k_l in N/m, k_a in
N m/rad, after the safety layer) and ``state_out`` (N_STATE). Float32, one tick, no batch axis
(as the C export). ``policy.json`` rides along in ``metadata_props`` (key ``vicdata_policy``).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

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


def _contact(g: _Graph, step: OnboardStep, inputs: str) -> dict[str, str]:
    w = next(i["offset"] for i in step.inputs if i["signal"] == "wrench")
    q = next(i["offset"] for i in step.inputs if i["signal"] == "quaternion")
    f, t = g.take(inputs, [w, w + 1, w + 2]), g.take(inputs, [w + 3, w + 4, w + 5])
    qw, qx, qy, qz = (g.take(inputs, [q + k]) for k in range(4))
    mul, add, sub = (lambda a, b: g.op("Mul", a, b)), (lambda a, b: g.op("Add", a, b)), (lambda a, b: g.op("Sub", a, b))
    two = g.const([2.0])
    ww, xx, yy, zz = mul(qw, qw), mul(qx, qx), mul(qy, qy), mul(qz, qz)
    xy, xz, yz, wx, wy, wz = mul(qx, qy), mul(qx, qz), mul(qy, qz), mul(qw, qx), mul(qw, qy), mul(qw, qz)
    entries = [sub(sub(add(ww, xx), yy), zz), mul(two, sub(xy, wz)), mul(two, add(xz, wy)),
               mul(two, add(xy, wz)), sub(sub(add(ww, yy), xx), zz), mul(two, sub(yz, wx)),
               mul(two, sub(xz, wy)), mul(two, add(yz, wx)), sub(sub(add(ww, zz), xx), yy)]
    R = g.op("Reshape", g.op("Concat", *entries, axis=0), g.const(np.array([3, 3], dtype=np.int64), np.int64))
    row2 = g.op("Gather", R, g.const(np.array(2, dtype=np.int64), np.int64), axis=0)        # R[2, :]
    weight = mul(row2, g.const([-GRAVITY * step.tool_mass] * 3))                               # R^T (0, 0, -g) m
    fb = sub(g.op("Neg", f), weight)
    arm_cross = mul(g.take(weight, [0, 2, 1]), g.const([0.0, step.tool_arm, -step.tool_arm]))  # -(arm x weight)
    mb = add(g.op("Neg", t), arm_cross)
    force, moment = g.op("MatMul", R, fb), g.op("MatMul", R, mb)
    normal, friction = g.op("Neg", g.take(force, [0])), g.op("Neg", g.take(force, [2]))
    pressing = g.op("Greater", normal, g.const([RATIO_MIN_NORMAL]))
    safe = g.op("Where", pressing, normal, g.const([1.0]))
    ratio = g.op("Where", pressing, g.clip(g.op("Div", friction, safe), -RATIO_LIMIT, RATIO_LIMIT), g.const([0.0]))
    return {"normal": normal, "friction": friction, "lateral": g.take(force, [1]), "ratio": ratio,
            "moment": moment}


def build(step: OnboardStep) -> onnx.ModelProto:
    g = _Graph()
    nf = step.n_features
    inputs, state = "inputs", "state"
    contact = _contact(g, step, inputs) if any(f["kind"] == "contact" for f in step.features) else {}
    cols = []
    for f in step.features:
        if f["kind"] == "input":
            cols.append(g.take(inputs, [f["input"]]))
        elif f["component"] == "moment":
            cols.append(g.take(contact["moment"], [f["index"]]))
        else:
            cols.append(contact[f["component"]])
    raw = g.op("Concat", *cols, axis=0)
    # the pipeline's low-pass, started at the first tick
    fs, started = g.take(state, list(range(nf))), g.take(state, [nf])
    alpha = g.const([f["alpha"] for f in step.features])
    filtered = g.op("Add", fs, g.op("Mul", alpha, g.op("Sub", raw, fs)))
    fs_new = g.op("Where", g.op("Greater", started, g.const([0.5])), filtered, raw)
    # normalisation and the network
    h = g.op("Div", g.op("Sub", fs_new, g.const(step.mean)), g.const(step.std))
    for k, (W, b) in enumerate(step.layers):
        h = g.op("Add", g.op("MatMul", h, g.const(W.T)), g.const(b))
        if k < len(step.layers) - 1:
            h = g.op("LeakyRelu", h, alpha=float(step.negative_slope))
    y = g.op("Sigmoid", h) if step.model == "mlp" else g.clip(h, 0.0, 1.0)
    # the model's output low-pass, started at the first command
    os_, ostarted = g.take(state, [nf + 1, nf + 2]), g.take(state, [nf + 3])
    o_filtered = g.op("Add", os_, g.op("Mul", g.const([step.output_alpha] * 2), g.op("Sub", y, os_)))
    cmd = g.op("Where", g.op("Greater", ostarted, g.const([0.5])), o_filtered, y)
    # the safety layer (control/gains.py): hold on a non-finite command, bounds, low-pass, slew
    prev = g.take(state, [nf + 4, nf + 5])
    bad = g.op("Or", g.op("IsNaN", cmd), g.op("IsInf", cmd))
    c = g.op("Where", bad, prev, g.clip(cmd, 0.0, 1.0))
    change = g.clip(g.op("Mul", g.const([step.gain_alpha] * 2), g.op("Sub", c, prev)), -step.slew_step, step.slew_step)
    applied = g.op("Add", prev, change)
    gains = g.op("Add", g.const(step.gain_low), g.op("Mul", applied, g.const(step.gain_high - step.gain_low)))
    one = g.const([1.0])
    state_out = g.op("Concat", fs_new, one, cmd, one, applied, axis=0)
    g.nodes.append(helper.make_node("Identity", [gains], ["gains"]))
    g.nodes.append(helper.make_node("Identity", [state_out], ["state_out"]))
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
