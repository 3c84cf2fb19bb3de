"""Policies: ``act(observation) -> action in [0, 1]^2`` on batched observation dicts (policy
strings -> policies: :func:`vicdata.policy_factory.parse_policy`)."""
from vicdata.policies.base import Policy, PolicyError
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.teacher import HandcraftedTeacher

__all__ = ["Policy", "PolicyError", "ConstantPolicy", "HandcraftedTeacher", "TorchPolicy"]


def __getattr__(name):
    # the torch adapter is imported on first use: importing torch costs seconds per CLI call
    if name == "TorchPolicy":
        from vicdata.policies.torch_policy import TorchPolicy
        return TorchPolicy
    raise AttributeError(name)
