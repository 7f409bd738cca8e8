"""The model-based NAO V5 kick without a simulator: planner, whole-body QP and the tick-by-tick engine.

Needs numpy, scipy, pinocchio and qpsolvers only (no MuJoCo, Gymnasium or torch): this is what runs in a
robot's 10 ms motion cycle. The names below are loaded on first use, so ``import nao_kick.planner`` stays
as light as the planner (no Pinocchio).

Example:
    >>> from nao_kick import KickRequest, plan_kick
    >>> plan = plan_kick(KickRequest(ball=[0.20, -0.055, 0.05], velocity=[1.0, 0.0, 0.0]))
    >>> plan.kick_foot, plan.position.shape[1]
    ('right', 3)

Exports:
    KickRequest, KickPlan, PlannerConfig, plan_kick: the minimum-time kick-foot planner (kick frame, m, m/s).
    KickEngine, KickFrame: the kick a motion cycle ticks (measured Pinocchio state in, joint targets out).
    ControllerConfig: the whole-body controller's settings.
    KickOutcome: the ball's direction and speed against the request, success.
    Robot, load_robot: the Pinocchio model of the robot file.
    PlannerError, InvalidRequest, InfeasibleRequest, ConstraintViolation, ControllerError, QPFailure,
    InvalidState: the errors.

"""

from __future__ import annotations

from typing import TYPE_CHECKING

from nao_kick.lazy import lazy_exports

if TYPE_CHECKING:
    from nao_kick.controller import ControllerConfig, ControllerError, InvalidState, QPFailure
    from nao_kick.kick import KickEngine, KickFrame
    from nao_kick.outcome import KickOutcome
    from nao_kick.planner import (
        ConstraintViolation,
        InfeasibleRequest,
        InvalidRequest,
        KickPlan,
        KickRequest,
        PlannerConfig,
        PlannerError,
        plan_kick,
    )
    from nao_kick.robot import Robot, load_robot

#: Exported name -> the module that defines it (imported on first access).
_EXPORTS = {
    "KickRequest": "nao_kick.planner",
    "KickPlan": "nao_kick.planner",
    "PlannerConfig": "nao_kick.planner",
    "plan_kick": "nao_kick.planner",
    "PlannerError": "nao_kick.planner",
    "InvalidRequest": "nao_kick.planner",
    "InfeasibleRequest": "nao_kick.planner",
    "ConstraintViolation": "nao_kick.planner",
    "ControllerConfig": "nao_kick.controller",
    "ControllerError": "nao_kick.controller",
    "QPFailure": "nao_kick.controller",
    "InvalidState": "nao_kick.controller",
    "KickEngine": "nao_kick.kick",
    "KickFrame": "nao_kick.kick",
    "KickOutcome": "nao_kick.outcome",
    "Robot": "nao_kick.robot",
    "load_robot": "nao_kick.robot",
}

__all__ = [
    "ConstraintViolation",
    "ControllerConfig",
    "ControllerError",
    "InfeasibleRequest",
    "InvalidRequest",
    "InvalidState",
    "KickEngine",
    "KickFrame",
    "KickOutcome",
    "KickPlan",
    "KickRequest",
    "PlannerConfig",
    "PlannerError",
    "QPFailure",
    "Robot",
    "load_robot",
    "plan_kick",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
