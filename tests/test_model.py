"""The robot file: facts, MuJoCo vs Pinocchio agreement, and the standing robot in simulation."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import mujoco
import numpy as np
import pinocchio as pin
import pytest

from nao_kick import constants
from nao_kick.robot import (
    COUPLED_JOINTS,
    JOINT_NAMES,
    MODEL_PATH,
    SOLE_FRAMES,
    keyframe_configuration,
    load_robot,
)
from nao_kick_env.sim import StateMap, load_scene, quat_wxyz_to_matrix

ROOT = Path(__file__).resolve().parents[1]
PARAMS = ROOT.parent / "shared" / "nao_v5" / "parameters.json"
TOTAL_MASS = 5.30535  # fact sheet, checks.total_mass_kg

# Position limits of the Aldebaran V5 documentation (fact sheet "joints": lower/upper), written out here
# so that the test does not depend on the fact sheet being present.
DOC_LIMITS = {
    "HeadYaw": (-2.0857, 2.0857), "HeadPitch": (-0.672, 0.5149),
    "LShoulderPitch": (-2.0857, 2.0857), "LShoulderRoll": (-0.3142, 1.3265),
    "LElbowYaw": (-2.0857, 2.0857), "LElbowRoll": (-1.5446, -0.0349), "LWristYaw": (-1.8238, 1.8238),
    "RShoulderPitch": (-2.0857, 2.0857), "RShoulderRoll": (-1.3265, 0.3142),
    "RElbowYaw": (-2.0857, 2.0857), "RElbowRoll": (0.0349, 1.5446), "RWristYaw": (-1.8238, 1.8238),
    "LHipYawPitch": (-1.145303, 0.74081), "LHipRoll": (-0.379472, 0.790477),
    "LHipPitch": (-1.535889, 0.48409), "LKneePitch": (-0.092346, 2.112528),
    "LAnklePitch": (-1.189516, 0.922747), "LAnkleRoll": (-0.39788, 0.769001),
    "RHipYawPitch": (-1.145303, 0.74081), "RHipRoll": (-0.790477, 0.379472),
    "RHipPitch": (-1.535889, 0.48409), "RKneePitch": (-0.103083, 2.120198),
    "RAnklePitch": (-1.186448, 0.932056), "RAnkleRoll": (-0.768992, 0.397935),
}  # fmt: skip


@pytest.fixture(scope="module")
def robot():
    return load_robot()


@pytest.fixture(scope="module")
def mj_robot():
    """MuJoCo model of the robot file alone (no floor, no ball)."""
    model = mujoco.MjModel.from_xml_path(str(MODEL_PATH))
    return model, mujoco.MjData(model)


def test_total_mass_both_libraries(robot, mj_robot):
    model, _ = mj_robot
    assert robot.total_mass == pytest.approx(TOTAL_MASS, abs=1e-9)
    assert float(np.sum(model.body_mass)) == pytest.approx(TOTAL_MASS, abs=1e-9)


def test_joint_names_and_limits(robot, mj_robot):
    model, _ = mj_robot
    assert set(robot.joint_names) == set(JOINT_NAMES) == set(DOC_LIMITS)
    for name, (lo, hi) in DOC_LIMITS.items():
        j = model.joint(name)
        assert tuple(model.jnt_range[j.id]) == pytest.approx((lo, hi), abs=1e-12), name
        assert model.jnt_limited[j.id]
        iq = robot.idx_q(name)
        assert robot.model.lowerPositionLimit[iq] == pytest.approx(lo, abs=1e-12)
        assert robot.model.upperPositionLimit[iq] == pytest.approx(hi, abs=1e-12)
    # 23 servos named like their joints; the coupled right hip yaw-pitch has none of its own.
    actuators = {model.actuator(i).name for i in range(model.nu)}
    assert actuators == set(JOINT_NAMES) - {COUPLED_JOINTS[1]}
    for i in range(model.nu):
        assert model.joint(model.actuator_trnid[i, 0]).name == model.actuator(i).name


def test_sole_sites_are_4519_mm_below_the_ankles(mj_robot):
    model, _ = mj_robot
    for site, body in (("l_sole", "l_ankle"), ("r_sole", "r_ankle")):
        s = model.site(site)
        assert model.body(s.bodyid[0]).name == body
        assert np.allclose(model.site_pos[s.id], [0, 0, -0.04519], atol=1e-12)


def test_constants_are_the_robot_and_scene_geometry(mj_robot):
    """nao_kick.constants agrees with the foot geoms, sole site, ball and gravity MuJoCo builds from the files."""
    model, _ = mj_robot
    scene, _ = load_scene()
    # The 162 x 86 mm sole rectangle (fact sheet, full_sole_rectangle_left_recommended) with a rounded toe.
    assert constants.SOLE_OUTLINE["left"] == ((-0.048, 0.114), (-0.038, 0.048))
    assert constants.SOLE_OUTLINE["right"] == ((-0.048, 0.114), (-0.048, 0.038))
    assert constants.FOOT_X_TIP - constants.FOOT_X_BACK == pytest.approx(0.162, abs=1e-12)
    assert constants.FOOT_Y_INNER + constants.FOOT_Y_OUTER == pytest.approx(0.086, abs=1e-12)
    assert constants.SOLE_BELOW_ANKLE == 0.04519
    for side, prefix in ((1.0, "l"), (-1.0, "r")):
        box, toe = model.geom(f"{prefix}_foot").id, model.geom(f"{prefix}_toe").id
        sole = model.site(f"{prefix}_sole").id  # geoms and site share the ankle body's frame
        rel_box = model.geom_pos[box] - model.site_pos[sole]
        rel_toe = model.geom_pos[toe] - model.site_pos[sole]
        half = model.geom_size[box]
        assert rel_box[0] - half[0] == pytest.approx(constants.FOOT_X_BACK, abs=1e-12)
        assert rel_box[0] + half[0] == pytest.approx(constants.FOOT_X_TOE, abs=1e-12)
        assert side * rel_box[1] - half[1] == pytest.approx(-constants.FOOT_Y_INNER, abs=1e-12)
        assert side * rel_box[1] + half[1] == pytest.approx(constants.FOOT_Y_OUTER, abs=1e-12)
        assert rel_box[2] - half[2] == pytest.approx(0.0, abs=1e-12)
        assert 2 * half[2] == pytest.approx(constants.FOOT_HEIGHT, abs=1e-12)
        assert rel_toe[:2] == pytest.approx([constants.FOOT_X_TOE, side * constants.TOE_Y_OFFSET], abs=1e-12)
        assert model.geom_size[toe][:2] == pytest.approx([constants.TOE_RADIUS, constants.FOOT_HEIGHT / 2], abs=1e-12)
        assert rel_toe[0] + model.geom_size[toe][0] == pytest.approx(constants.FOOT_X_TIP, abs=1e-12)
    assert scene.geom_size[scene.geom("ball").id][0] == constants.BALL_RADIUS
    assert tuple(scene.opt.gravity) == (0.0, 0.0, -constants.GRAVITY)
    eq = model.eq("hip_yaw_pitch_coupling").id
    follower, leader = (model.joint(model.eq_obj1id[eq]).name, model.joint(model.eq_obj2id[eq]).name)
    assert (leader, follower) == constants.COUPLED_JOINTS == COUPLED_JOINTS


@pytest.mark.skipif(not PARAMS.exists(), reason="fact sheet ../shared/nao_v5/parameters.json not present")
def test_robot_file_is_generated_from_the_fact_sheet():
    """The committed robot file equals what tools/build_model.py makes of the fact sheet."""
    res = subprocess.run(
        [sys.executable, str(ROOT / "tools" / "build_model.py"), "--params", str(PARAMS), "--check"],
        capture_output=True,
        text=True,
    )
    assert res.returncode == 0, res.stdout + res.stderr


@pytest.mark.skipif(not PARAMS.exists(), reason="fact sheet not present")
def test_link_inertia_matches_fact_sheet_about_com(robot):
    """Each body's mass, CoM and inertia about the CoM equal the fact sheet (not the origin tensor)."""
    params = json.loads(PARAMS.read_text())
    for link, data in params["links"].items():
        frame = robot.model.frames[robot.frame_id(link)]
        inertia = robot.model.inertias[frame.parentJoint]
        assert inertia.mass == pytest.approx(data["mass"], rel=1e-12), link
        assert np.allclose(inertia.lever, data["com"], atol=1e-12), link
        ic = data["inertia_com"]
        expected = np.array(
            [[ic["ixx"], ic["ixy"], ic["ixz"]], [ic["ixy"], ic["iyy"], ic["iyz"]], [ic["ixz"], ic["iyz"], ic["izz"]]]
        )
        assert np.allclose(inertia.inertia, expected, rtol=1e-9, atol=1e-15), link


