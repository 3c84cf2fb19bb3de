"""An exported policy (``vicdata export-policy``) flown as a policy: ONNX under onnxruntime, or
the exported C compiled once and called through ctypes.

Nothing of the Python student is used on this path: each control tick packs the raw signals in
``policy.json``'s input order (its units and frames are the simulator's deployable signals),
carries the export's state from tick to tick, and applies the gains the export returns, after
its own safety layer. ``onnx:DIR`` and ``c:DIR`` name them (:mod:`vicdata.policies.factory`).
"""
from __future__ import annotations

import ctypes
import hashlib
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np

from vicdata import documents
from vicdata.data.home import vicdata_home
from vicdata.data.schema import _DIMS
from vicdata.errors import VicdataError
from vicdata.extras import require
from vicdata.sim.episode import DEPLOYABLE_KEYS

FORMAT = "vicdata policy export 1"
DIMS = {k: _DIMS[k] for k in DEPLOYABLE_KEYS if k in _DIMS}
"""The signals an export may read (what a vehicle measures) and their sizes."""
C_FLAGS = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-shared", "-fPIC"]


class ExportError(VicdataError):
    """A model that cannot be exported, an export that cannot run, or an output that cannot be written."""


def read_export(directory: str | Path) -> dict:
    """``policy.json`` of an export directory, checked: one line naming what is wrong."""
    path = Path(directory) / "policy.json"
    if not path.is_file():
        raise ExportError(f"{directory}: not an export directory (no policy.json)")
    doc = documents.load_mapping(path, ExportError, "policy export")
    if doc.get("format") != FORMAT:
        raise ExportError(f"{path}: format {doc.get('format')!r}, expected {FORMAT!r} (re-export with vicdata "
                          "export-policy)")
    for key in ("inputs", "n_inputs", "n_state", "initial_state", "outputs", "state", "fps"):
        if key not in doc:
            raise ExportError(f"{path}: no {key!r} (re-export with vicdata export-policy)")
    _check_types(doc, path)
    check_layout(doc, directory)
    return doc


def _check_types(doc: dict, path: Path) -> None:
    """The types of what running an export reads from its ``policy.json``."""
    def count(v) -> bool:
        return isinstance(v, int) and not isinstance(v, bool) and 0 <= v <= 1 << 20

    def number(v) -> bool:
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    wrong = None
    if not count(doc["n_inputs"]) or not count(doc["n_state"]):
        wrong = "n_inputs / n_state: expected integers in [0, 1048576]"
    elif not (isinstance(doc["inputs"], list) and all(isinstance(i, dict) for i in doc["inputs"])):
        wrong = "inputs: expected a list of mappings"
    elif not (isinstance(doc["initial_state"], list) and all(number(v) for v in doc["initial_state"])):
        wrong = "initial_state: expected a list of numbers"
    elif not (isinstance(doc["state"], list) and all(isinstance(v, dict) for v in doc["state"])):
        wrong = "state: expected a list of mappings"
    elif not number(doc["fps"]) or not doc["fps"] > 0:
        wrong = f"fps: expected a number > 0, got {doc['fps']!r}"
    else:
        gains = doc["outputs"].get("gains") if isinstance(doc["outputs"], dict) else None
        if not (isinstance(gains, list) and len(gains) == 2 and all(
                isinstance(g, dict) and isinstance(g.get("range"), list) and len(g["range"]) == 2
                and all(number(r) for r in g["range"]) and g["range"][1] > g["range"][0] for g in gains)):
            wrong = "outputs.gains: expected two mappings with a range [low, high], low < high"
        else:
            command = next((v for v in doc["state"] if v.get("name") == "output_filter"), None)
            if command is not None and not (count(command.get("offset"))
                                            and command["offset"] + 2 <= doc["n_state"]):
                wrong = f"state: output_filter at offset {command.get('offset')!r}, outside the state's {doc['n_state']} floats"
    if wrong:
        raise ExportError(f"{path}: {wrong} (re-export with vicdata export-policy)")


