"""A dyno for the robot file's servos: torso fixed, gravity off, one joint driven, the rest held.

Independent truth is the datasheet (``../shared/nao_v5/parameters.json``: stall torque and no-load speed
per motor type, gear ratios) and physics (power, energy), not the servo model's own parameters.
"""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from nao_kick.constants import GEAR_EFFICIENCY
from nao_kick.robot import LEG_JOINTS, load_robot
from nao_kick_env.dyno import bench as _bench
from nao_kick_env.dyno import steady_speed as _steady_speed

ROOT = Path(__file__).resolve().parents[1]
FACTS = ROOT.parent / "shared" / "nao_v5" / "parameters.json"
#: The left leg's five motors of their own (the hip yaw-pitch motor drives both hips: it has its own test).
LEG = [n for n in LEG_JOINTS["left"]]


def _datasheet() -> dict[str, tuple[float, float]]:
    """Per joint: (stall torque x ratio x efficiency [N m], no-load speed / ratio [rad/s]) from the fact sheet."""
    if not FACTS.exists():
        pytest.skip("fact sheet ../shared/nao_v5/parameters.json not present")
    params = json.loads(FACTS.read_text())
    motors = params["motors"]["motor_models_NAO6_datasheet"]
    out = {}
    for j in params["joints"]:
        m = motors[j["motor"]["type"]]
        ratio = j["motor"]["reduction_ratio"]
        stall = float(m["stall_mNm"].split()[0]) * 1e-3 * ratio * GEAR_EFFICIENCY
        no_load = float(m["no_load_rpm"].split()[0]) * 2 * np.pi / 60 / ratio
        out[j["name"]] = (stall, no_load)
    return out


@pytest.mark.parametrize("joint", LEG)
def test_free_running_speed_is_the_no_load_speed(joint):
    _, no_load = _datasheet()[joint]
    assert _steady_speed(joint, 0.0) == pytest.approx(no_load, rel=0.02)


@pytest.mark.parametrize("joint", LEG)
def test_stall_torque_is_the_datasheet_times_the_efficiency(joint):
    stall, _ = _datasheet()[joint]
    model, data = _bench()
    j, a = model.joint(joint), model.actuator(joint).id
    data.ctrl[:] = 0.0
    data.ctrl[a] = model.jnt_range[j.id][1]  # far from the joint at 0: saturated, at rest
    mujoco.mj_forward(model, data)
    assert data.qvel[j.dofadr[0]] == 0.0
    assert data.actuator_force[a] == pytest.approx(stall, rel=0.02)


@pytest.mark.parametrize("joint", ["LHipRoll", "LKneePitch", "LShoulderPitch", "LShoulderRoll", "LWristYaw"])
def test_torque_speed_samples_lie_on_the_line(joint):
    """Loaded at 25-75 % of stall, the steady speed is where the motor's line meets the load (plus friction).

    One joint per motor type and gear ratio (legs 201.3 and 130.85 : 1, arms 150.27 and 173.22 : 1, wrist).
    """
    stall, no_load = _datasheet()[joint]
    model, _ = _bench()
    friction = model.dof_frictionloss[model.joint(joint).dofadr[0]]
    for share in (0.25, 0.5, 0.75):
        load = share * stall
        speed = _steady_speed(joint, load)
        torque = load + friction
        assert speed == pytest.approx(no_load * (1 - torque / stall), rel=0.02), share  # on the line, in speed


def test_back_driven_servo_dissipates_energy():
    """Driven round a closed cycle by an outside torque, the servo holding its target absorbs energy."""
    model, data = _bench()
    j = model.joint("LKneePitch")
    dof, a = j.dofadr[0], model.actuator("LKneePitch").id
    data.qpos[j.qposadr[0]] = 1.0
    data.ctrl[:] = data.qpos[model.jnt_qposadr[model.actuator_trnid[:, 0]]]
    period, work = 0.5, 0.0
    while data.time < 4 * period:
        data.qfrc_applied[dof] = 3.0 * np.sin(2 * np.pi * data.time / period)
        mujoco.mj_step(model, data)
        work += data.actuator_force[a] * data.qvel[dof] * model.opt.timestep
    assert abs(data.qpos[j.qposadr[0]] - 1.0) < 0.2  # it was moved, and came round
    assert work < 0.0


def test_the_controller_knows_the_same_motors():
    """The robot the controller loads reads the same stall torques and no-load speeds as the datasheet."""
    robot = load_robot()
    for joint, (stall, no_load) in _datasheet().items():
        if joint == "RHipYawPitch":
            continue
        s = robot.servos[joint]
        assert s.torque_limit == pytest.approx(stall, rel=1e-5) and s.no_load_speed == pytest.approx(no_load, rel=1e-5)
        lo, hi = s.torque_bounds(0.5 * no_load)
        assert hi == pytest.approx(0.5 * stall, rel=1e-5) and lo == pytest.approx(-stall, rel=1e-5)


def test_latency_delays_the_targets_the_servos_act_on():
    """With a latency of d the servo's torque answers a target step d later, not before (MuJoCo's delay)."""
    from nao_kick.planner import KickRequest
    from nao_kick_env.runner import KickSimulation

    sim = KickSimulation()
    sim.reset(KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.5, 0.0, 0.0), foot="right"))
    m, d = sim.model, sim.data
    a = m.actuator("LKneePitch").id
    base = sim.baseline()
    sim.latency = 0.006
    step = base.copy()
    step[list(sim.robot.joint_names).index("LKneePitch")] += 0.2
    forces = []
    d.ctrl[:] = step[sim.actuator_joint_index]
    t0 = d.time
    for _ in range(6):
        mujoco.mj_step(m, d)
        forces.append((round(d.time - t0, 6), d.actuator_force[a]))
    before = [f for t, f in forces if t <= 0.006 + 1e-9]
    after = [f for t, f in forces if t > 0.006 + 1e-9]
    stall = sim.robot.servos["LKneePitch"].torque_limit
    assert max(abs(f - before[0]) for f in before) < 0.01 * stall  # still the old target
    assert after[0] - before[0] > 0.5 * stall  # the step has arrived (the torque saturates on its line)
    with pytest.raises(ValueError, match="latency"):
        sim.latency = 1.0
