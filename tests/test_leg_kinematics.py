"""The planner's flat-foot leg kinematics (:mod:`nao_kick.planner.leg`) against Pinocchio on the robot file."""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest

from nao_kick.planner import PlannerConfig
from nao_kick.planner.leg import ankle_position, leg_angles, rate_map
from nao_kick.robot import load_robot

LEG = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")


@pytest.fixture(scope="module")
def robot():
    return load_robot()


def _flat_foot_configuration(robot, side: str, phi: float, alpha: float, beta: float) -> np.ndarray:
    """Robot configuration with the leg at roll ``phi``, thigh ``alpha``, tibia ``beta`` and the sole flat."""
    q = pin.neutral(robot.model)
    angles = {"HipRoll": phi, "HipPitch": -alpha, "KneePitch": alpha - beta, "AnklePitch": beta, "AnkleRoll": -phi}
    for joint, value in angles.items():
        q[robot.idx_q(side + joint)] = value
    return q


def _random_leg(rng: np.random.Generator) -> tuple[float, float, float]:
    phi = rng.uniform(-0.3, 0.3)
    alpha = rng.uniform(-0.4, 0.9)
    return phi, alpha, alpha - rng.uniform(0.15, 1.6)  # the knee flexed 9-92 deg


@pytest.mark.parametrize("side", ["L", "R"])
def test_angles_and_ankle_position_match_pinocchio(robot, side):
    rng = np.random.default_rng(1)
    data = robot.model.createData()
    hip_j = robot.model.getJointId(side + "HipPitch")
    ankle_j = robot.model.getJointId(side + "AnkleRoll")
    sole = robot.frame_id("l_sole" if side == "L" else "r_sole")
    for _ in range(50):
        phi, alpha, beta = _random_leg(rng)
        q = _flat_foot_configuration(robot, side, phi, alpha, beta)
        pin.framesForwardKinematics(robot.model, data, q)
        rel = data.oMi[ankle_j].translation - data.oMi[hip_j].translation
        np.testing.assert_allclose(data.oMf[sole].rotation, np.eye(3), atol=1e-12)  # the sole is flat
        np.testing.assert_allclose(
            ankle_position(*(np.array([a]) for a in (phi, alpha, beta)), 0.1, 0.1029)[0], rel, atol=1e-12
        )
        got = np.array(leg_angles(rel[None], 0.1, 0.1029)).ravel()
        np.testing.assert_allclose(got, [phi, alpha, beta], atol=1e-9)


@pytest.mark.parametrize("side", ["L", "R"])
def test_rate_map_moves_the_ankle_at_the_velocity_with_the_sole_flat(robot, side):
    """Joint rates from ``rate_map`` (AnkleRoll at minus HipRoll) drive Pinocchio's ankle at exactly the
    asked velocity relative to the hip, with no angular velocity of the sole."""
    rng = np.random.default_rng(2)
    data = robot.model.createData()
    ankle_j = robot.model.getJointId(side + "AnkleRoll")
    hip_j = robot.model.getJointId(side + "HipPitch")
    sole = robot.frame_id("l_sole" if side == "L" else "r_sole")
    cols = [robot.idx_v(side + j) for j in LEG]
    for _ in range(50):
        phi, alpha, beta = _random_leg(rng)
        q = _flat_foot_configuration(robot, side, phi, alpha, beta)
        pin.computeJointJacobians(robot.model, data, q)
        pin.framesForwardKinematics(robot.model, data, q)
        rel = data.oMi[ankle_j].translation - data.oMi[hip_j].translation
        v = rng.normal(size=3)
        b = rate_map(rel[None], 0.1, 0.1029)[0]
        r = b @ v
        qdot = np.zeros(robot.nv)
        qdot[cols] = [r[0], r[1], r[2], r[3], -r[0]]
        j_ankle = pin.getJointJacobian(robot.model, data, ankle_j, pin.LOCAL_WORLD_ALIGNED)
        j_sole = pin.getFrameJacobian(robot.model, data, sole, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(j_ankle[:3] @ qdot, v, atol=1e-9)
        np.testing.assert_allclose(j_sole[3:] @ qdot, 0.0, atol=1e-9)


def test_rate_map_matches_finite_differences_of_the_inverse_kinematics():
    rng = np.random.default_rng(3)
    cfg = PlannerConfig()
    for _ in range(20):
        rel = ankle_position(*(np.array([a]) for a in _random_leg(rng)), cfg.thigh_length, cfg.tibia_length)[0]
        v = rng.normal(size=3)
        h = 1e-7
        ang = [
            np.array(leg_angles((rel + s * h * v)[None], cfg.thigh_length, cfg.tibia_length)).ravel() for s in (1, -1)
        ]
        dphi, dalpha, dbeta = (ang[0] - ang[1]) / (2 * h)
        expected = [dphi, -dalpha, dalpha - dbeta, dbeta]
        np.testing.assert_allclose(rate_map(rel[None], cfg.thigh_length, cfg.tibia_length)[0] @ v, expected, atol=1e-5)


def test_the_planned_rates_are_the_leg_alone_rates_times_each_motors_share():
    """``leg_rate_maps`` scales each motor's row of the Pinocchio-checked ``rate_map`` by its share: the planned
    rates of a forward swing (ankle-bound) are the leg-alone ones in the columns of the motors whose share is 1
    and the share times them in the others (KneePitch's and AnklePitch's)."""
    from nao_kick.planner.leg import joint_speeds, leg_rate_maps

    cfg = PlannerConfig()
    share = np.asarray(cfg.joint_rate_share)
    alone = dataclasses.replace(cfg, joint_rate_share=(1.0, 1.0, 1.0, 1.0))
    assert cfg.joint_rate_share[:2] == (1.0, 1.0) and np.all((share[2:] > 0.0) & (share[2:] < 1.0))
    hip = np.array([0.0, -0.05, 0.232])
    pos = np.array([[x, -0.05, 0.01] for x in np.linspace(-0.08, 0.12, 9)])
    vel = np.tile([1.2, 0.0, 0.0], (9, 1))
    want = leg_rate_maps(pos, hip, alone) * share[None, :, None]
    np.testing.assert_array_equal(leg_rate_maps(pos, hip, cfg), want)
    planned, leg = joint_speeds(pos, vel, hip, cfg), joint_speeds(pos, vel, hip, alone)
    np.testing.assert_array_equal(planned[:, :2], leg[:, :2])
    np.testing.assert_allclose(planned[:, 2:], share[None, 2:] * leg[:, 2:], rtol=1e-12)
    assert np.abs(leg[:, 3]).max() > 6.0  # the ankle is what a fast forward swing asks most of


def test_segment_distance_matches_brute_force():
    """The shins' closed-form segment distance against a dense sampling of both segments."""
    from nao_kick.planner.leg import segment_distance

    rng = np.random.default_rng(4)
    pts = rng.normal(size=(100, 4, 3))
    pts[:10, 3] = pts[:10, 2] + 2.0 * (pts[:10, 1] - pts[:10, 0])  # parallel pairs
    got = segment_distance(pts[:, 0], pts[:, 1], pts[:, 2], pts[:, 3])
    t = np.linspace(0.0, 1.0, 2001)[:, None]
    for p, d in zip(pts, got, strict=True):
        a, b = p[0] + t * (p[1] - p[0]), p[2] + t * (p[3] - p[2])
        brute = np.linalg.norm(a[:, None] - b[None], axis=2).min()
        assert d <= brute + 1e-12 and brute - d < 2e-3 * np.linalg.norm(p[1] - p[0] + p[3] - p[2]) + 1e-9
