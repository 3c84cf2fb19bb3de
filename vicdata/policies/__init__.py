"""Policies: ``act(observation) -> action in [0, 1]^2`` on batched observation dicts."""
from vicdata.policies.base import Policy, PolicyError, parse_policy
from vicdata.policies.constant import ConstantPolicy
from vicdata.policies.teacher import HandcraftedTeacher
from vicdata.policies.torch_policy import TorchPolicy

__all__ = ["Policy", "PolicyError", "parse_policy", "ConstantPolicy", "HandcraftedTeacher", "TorchPolicy"]