def check_shapes(declared: dict[str, int], actual: dict[str, int | None], artifact: Path, path: Path) -> None:
    """One line naming ``artifact`` (the ONNX model or the C header) when a size it was built
    with is not the one ``policy.json`` (``path``) declares."""
    for name, n in declared.items():
        if actual.get(name) != n:
            raise ExportError(f"{artifact}: {name} is {actual.get(name)}, but {path} says {n}: the export's files "
                              "disagree (re-export with vicdata export-policy)")


class OnnxRunner:
    """One tick at a time under onnxruntime (one thread), inputs and outputs bound once to
    numpy buffers (``run_with_iobinding``: a third less call overhead than ``run``)."""

    def __init__(self, directory: str | Path):
        ort = require("onnxruntime", "running an ONNX export")
        self.doc = read_export(directory)
        model = Path(directory) / "policy.onnx"
        if not model.is_file():
            raise ExportError(f"{directory}: no policy.onnx (export with --format onnx)")
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = opts.inter_op_num_threads = 1
        try:
            self.session = ort.InferenceSession(str(model), opts, providers=["CPUExecutionProvider"])
        except Exception as exc:          # onnxruntime raises its own types for a damaged model
            raise ExportError(f"{model}: onnxruntime cannot load it ({str(exc).splitlines()[0]})") from None
        n_in, n_state = self.doc["n_inputs"], self.doc["n_state"]

        def size(args) -> dict[str, int | None]:
            return {a.name: (a.shape[0] if len(a.shape) == 1 and isinstance(a.shape[0], int) else None) for a in args}
        check_shapes({"inputs": n_in, "state": n_state, "gains": 2, "state_out": n_state},
                     {**size(self.session.get_inputs()), **size(self.session.get_outputs())}, model,
                     Path(directory) / "policy.json")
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


def compiler() -> str:
    """The C compiler: ``$CC``, else ``cc``; one line when there is none."""
    cc = os.environ.get("CC", "cc")
    if shutil.which(cc) is None:
        raise ExportError(f"no C compiler {cc!r} on this machine: install one (Debian: apt-get install gcc) "
                          "or set CC to fly or check a C export")
    return cc


def compile_c(directory: str | Path, out: Path | None = None, cc: str | None = None,
              flags: list[str] | None = None) -> Path:
    """A shared library built from the export's C. Without ``out``, built once per source, compiler
    and flags, in ``$VICDATA_HOME/cache/c/<sha256>/`` (later calls reuse it)."""
    directory = Path(directory)
    src = directory / "vicdata_policy.c"
    if not src.is_file():
        raise ExportError(f"{directory}: no vicdata_policy.c (export with --format c)")
    cc = cc or compiler()
    flags = flags or C_FLAGS
    if out is None:
        key = hashlib.sha256(b"\0".join([src.read_bytes(), (directory / "vicdata_policy.h").read_bytes()
                                         if (directory / "vicdata_policy.h").is_file() else b"",
                                         cc.encode(), " ".join(flags).encode()])).hexdigest()[:20]
        out = vicdata_home() / "cache" / "c" / key / "libvicdata_policy.so"
        if out.is_file():
            return out
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.{os.getpid()}")
    res = subprocess.run([cc, *flags, "-o", str(partial), str(src), "-lm"], capture_output=True, text=True)
    if res.returncode != 0:
        partial.unlink(missing_ok=True)
        raise ExportError(f"{src}: {cc} failed: {res.stderr.strip().splitlines()[:3]}")
    partial.replace(out)                   # atomic: a reader never loads a half-written library
    return out


class CRunner:
    """The export's C, compiled once (:func:`compile_c`), one tick per call through ctypes."""

    def __init__(self, directory: str | Path, library: Path | None = None):
        self.doc = read_export(directory)
        header = Path(directory) / "vicdata_policy.h"
        if header.is_file():                  # (without one, compiling says what is missing)
            text = documents.read_text(header, ExportError, "C header")
            defined = {m[1]: int(m[2]) for m in re.finditer(r"#define VICDATA_POLICY_(N_INPUTS|N_STATE) (\d+)", text)}
            check_shapes({"N_INPUTS": self.doc["n_inputs"], "N_STATE": self.doc["n_state"]}, defined, header,
                         Path(directory) / "policy.json")
        self.lib = ctypes.CDLL(str(library or compile_c(directory)))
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


