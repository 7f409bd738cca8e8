"""The controller's task references at each tick of a kick plan.

The plan (kick frame) of a kick, or of the step before one, says where the moving sole and the centre of
mass should be at every 10 ms sample and which feet carry the robot. This turns one sample into the
whole-body controller's :class:`~nao_kick.controller.TickReference` (world frame), including the unload
ramp: in double support the moving foot's normal force is capped by a ramp that falls to zero at lift-off
and rises again from touch-down, so that the weight leaves the foot before it lifts (and returns after it
lands) smoothly.
"""

from __future__ import annotations

import numpy as np

from nao_kick.controller import TickReference
from nao_kick.kick.frame import KickFrame
from nao_kick.planner import KickPlan, StepPlan
from nao_kick.robot import SOLE_FRAMES

_BOTH = (SOLE_FRAMES["left"], SOLE_FRAMES["right"])


def support_at(plan: KickPlan | StepPlan | None, k: int) -> str:
    """Support state (``"double"``, ``"left"``, ``"right"``) at plan tick ``k`` (``"double"`` outside the plan)."""
    if plan is None or k < 0 or k >= len(plan.t):
        return "double"
    return str(plan.support[k])


def unload_ramp(plan: KickPlan | StepPlan, k: int, unload_time: float, dt: float) -> float:
    """Share of the full normal force the moving foot may carry at tick ``k`` of double support, in [0, 1].

    Args:
        plan: The kick plan.
        k: Plan tick.
        unload_time: Duration of the ramp before lift-off and after touch-down [s].
        dt: Control period [s].

    """
    to_lift = (plan.lift_index - k) * dt
    since_td = (k - plan.touchdown_index) * dt
    if 0 <= to_lift < unload_time:
        return to_lift / unload_time
    if 0 <= since_td < unload_time:
        return since_td / unload_time
    return 1.0


def standing_reference(com: np.ndarray, posture: np.ndarray, frame: KickFrame) -> TickReference:
    """Both feet on the floor, the CoM held at ``com`` ``(3,)`` [m, world], the joints at ``posture`` ``(24,)``.

    The sole and torso orientations asked for are the kick frame's heading.
    """
    eye, zero = frame.rotation, np.zeros(3)
    return TickReference(
        support=_BOTH, kick_frame=None,
        kick_position=zero, kick_velocity=zero, kick_acceleration=zero, kick_rotation=eye,
        com_position=com, com_velocity=zero, com_acceleration=zero,
        torso_rotation=eye, posture=posture,
    )  # fmt: skip


def plan_reference(
    plan: KickPlan | StepPlan,
    k: int,
    frame: KickFrame,
    posture: np.ndarray,
    unload_time: float,
    dt: float,
    weight: float,
) -> TickReference:
    """The task references at plan tick ``0 <= k < len(plan.t)``.

    Args:
        plan: The kick or step plan (kick frame).
        k: Plan tick.
        frame: The kick frame of the plan.
        posture: Joint posture reference ``(24,)`` [rad].
        unload_time: Duration of the unload ramp [s] (see :func:`unload_ramp`).
        dt: Control period [s].
        weight: The robot's weight m g [N] (the full normal force the ramp scales).

    """
    zero, rot = np.zeros(3), frame.rotation
    eye = rot  # the soles and the torso keep the kick frame's heading
    support = str(plan.support[k])
    com = {
        "com_position": frame.to_world(plan.com_position[k]),
        "com_velocity": rot @ plan.com_velocity[k],
        "com_acceleration": rot @ plan.com_acceleration[k],
    }
    kick_frame = SOLE_FRAMES[plan.swing_foot]
    if support == "double":
        ramp = unload_ramp(plan, k, unload_time, dt)
        fz_max = {kick_frame: weight * ramp} if ramp < 1.0 else {}
        return TickReference(
            support=_BOTH, kick_frame=None,
            kick_position=zero, kick_velocity=zero, kick_acceleration=zero, kick_rotation=eye,
            **com, torso_rotation=eye, posture=posture, normal_force_max=fz_max,
        )  # fmt: skip
    return TickReference(
        support=(SOLE_FRAMES[support],), kick_frame=kick_frame,
        kick_position=frame.to_world(plan.position[k]), kick_velocity=rot @ plan.velocity[k],
        kick_acceleration=rot @ plan.acceleration[k], kick_rotation=eye,
        **com, torso_rotation=eye, posture=posture, roll_at_ankle_stop=isinstance(plan, KickPlan),
    )  # fmt: skip
