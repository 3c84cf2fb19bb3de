"""``vicdata export-policy`` and the runners that execute an export: onnxruntime, compiled C."""
from __future__ import annotations

import ctypes
import json
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from vicdata.deploy.export_c import write_c
from vicdata.deploy.export_onnx import write_onnx
from vicdata.deploy.onboard import ExportError, from_student
from vicdata.policies.student import Student, is_model_dir
from vicdata.extras import require

FORMATS = ("onnx", "c")


def load_student(model: str | Path):
    """A student from a model directory, or one line saying why this cannot be exported."""

    text = str(model)
    if text in ("teacher", "grid") or text.startswith("constant:"):
        raise ExportError(f"{text}: not a trained model directory; the handcrafted teacher reads privileged "
                          "simulator state (friction, the surface ahead) and a constant needs no export")
    if not is_model_dir(text):
        raise ExportError(f"{text}: not a model directory (expected config.json and model.safetensors)")
    return Student.from_pretrained(text)


def export_policy(model: str | Path, formats: list[str], out: str | Path) -> dict:
    """Write ``policy.json`` and each format's files to ``out``; returns the document."""
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ExportError(f"--format {','.join(formats)}: expected onnx, c or onnx,c")
    student = load_student(model)
    step = from_student(student)
    out = Path(out)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    except OSError as exc:
        raise ExportError(f"{out}: cannot write there ({exc.strerror})") from None
    try:
        doc = step.document()
        doc["files"] = []
        if "onnx" in formats:
            require("onnx", "--format onnx")
            doc["files"].append(write_onnx(step, staging).name)
        if "c" in formats:
            doc["files"] += [p.name for p in write_c(step, staging)]
        (staging / "policy.json").write_text(json.dumps(doc, indent=1, sort_keys=True))
        if out.exists():
            if not out.is_dir() or (any(out.iterdir()) and not (out / "policy.json").exists()):
                raise ExportError(f"{out}: exists and is not an export directory; choose another --out")
            shutil.rmtree(out)
        staging.chmod(0o755)
        staging.rename(out)
    except OSError as exc:
        raise ExportError(f"{out}: cannot write there ({exc.strerror})") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return doc


def read_export(directory: str | Path) -> dict:
    path = Path(directory) / "policy.json"
    if not path.is_file():
        raise ExportError(f"{directory}: not an export directory (no policy.json)")
    return json.loads(path.read_text())


class OnnxRunner:
    """One tick at a time under onnxruntime (one thread), inputs and outputs bound once to
    numpy buffers (``run_with_iobinding``: a third less call overhead than ``run``)."""

    def __init__(self, directory: str | Path):
        ort = require("onnxruntime", "running an ONNX export")

        self.doc = read_export(directory)
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = opts.inter_op_num_threads = 1
        self.session = ort.InferenceSession(str(Path(directory) / "policy.onnx"), opts,
                                            providers=["CPUExecutionProvider"])
        n_in, n_state = self.doc["n_inputs"], self.doc["n_state"]
        self._x, self._s = np.zeros(n_in, dtype=np.float32), np.zeros(n_state, dtype=np.float32)
        self._g, self._so = np.zeros(2, dtype=np.float32), np.zeros(n_state, dtype=np.float32)
        self._io = self.session.io_binding()
        for name, buf in (("inputs", self._x), ("state", self._s)):
            self._io.bind_ortvalue_input(name, ort.OrtValue.ortvalue_from_numpy(buf))
        for name, buf in (("gains", self._g), ("state_out", self._so)):
            self._io.bind_ortvalue_output(name, ort.OrtValue.ortvalue_from_numpy(buf))

    def reset(self) -> np.ndarray:
        return np.array(self.doc["initial_state"], dtype=np.float32)

    def step(self, inputs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._x[:] = inputs
        self._s[:] = state
        self.session.run_with_iobinding(self._io)
        return self._g.copy(), self._so.copy()


def compile_c(directory: str | Path, out: Path | None = None) -> Path:
    """``libvicdata_policy.so`` built from the export's C with the system compiler."""
    directory = Path(directory)
    out = out or directory / "libvicdata_policy.so"
    cmd = ["cc", "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-shared", "-fPIC",
           "-o", str(out), str(directory / "vicdata_policy.c"), "-lm"]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise ExportError(f"{directory / 'vicdata_policy.c'}: cc failed: {res.stderr.strip().splitlines()[:3]}")
    return out


class CRunner:
    """The compiled C through ctypes (for parity; latency is measured in C itself)."""

    def __init__(self, directory: str | Path):
        self.doc = read_export(directory)
        self._tmp = tempfile.mkdtemp(prefix="vicdata-c-")
        self.lib = ctypes.CDLL(str(compile_c(directory, Path(self._tmp) / "libvicdata_policy.so")))
        f = ctypes.POINTER(ctypes.c_float)
        self.lib.vicdata_policy_reset.argtypes = [f]
        self.lib.vicdata_policy_step.argtypes = [f, f, f]
        self._ptr = lambda a: a.ctypes.data_as(f)         # noqa: E731

    def reset(self) -> np.ndarray:
        s = np.zeros(self.doc["n_state"], dtype=np.float32)
        self.lib.vicdata_policy_reset(self._ptr(s))
        return s

    def step(self, inputs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.ascontiguousarray(inputs, dtype=np.float32)
        s = state.copy()
        g = np.zeros(2, dtype=np.float32)
        self.lib.vicdata_policy_step(self._ptr(x), self._ptr(s), self._ptr(g))
        return g, s

    def __del__(self):
        shutil.rmtree(getattr(self, "_tmp", ""), ignore_errors=True)


def run_episode(runner, rows: np.ndarray) -> np.ndarray:
    """Gains (T, 2) of ``runner`` over input rows (T, N_INPUTS), state carried from a reset."""
    state = runner.reset()
    out = np.empty((len(rows), 2))
    for k, row in enumerate(rows):
        g, state = runner.step(row, state)
        out[k] = g
    return out
