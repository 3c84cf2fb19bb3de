"""The policy interface and the parser of policy strings used by every command."""
from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from vicdata.errors import VicdataError


class PolicyError(VicdataError):
    """An invalid policy string or policy output; the message says what was expected."""


@runtime_checkable
class Policy(Protocol):
    name: str

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        """Batched observation dict (each value (B, ...)) -> normalised gains (B, 2) in [0, 1]:
        column 0 the surface-normal stiffness k_l, column 1 the pitch stiffness k_a."""
        ...


def batch_size(observation: dict[str, np.ndarray]) -> int:
    return int(np.asarray(observation["time"]).shape[0])


def parse_policy(text: str) -> Policy:
    """``teacher`` | ``constant:KL,KA`` (KL, KA in [0, 1]) | a model directory (a student) |
    ``lerobot:CHECKPOINT_DIR`` (a LeRobot pretrained-model directory)."""
    from vicdata.policies.constant import ConstantPolicy
    from vicdata.policies.teacher import HandcraftedTeacher

    text = str(text).strip()
    from pathlib import Path
    if text.startswith("lerobot:"):
        from vicdata.policies.lerobot_policy import LeRobotPolicy
        return LeRobotPolicy(text[len("lerobot:"):])
    if Path(text).is_dir():
        from vicdata.learn.student import Student
        return Student.from_pretrained(text)
    if text in ("teacher", "handcrafted"):
        return HandcraftedTeacher()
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
                      "a model directory or lerobot:CHECKPOINT_DIR")
