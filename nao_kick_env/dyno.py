"""A dyno for the robot file's servos: the torso welded to the world, gravity off, one joint driven.

Used by the servo tests and by ``python -m studies.servo_dyno`` (the torque-speed plot of each motor type).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nao_kick.constants import MODEL_PATH


def bench() -> tuple[mujoco.MjModel, mujoco.MjData]:
    """The robot file with the torso welded to the world and no gravity."""
    spec = mujoco.MjSpec.from_file(str(MODEL_PATH))
    spec.delete(spec.joint("root"))
    spec.option.gravity = [0.0, 0.0, 0.0]
    model = spec.compile()
    return model, mujoco.MjData(model)


def steady_speed(joint: str, load: float) -> float:
    """Steady speed [rad/s] of ``joint`` driven from 0 towards its farther limit against a load torque [N m].

    The target is that limit, far away, so the drive voltage saturates and the motor runs on its
    torque-speed line; the speed is the mean over the last fifth of the travel, where it has settled. The
    other joints hold the zero posture.
    """
    model, data = bench()
    j = model.joint(joint)
    dof, a = j.dofadr[0], model.actuator(joint).id
    lo, hi = model.jnt_range[j.id]
    end = hi if abs(hi) > abs(lo) else lo
    sign = np.sign(end)
    data.ctrl[:] = 0.0
    data.ctrl[a] = end
    speeds = []
    while abs(data.qpos[j.qposadr[0]]) < 0.85 * abs(end) and data.time < 2.0:
        data.qfrc_applied[dof] = -sign * load
        mujoco.mj_step(model, data)
        speeds.append(sign * data.qvel[dof])
    return float(np.mean(speeds[-len(speeds) // 5 :]))


def joint_friction(joint: str) -> float:
    """The joint's dry friction in the robot file [N m]."""
    model, _ = bench()
    return float(model.dof_frictionloss[model.joint(joint).dofadr[0]])
