"""Balanced whole-body inverse-dynamics control (numpy + pinocchio + qpsolvers only)."""

from nao_kick.controller.config import ControllerConfig
from nao_kick.controller.dynamics import DynamicsEvaluator, DynamicsTerms
from nao_kick.controller.errors import ControllerError, InvalidState, QPFailure
from nao_kick.controller.qp import QPBuilder, TickReference, WbcProblem
from nao_kick.controller.wbc import Command, WholeBodyController

__all__ = [
    "Command",
    "ControllerConfig",
    "ControllerError",
    "DynamicsEvaluator",
    "DynamicsTerms",
    "InvalidState",
    "QPBuilder",
    "QPFailure",
    "TickReference",
    "WbcProblem",
    "WholeBodyController",
]
