"""The policy interface: the protocol every controller implements and its error. Policy strings
are turned into policies by :mod:`vicdata.policies.factory`."""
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
    """The batch size B of a batched observation dict."""
    return int(np.asarray(observation["time"]).shape[0])
