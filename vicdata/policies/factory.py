"""Policy strings -> policies: the one factory every command uses.

``teacher`` | ``constant:KL,KA`` | a model directory (a student or an RL teacher) |
``lerobot:CHECKPOINT_DIR`` | ``onnx:DIR`` / ``c:DIR`` (an export flown through onnxruntime or its
compiled C); ``grid`` expands to the nine grid constants. The interface itself
(:class:`vicdata.policies.Policy`, :class:`vicdata.policies.PolicyError`) is
:mod:`vicdata.policies.base`. The layers below (the simulator, datasets) receive policy objects.
"""
from __future__ import annotations

import difflib
from pathlib import Path

from vicdata.data.home import resolve_model, shipped_models
from vicdata.policies.base import Policy, PolicyError
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.exported import ExportPolicy
from vicdata.policies.lerobot_policy import LeRobotPolicy
from vicdata.policies.student import Student
from vicdata.policies.teacher import HandcraftedTeacher

GRID_LEVELS = {"low": 0.0, "mid": 0.5, "high": 1.0}
"""The grid constants' normalised gain levels (``grid``: every k_l level with every k_a level)."""


def expand_policies(specs) -> list[str]:
    """``grid`` -> the 3 x 3 constant grid (low/mid/high k_l x low/mid/high k_a); other strings
    kept; repeats dropped, first occurrence kept."""
    out = []
    for s in specs:
        if s == "grid":
            out += [f"constant:{kl:g},{ka:g}" for kl in GRID_LEVELS.values() for ka in GRID_LEVELS.values()]
        else:
            out.append(s)
    return list(dict.fromkeys(out))


def parse_policy(text: str) -> Policy:
    """``teacher`` | ``teacher:reactive`` | ``teacher:KEY=VALUE/...`` (the teacher with some
    parameters changed: :meth:`HandcraftedTeacher.from_spec`) | ``constant:KL,KA`` (KL, KA in [0, 1]) | a model
    directory or a shipped model's name (a student) | ``lerobot:CHECKPOINT_DIR`` (a LeRobot
    pretrained-model directory) | ``onnx:DIR`` or ``c:DIR`` (an export directory, or a shipped
    model's name for its ``export/``: flown through onnxruntime or the compiled C)."""

    text = str(text).strip()
    kind, _, rest = text.partition(":")
    if kind in ("onnx", "c") and rest:
        return ExportPolicy(kind, resolve_export(rest))
    if text.startswith("lerobot:"):
        return LeRobotPolicy(text[len("lerobot:"):])
    if resolve_model(text).is_dir():
        return Student.from_pretrained(text)
    if text in ("teacher", "handcrafted"):
        return HandcraftedTeacher()
    if text == "teacher:reactive":
        return HandcraftedTeacher.reactive()
    if text.startswith("teacher:"):
        return HandcraftedTeacher.from_spec(text[len("teacher:"):])
    if text.startswith("constant:"):
        body = text[len("constant:"):]
        parts = body.split(",")
        if len(parts) != 2:
            raise PolicyError(f"policy {text!r}: expected constant:KL,KA with two numbers in [0, 1], "
                              f"e.g. constant:0.5,0.5")
        try:
            kl, ka = (float(p) for p in parts)
        except ValueError:
            raise PolicyError(f"policy {text!r}: KL and KA must be numbers in [0, 1]") from None
        return ConstantPolicy(kl, ka)
    raise PolicyError(f"policy {text!r}: expected 'teacher', 'constant:KL,KA' (KL, KA in [0, 1]), "
                      "'teacher:reactive', a model directory, a shipped model's name, lerobot:CHECKPOINT_DIR, "
                      "onnx:EXPORT_DIR or c:EXPORT_DIR "
                      "('handcrafted' is an alias of 'teacher')" + _did_you_mean(text))


def _did_you_mean(text: str) -> str:
    close = difflib.get_close_matches(text, ["teacher", "teacher:reactive", "handcrafted", "grid", *shipped_models()],
                                      n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def resolve_export(name_or_path: str) -> Path:
    """An export directory from a path, a model directory holding ``export/``, or a shipped model's
    name (its ``export/``)."""
    path = resolve_model(name_or_path)
    return path / "export" if (path / "export" / "policy.json").is_file() else path


def teacher_policy(name: str) -> Policy:
    """A dataset's teacher by the name ``vicdata generate`` records (``generate.teacher``):
    ``handcrafted`` (the handcrafted teacher) or any policy string."""
    return parse_policy("teacher" if name == "handcrafted" else name)
