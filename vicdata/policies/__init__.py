"""Policies: ``act(observation) -> action in [0, 1]^2`` on batched observation dicts."""
from vicdata.policies.base import Policy, PolicyError, parse_policy
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.teacher import HandcraftedTeacher

__all__ = ["Policy", "PolicyError", "parse_policy", "ConstantPolicy", "HandcraftedTeacher", "TorchPolicy"]


def __getattr__(name):
    # the torch adapter is imported on first use: importing torch costs seconds per CLI call
    if name == "TorchPolicy":
        from vicdata.policies.torch_policy import TorchPolicy
        return TorchPolicy
    raise AttributeError(name)
