"""Adapter: a torch module on features of the observation as a policy."""
from __future__ import annotations

from typing import Callable

import numpy as np
import torch

from vicdata.policies.base import PolicyError


class TorchPolicy:
    """``act(obs) = clip(module(features(obs)), 0, 1)``, run without gradients in float32.

    :param module: maps (B, F) float32 inputs to (B, 2) normalised gains.
    :param features: maps the batched observation dict to a (B, F) array (the feature pipeline).
    """

    def __init__(self, module: torch.nn.Module, features: Callable[[dict], np.ndarray], name: str = "torch"):
        self.module, self.features, self.name = module.eval(), features, name

    def act(self, observation: dict[str, np.ndarray]) -> np.ndarray:
        x = torch.as_tensor(np.asarray(self.features(observation), dtype=np.float32))
        with torch.no_grad():
            y = self.module(x).detach().cpu().numpy().astype(np.float64)
        if y.ndim != 2 or y.shape[1] != 2:
            raise PolicyError(f"policy {self.name}: module returned shape {y.shape}, expected (B, 2)")
        return np.clip(y, 0.0, 1.0)