def _random_state(robot, rng):
    q = pin.neutral(robot.model)
    q[:3] = rng.uniform(-0.5, 0.5, 3)
    quat = rng.normal(size=4)
    q[3:7] = quat / np.linalg.norm(quat)
    lo, hi = robot.q_lower, robot.q_upper
    for i, n in enumerate(robot.joint_names):
        q[robot.idx_q(n)] = rng.uniform(lo[i], hi[i])
    v = rng.normal(scale=1.0, size=robot.nv)
    return q, v


def _rel(a, b):
    return float(np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-12))


def test_mujoco_and_pinocchio_dynamics_agree(robot, mj_robot):
    """Mass matrix, bias forces, CoM and sole poses agree to 1e-8 at 25 random states."""
    model, data = mj_robot
    smap = StateMap.build(model, robot)
    pdata = robot.model.createData()
    # Pinocchio v index -> MuJoCo dof index.
    perm = np.empty(robot.nv, dtype=int)
    perm[:6] = smap.root_qvel + np.arange(6)
    perm[smap.pin_v] = smap.mj_qvel
    rng = np.random.default_rng(20261213)
    worst = {"M": 0.0, "b": 0.0, "com": 0.0, "sole": 0.0}
    for _ in range(25):
        q, v = _random_state(robot, rng)
        smap.to_mujoco(q, v, data.qpos, data.qvel)
        mujoco.mj_forward(model, data)
        m_mj = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, m_mj)
        m_mj = m_mj[np.ix_(perm, perm)]
        b_mj = data.qfrc_bias[perm]
        t = smap.velocity_jacobian(q)
        # d/dt(R v_body) = R (omega x v_body) + R a_body: the extra acceleration term of the change of
        # velocity coordinates, so that b_pin = T^T (b_mj + M_mj Tdot v).
        tdot_v = np.zeros(robot.nv)
        tdot_v[:3] = t[:3, :3] @ np.cross(v[3:6], v[:3])
        m_expected = t.T @ m_mj @ t
        b_expected = t.T @ (b_mj + m_mj @ tdot_v)

        m_pin = pin.crba(robot.model, pdata, q)
        m_pin = np.triu(m_pin) + np.triu(m_pin, 1).T
        b_pin = pin.nonLinearEffects(robot.model, pdata, q, v)
        com_pin = pin.centerOfMass(robot.model, pdata, q)
        pin.framesForwardKinematics(robot.model, pdata, q)

        worst["M"] = max(worst["M"], _rel(m_pin, m_expected))
        worst["b"] = max(worst["b"], _rel(b_pin, b_expected))
        worst["com"] = max(worst["com"], _rel(com_pin, data.subtree_com[model.body("torso").id]))
        for site in SOLE_FRAMES.values():
            pose = pdata.oMf[robot.frame_id(site)]
            s = model.site(site).id
            worst["sole"] = max(
                worst["sole"],
                _rel(pose.translation, data.site_xpos[s]),
                _rel(pose.rotation, data.site_xmat[s].reshape(3, 3)),
            )
    print("worst relative disagreement:", worst)
    assert all(err <= 1e-8 for err in worst.values()), worst


