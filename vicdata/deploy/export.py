"""``vicdata export-policy``: a student's whole onboard step as ONNX and/or C (the runners that
execute an export are :mod:`vicdata.policies.exported`)."""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from vicdata import outputs
from vicdata.deploy.export_c import write_c
from vicdata.deploy.export_onnx import write_onnx
from vicdata.deploy.onboard import from_student
from vicdata.policies.exported import ExportError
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


def export_policy(model: str | Path, formats: list[str], out: str | Path, overwrite: bool = False) -> dict:
    """Write ``policy.json`` and each format's files to ``out``; returns the document. An export
    already at ``out`` is replaced only with ``overwrite`` (:mod:`vicdata.outputs`)."""
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ExportError(f"--format {','.join(formats)}: expected onnx, c or onnx,c")
    outputs.claim(out, "export", overwrite, inputs=[model])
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
        staging.chmod(0o755)
        outputs.replace(staging, out, "export")
    except OSError as exc:
        raise ExportError(f"{out}: cannot write there ({exc.strerror})") from None
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return doc
