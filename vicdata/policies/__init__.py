"""Policies: ``act(observation) -> action in [0, 1]^2`` on batched observation dicts (policy
strings -> policies: :func:`vicdata.policies.factory.parse_policy`)."""
import importlib

from vicdata.policies.base import Policy, PolicyError
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.teacher import HandcraftedTeacher

__all__ = ["Policy", "PolicyError", "ConstantPolicy", "HandcraftedTeacher", "TorchPolicy"]

_ON_FIRST_USE = {"TorchPolicy": "vicdata.policies.torch_policy"}
"""Imported when first asked for: importing torch costs seconds per command."""


def __getattr__(name):
    if name in _ON_FIRST_USE:
        return getattr(importlib.import_module(_ON_FIRST_USE[name]), name)
    raise AttributeError(f"module 'vicdata.policies' has no attribute {name!r}")
