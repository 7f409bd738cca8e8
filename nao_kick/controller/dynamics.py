"""Rigid-body quantities the QP needs, computed by Pinocchio each tick.

Everything here is Pinocchio's; this module only gathers it: mass matrix, nonlinear effects, frame
Jacobians with their drift accelerations ``Jdot v`` (the acceleration of a frame when ``q_dd = 0``), and the
centre of mass with its Jacobian and drift.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from nao_kick.robot import Robot

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class FrameTerms:
    """Kinematics of one frame.

    Attributes:
        placement: World pose of the frame.
        jacobian_local: Jacobian ``(6, n_v)`` in the frame's own axes (``[linear; angular]``).
        jacobian_world: Jacobian ``(6, n_v)`` at the frame origin in world axes.
        drift_local: Classical drift acceleration ``Jdot v`` ``(6,)`` in the frame's axes [m/s^2, rad/s^2].
        drift_world: The same in world axes.
        velocity_world: Velocity ``(6,)`` of the frame origin in world axes [m/s, rad/s].

    """

    placement: pin.SE3
    jacobian_local: np.ndarray
    jacobian_world: np.ndarray
    drift_local: np.ndarray
    drift_world: np.ndarray
    velocity_world: np.ndarray


@dataclass(frozen=True)
class DynamicsTerms:
    """Whole-body quantities at one state ``(q, v)``.

    Attributes:
        q: Configuration ``(n_q,)``.
        v: Velocity ``(n_v,)``.
        mass_matrix: ``M(q)`` ``(n_v, n_v)``, symmetric, including rotor armature.
        nonlinear: ``h(q, v) = C(q, v) v + g(q)`` ``(n_v,)``.
        com: Centre of mass ``(3,)`` [m] (world).
        com_velocity: ``(3,)`` [m/s].
        com_jacobian: ``(3, n_v)``.
        com_drift: ``Jdot_com v`` ``(3,)`` [m/s^2].
        frames: Terms per requested frame name.

    """

    q: np.ndarray
    v: np.ndarray
    mass_matrix: np.ndarray
    nonlinear: np.ndarray
    com: np.ndarray
    com_velocity: np.ndarray
    com_jacobian: np.ndarray
    com_drift: np.ndarray
    frames: dict[str, FrameTerms]


class DynamicsEvaluator:
    """Evaluates :class:`DynamicsTerms` for a fixed set of frames (keeps one ``pinocchio.Data``).

    Args:
        robot: The robot model.
        frames: Names of the frames whose kinematics are needed (e.g. ``l_sole``, ``r_sole``, ``torso``).

    """

    def __init__(self, robot: Robot, frames: tuple[str, ...]) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        self._frames = {name: robot.frame_id(name) for name in frames}
        self._zero = np.zeros(robot.nv)

    def __call__(self, q: np.ndarray, v: np.ndarray) -> DynamicsTerms:
        """Compute all terms at ``(q, v)``.

        Args:
            q: Configuration ``(n_q,)`` (Pinocchio layout, unit quaternion).
            v: Velocity ``(n_v,)``.

        """
        model, data = self.robot.model, self.data
        pin.computeAllTerms(model, data, q, v)
        mass = np.triu(data.M)  # Pinocchio fills the upper triangle: mirror it
        mass += np.triu(data.M, 1).T
        nle = data.nle.copy()
        com_jac = data.Jcom.copy()
        com = data.com[0].copy()
        com_vel = data.vcom[0].copy()
        pin.updateFramePlacements(model, data)
        jac = {}
        for name, fid in self._frames.items():  # getFrameJacobian returns arrays of their own
            jl = pin.getFrameJacobian(model, data, fid, LOCAL)
            jw = pin.getFrameJacobian(model, data, fid, WORLD_ALIGNED)
            jac[name] = (data.oMf[fid].copy(), jl, jw)
        # Drift terms: accelerations with q_dd = 0.
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.centerOfMass(model, data, q, v, self._zero)
        com_drift = data.acom[0].copy()
        frames = {}
        for name, fid in self._frames.items():
            placement, jl, jw = jac[name]
            dl = pin.getFrameClassicalAcceleration(model, data, fid, LOCAL).vector.copy()
            dw = pin.getFrameClassicalAcceleration(model, data, fid, WORLD_ALIGNED).vector.copy()
            vw = pin.getFrameVelocity(model, data, fid, WORLD_ALIGNED).vector.copy()
            frames[name] = FrameTerms(placement, jl, jw, dl, dw, vw)
        return DynamicsTerms(
            q=np.array(q, dtype=float),
            v=np.array(v, dtype=float),
            mass_matrix=mass,
            nonlinear=nle,
            com=com,
            com_velocity=com_vel,
            com_jacobian=com_jac,
            com_drift=com_drift,
            frames=frames,
        )