def run_episode(runner, rows: np.ndarray) -> np.ndarray:
    """Gains (T, 2) of ``runner`` over input rows (T, N_INPUTS), state carried from a reset."""
    state = runner.reset()
    out = np.empty((len(rows), 2))
    for k, row in enumerate(rows):
        g, state = runner.step(row, state)
        out[k] = g
    return out


RUNNERS = {"onnx": OnnxRunner, "c": CRunner}


def check_layout(doc: dict, directory: str | Path) -> None:
    """One line when an export reads a signal the simulator does not give, of another size, or
    expects another number of inputs or state floats than its own layout says."""
    where = f"{directory}/policy.json"
    offset = 0
    for i in doc["inputs"]:
        if not isinstance(i.get("signal"), str) or i["signal"] not in DIMS:
            raise ExportError(f"{where}: input {i.get('signal')!r} is not a signal the simulator gives "
                              f"({', '.join(DIMS)}): an export for another input layout")
        if i.get("size") != DIMS[i["signal"]] or i.get("offset") != offset:
            raise ExportError(f"{where}: input {i['signal']!r} at offset {i.get('offset')} of size {i.get('size')}, "
                              f"expected offset {offset} and size {DIMS[i['signal']]}: an export for another input "
                              "layout")
        offset += DIMS[i["signal"]]
    if doc["n_inputs"] != offset or len(doc["initial_state"]) != doc["n_state"]:
        raise ExportError(f"{where}: n_inputs {doc['n_inputs']} / n_state {doc['n_state']} do not match its inputs "
                          f"({offset}) and initial_state ({len(doc['initial_state'])})")


class ExportPolicy:
    """An export flown in the simulator's closed loop (``onnx:DIR`` or ``c:DIR``).

    Per episode of a batch it keeps the export's state; an episode restarts it where its
    observation's time is 0. ``act`` returns the export's command (its output filter's state, what
    the reward's action term prices) and leaves the gains it applied, after its own safety layer,
    in :attr:`last_applied` (normalised from the physical gains it returned with the ranges of
    ``policy.json``): the simulator applies those instead of running its safety layer again."""

    applies_safety_layer = True

    def __init__(self, kind: str, directory: str | Path):
        if kind not in RUNNERS:
            raise ExportError(f"{kind}:{directory}: expected onnx:DIR or c:DIR")
        self.kind, self.directory = kind, Path(directory)
        doc = self.doc = read_export(directory)
        check_layout(doc, self.directory)              # before compiling or loading anything
        self.runner = RUNNERS[kind](directory)
        self.name = f"{kind}:{doc.get('name', self.directory.name)}"
        ranges = [o["range"] for o in doc["outputs"]["gains"]]
        self._low = np.array([r[0] for r in ranges], dtype=np.float64)
        self._span = np.array([r[1] - r[0] for r in ranges], dtype=np.float64)
        command = next((s for s in doc["state"] if s.get("name") == "output_filter"), None)
        if command is None:
            raise ExportError(f"{directory}/policy.json: no output_filter in its state layout")
        self._command = slice(command["offset"], command["offset"] + 2)
        self._states: list[np.ndarray] = []
        self.last_applied: np.ndarray | None = None

    def __getstate__(self):                  # to a worker process: rebuilt there (a session or a library
        return {"kind": self.kind, "directory": str(self.directory)}     # handle does not pickle)

    def __setstate__(self, state):
        self.__init__(state["kind"], state["directory"])

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        rows = np.concatenate([np.asarray(observation[i["signal"]], dtype=np.float64).reshape(-1, i["size"])
                               for i in self.doc["inputs"]], 1)
        start = np.asarray(observation["time"]).reshape(-1) == 0.0
        if len(self._states) != len(rows):
            self._states = [self.runner.reset() for _ in rows]
        command, applied = np.empty((len(rows), 2)), np.empty((len(rows), 2))
        for b, row in enumerate(rows):
            if start[b]:
                self._states[b] = self.runner.reset()
            gains, self._states[b] = self.runner.step(row, self._states[b])
            applied[b] = (gains - self._low) / self._span
            command[b] = self._states[b][self._command]
        self.last_applied = applied
        return command