def test_state_map_round_trip(robot, mj_robot):
    model, data = mj_robot
    smap = StateMap.build(model, robot)
    rng = np.random.default_rng(1)
    q, v = _random_state(robot, rng)
    qpos, qvel = np.zeros(model.nq), np.zeros(model.nv)
    smap.to_mujoco(q, v, qpos, qvel)
    q2, v2 = smap.to_pinocchio(qpos, qvel)
    assert np.allclose(q, q2, atol=1e-14) and np.allclose(v, v2, atol=1e-14)
    # Joints land at the MuJoCo joint of the same name.
    for n in robot.joint_names:
        assert qpos[model.joint(n).qposadr[0]] == q[robot.idx_q(n)]


def _vertical_contact_force(model, data, exclude=("ball",)):
    total = 0.0
    f6 = np.zeros(6)
    for i in range(data.ncon):
        c = data.contact[i]
        names = (model.geom(c.geom1).name, model.geom(c.geom2).name)
        if any(e in names for e in exclude):
            continue
        mujoco.mj_contactForce(model, data, i, f6)
        total += (c.frame.reshape(3, 3).T @ f6[:3])[2]
    return total


def test_stand_keyframe_holds_for_10_s(robot):
    """Servos holding ``stand``: feet do not drift, torso stays level, coupling holds, sum f_z = m g."""
    model, data = load_scene()
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    sites = [model.site(s).id for s in SOLE_FRAMES.values()]
    torso = model.body("torso").id
    jl, jr = (model.joint(n).qposadr[0] for n in COUPLED_JOINTS)
    settle = int(0.2 / model.opt.timestep)
    n_steps = int(10.0 / model.opt.timestep)
    start = None
    max_tilt = max_coupling = max_force_err = 0.0
    mg = TOTAL_MASS * -model.opt.gravity[2]
    for k in range(n_steps):
        mujoco.mj_step(model, data)
        if k == settle:
            start = data.site_xpos[sites].copy()
        if k >= settle:
            tilt = np.degrees(np.arccos(np.clip(data.xmat[torso][8], -1, 1)))
            max_tilt = max(max_tilt, tilt)
            max_coupling = max(max_coupling, abs(data.qpos[jl] - data.qpos[jr]))
            if k % 50 == 0:
                max_force_err = max(max_force_err, abs(_vertical_contact_force(model, data) - mg) / mg)
    drift = np.linalg.norm(data.site_xpos[sites] - start, axis=1).max()
    print(
        f"stand 10 s: drift {drift * 1e3:.4f} mm, tilt {max_tilt:.3f} deg, coupling {max_coupling:.2e} rad, "
        f"|sum fz - mg|/mg {max_force_err:.2e}"
    )
    assert drift < 1e-3
    assert max_tilt < 1.0
    assert max_coupling < 1e-3
    assert max_force_err < 0.01
    # The keyframe configuration read by name for Pinocchio matches MuJoCo's keyframe.
    q = keyframe_configuration(robot)
    smap = StateMap.build(model, robot)
    qpos = model.key("stand").qpos
    q_mj, _ = smap.to_pinocchio(qpos, np.zeros(model.nv))
    assert np.allclose(q, q_mj)


