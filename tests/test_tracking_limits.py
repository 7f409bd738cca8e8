"""The study's reading of a QP solution's binding limits, against the solution itself."""

from __future__ import annotations

import numpy as np
import pytest

from nao_kick.controller import ControllerConfig, TickReference, WholeBodyController
from nao_kick.robot import keyframe_configuration, load_robot
from studies.tracking_limits import active_limits, limb


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def _tick(robot, q, v, kick_acceleration=(0.0, 0.0, 0.0), roll=0.0):
    """One tick on the left foot; the right foot held where it is but asked to accelerate and to roll by ``roll``
    (the target as asked: no target at the ankle's stop)."""
    controller = WholeBodyController(robot, ControllerConfig(ankle_stop_margin=None))
    terms = controller.evaluate(q, v, local=("l_sole",), world=("r_sole", "torso"))
    c, s = np.cos(roll), np.sin(roll)
    foot = terms.frames["r_sole"].placement
    zero = np.zeros(3)
    ref = TickReference(
        support=("l_sole",), kick_frame="r_sole", kick_position=foot.translation.copy(), kick_velocity=zero,
        kick_acceleration=np.array(kick_acceleration), kick_rotation=np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
        @ foot.rotation, com_position=terms.com.copy(), com_velocity=zero, com_acceleration=zero,
        torso_rotation=terms.frames["torso"].placement.rotation.copy(),
        posture=q[[robot.idx_q(n) for n in robot.joint_names]],
    )  # fmt: skip
    return controller.step(q, v, ref)


def test_a_joint_asked_beyond_its_position_limit_shows_its_acceleration_bound(robot):
    """The kicking ankle roll at its upper stop, the foot asked to roll further: the ankle's acceleration bound
    holds with equality in the solution and the study names it; asked to roll back, it does not appear."""
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    j = robot.joint_names.index("RAnkleRoll")
    q[robot.idx_q("RAnkleRoll")] = robot.q_upper[j]
    name = "joint acceleration bound: kicking leg AnkleRoll"
    cmd = _tick(robot, q, v, roll=0.3)
    assert name in active_limits(cmd, robot.joint_names, "right")
    assert abs(cmd.accelerations[6 + j] - cmd.qp.constraints[2][6 + j]) < 1e-7
    assert name not in active_limits(_tick(robot, q, v, roll=-0.3), robot.joint_names, "right")


def test_every_named_limit_holds_with_equality(robot):
    """Asked for a hard lateral kick-foot acceleration the QP saturates: the study names limits, no more than
    the rows at one of their bounds in the solution (recomputed from the problem), and more than on a quiet
    tick."""
    q = keyframe_configuration(robot)
    v = np.zeros(robot.nv)
    hard = _tick(robot, q, v, np.array([0.0, -40.0, 0.0]))
    named = active_limits(hard, robot.joint_names, "right")
    assert len(active_limits(_tick(robot, q, v), robot.joint_names, "right")) < len(named)
    rows, lower, upper, sense = hard.qp.constraints
    x = np.concatenate([hard.accelerations, *(hard.wrenches[s] for s in hard.qp.support)])
    value = np.concatenate([x, rows @ x])
    tight = (sense == 0) & ((np.abs(value - upper) < 1e-7) | (np.abs(value - lower) < 1e-7))
    assert 0 < len(named) <= int(tight.sum())


@pytest.mark.parametrize(
    ("joint", "foot", "named"),
    [
        ("RAnkleRoll", "right", "kicking leg AnkleRoll"),
        ("LHipRoll", "right", "support leg HipRoll"),
        ("LHipYawPitch", "left", "support leg HipYawPitch"),
        ("LShoulderRoll", "left", "arms"),
        ("HeadYaw", "right", "head"),
    ],
)
def test_joints_are_named_by_limb(joint, foot, named):
    assert limb(joint, foot) == named
