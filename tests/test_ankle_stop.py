"""The kicking foot's orientation target at the ankle's roll stop, against geometry and the QP."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from nao_kick.controller import ControllerConfig, TickReference, WholeBodyController
from nao_kick.controller.ankle_stop import ankle_stop_target
from nao_kick.robot import keyframe_configuration, load_robot

LOWER, UPPER = -0.75, 0.38


def _rx(angle: float) -> np.ndarray:
    return pin.utils.rotate("x", angle)


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.0])
@pytest.mark.parametrize(("shank", "ankle"), [(0.1, -0.1), (-0.3, 0.3), (0.5, -0.5), (-0.6, 0.38), (0.9, -0.75)])
def test_the_target_asks_the_ankle_for_what_its_range_allows(heading, shank, ankle):
    """A foot on a shank rolled by ``shank`` about the foot's length, its ankle at ``ankle``: the target's roll
    less the shank's is the flat foot's ankle angle ``-shank`` clipped to the range, and it is the plan's own
    target (the same object) where no clipping is needed."""
    flat = pin.utils.rotate("z", heading)  # the plan's flat foot, yawed
    foot = flat @ _rx(shank + ankle)  # rolled about its own length
    target = ankle_stop_target(flat, foot, ankle, LOWER, UPPER)
    roll = float(pin.log3(flat.T @ target)[0])  # the target's roll about the foot's length
    np.testing.assert_allclose(roll - shank, np.clip(-shank, LOWER, UPPER), atol=1e-12)
    np.testing.assert_allclose(pin.log3(flat.T @ target)[1:], 0.0, atol=1e-12)  # roll only
    assert (target is flat) == (LOWER <= -shank <= UPPER)


def _kick_tick(robot, config: ControllerConfig, outward: float, rolls: bool = True):
    """One tick on the left foot with the right shank rolled ``outward`` past the ankle's stop, the right foot
    asked to stay flat where it is."""
    q = keyframe_configuration(robot)
    j, ia, ih = robot.joint_names.index("RAnkleRoll"), robot.idx_q("RAnkleRoll"), robot.idx_q("RHipRoll")
    # the ankle at its stop, the leg rolled out so that the flat foot needs the stop plus ``outward``
    q[ih] -= robot.q_upper[j] - q[ia] + outward
    q[ia] = robot.q_upper[j]
    v = np.zeros(robot.nv)
    controller = WholeBodyController(robot, config)
    terms = controller.evaluate(q, v, local=("l_sole",), world=("r_sole", "torso"))
    foot = terms.frames["r_sole"].placement
    flat = pin.utils.rotate("z", float(pin.log3(foot.rotation)[2]))
    zero = np.zeros(3)
    ref = TickReference(
        support=("l_sole",), kick_frame="r_sole", kick_position=foot.translation.copy(), kick_velocity=zero,
        kick_acceleration=zero, kick_rotation=flat, com_position=terms.com.copy(), com_velocity=zero,
        com_acceleration=zero, torso_rotation=terms.frames["torso"].placement.rotation.copy(),
        posture=q[[robot.idx_q(n) for n in robot.joint_names]], roll_at_ankle_stop=rolls,
    )  # fmt: skip
    cmd = controller.step(q, v, ref)
    kick = cmd.qp.tasks["kick"]
    return cmd, float(np.linalg.norm(kick[0] @ cmd.accelerations - kick[1]))


def test_at_the_stop_the_foot_keeps_its_place_better_than_asked_flat():
    """With the ankle at its stop and the shank rolled 0.2 rad past it, the QP asked for the flat foot moves
    the foot off its place to tilt it back; with the target at the stop it holds the foot's place (the kick
    task's residual, m/s^2, smaller); with no shank past the stop, or a reference that does not ask for it (a
    step's), the QP is the flat foot's to the bit."""
    robot = load_robot()
    flat, stop = ControllerConfig(ankle_stop_margin=None), ControllerConfig()
    _, off_flat = _kick_tick(robot, flat, 0.2)
    _, off_stop = _kick_tick(robot, stop, 0.2)
    assert off_stop < 0.5 * off_flat
    a, _ = _kick_tick(robot, flat, -0.2)
    b, _ = _kick_tick(robot, stop, -0.2)
    np.testing.assert_array_equal(a.accelerations, b.accelerations)
    a, _ = _kick_tick(robot, flat, 0.2)
    b, _ = _kick_tick(robot, stop, 0.2, rolls=False)  # a step's reference: the flat foot
    np.testing.assert_array_equal(a.accelerations, b.accelerations)


@pytest.mark.parametrize("value", [-0.01, 0.5, "x"])
def test_a_bad_margin_is_refused(value):
    with pytest.raises((ValueError, TypeError), match="ankle_stop_margin"):
        ControllerConfig(ankle_stop_margin=value)


def test_a_kick_swing_may_roll_at_the_stop_and_a_step_lands_flat():
    """The engine's references: a kick's swing asks for the target at the ankle's stop, a step's does not (its
    foot must land flat)."""
    from nao_kick.kick.frame import KickFrame
    from nao_kick.kick.references import plan_reference
    from nao_kick.planner import KickRequest, StepKick, plan_step_kick

    found = plan_step_kick(KickRequest(ball=[0.2, -0.16, 0.05], velocity=[0.5, 0.0, 0.0], foot="right"))
    assert isinstance(found, StepKick)
    frame = KickFrame.from_soles(np.array([0.0, 0.05, 0.0]), np.array([0.0, -0.05, 0.0]), np.eye(3))
    posture = np.zeros(24)
    for plan, rolls in ((found.kick, True), (found.step, False)):
        k = int(np.flatnonzero(np.asarray(plan.support) != "double")[0])
        ref = plan_reference(plan, k, frame, posture, 0.12, 0.01, 52.0)
        assert ref.roll_at_ankle_stop is rolls
