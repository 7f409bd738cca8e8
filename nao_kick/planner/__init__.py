"""Minimum-time kick-foot trajectory planner (numpy / scipy / qpsolvers only).

Example:
    >>> from nao_kick.planner import KickRequest, plan_kick
    >>> plan = plan_kick(KickRequest(ball=[0.20, -0.055, 0.05], velocity=[1.0, 0.0, 0.0]))
    >>> plan.kick_foot
    'right'

"""

from .config import A_MAX_DEFAULT, PlannerConfig
from .errors import ConstraintViolation, InfeasibleRequest, InvalidRequest, PlannerError
from .kick import plan_kick
from .phases import phase_specs
from .qp import PhaseSpec, build_problem
from .search import lower_bound_steps, search_min_steps
from .solve import solve_checked, solve_phase
from .step import StepPlan, plan_step, stance_hips
from .step_config import StepConfig
from .step_kick import StepKick, after_step, plan_stance_kick, plan_step_kick
from .types import KickPlan, KickRequest
from .verify import check, verify
from .walk import kick_hip, plan_walk_up

__all__ = [
    "A_MAX_DEFAULT",
    "ConstraintViolation",
    "InfeasibleRequest",
    "InvalidRequest",
    "KickPlan",
    "KickRequest",
    "PhaseSpec",
    "PlannerConfig",
    "PlannerError",
    "StepConfig",
    "StepKick",
    "StepPlan",
    "build_problem",
    "check",
    "kick_hip",
    "lower_bound_steps",
    "phase_specs",
    "plan_kick",
    "plan_step",
    "after_step",
    "plan_stance_kick",
    "plan_step_kick",
    "plan_walk_up",
    "search_min_steps",
    "solve_checked",
    "solve_phase",
    "stance_hips",
    "verify",
]