def test_stand_keyframe_soles_flat_on_floor(robot):
    q = keyframe_configuration(robot)
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    for site in SOLE_FRAMES.values():
        pose = data.oMf[robot.frame_id(site)]
        assert abs(pose.translation[2]) < 1e-4
        assert np.allclose(pose.rotation, np.eye(3), atol=1e-9)
    left = data.oMf[robot.frame_id("l_sole")].translation
    right = data.oMf[robot.frame_id("r_sole")].translation
    assert np.allclose((left + right)[:2] / 2, 0, atol=1e-6)
    com = pin.centerOfMass(robot.model, data, q)
    # The CoM stands over the support polygon (sole rectangle x in [-0.048, 0.114] of each foot).
    assert -0.048 < com[0] - left[0] < 0.114 and abs(com[1]) < 1e-6


def test_rolling_ball_decelerates_like_on_turf():
    """A ball rolling at 1 m/s on the turf decelerates at 0.3-0.4 m/s^2."""
    model, data = load_scene()
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    ball = model.joint("ball")
    a, dv = ball.qposadr[0], ball.dofadr[0]
    data.qpos[a : a + 3] = (1.0, 2.0, 0.05)  # far from the robot
    speed = 1.0
    data.qvel[dv : dv + 3] = (speed, 0, 0)
    data.qvel[dv + 3 : dv + 6] = (0, speed / 0.05, 0)  # rolling without slipping
    for _ in range(int(0.3 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    v0, t0 = data.qvel[dv], data.time
    for _ in range(int(1.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    decel = (v0 - data.qvel[dv]) / (data.time - t0)
    print(f"ball deceleration {decel:.3f} m/s^2")
    assert 0.3 <= decel <= 0.4


def test_quaternion_helper_matches_pinocchio():
    rng = np.random.default_rng(3)
    for _ in range(5):
        quat = rng.normal(size=4)
        quat /= np.linalg.norm(quat)
        w, x, y, z = quat
        assert np.allclose(quat_wxyz_to_matrix(quat), pin.Quaternion(w, x, y, z).toRotationMatrix())
