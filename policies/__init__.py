"""Residual policies on top of the model-based kick."""

from policies.onnx_policy import OnnxPolicy
from policies.residual import ResidualPolicy, ZeroPolicy, load_policy, policy_kwargs, zero_action_head

__all__ = ["OnnxPolicy", "ResidualPolicy", "ZeroPolicy", "load_policy", "policy_kwargs", "zero_action_head"]
