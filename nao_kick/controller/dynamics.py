"""Rigid-body quantities the QP needs, computed by Pinocchio each tick.

Everything here is Pinocchio's; this module only gathers it: mass matrix, nonlinear effects, frame
Jacobians with their drift accelerations ``Jdot v`` (the acceleration of a frame when ``q_dd = 0``), and the
centre of mass with its Jacobian and drift.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from nao_kick.robot import Robot

LOCAL = pin.ReferenceFrame.LOCAL
WORLD_ALIGNED = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class FrameTerms(NamedTuple):
    """Kinematics of one frame; a quantity the evaluator was not asked for is ``None``.

    Attributes:
        placement: World pose of the frame.
        jacobian_local: Jacobian ``(6, n_v)`` in the frame's own axes (``[linear; angular]``).
        jacobian_world: Jacobian ``(6, n_v)`` at the frame origin in world axes.
        drift_local: Classical drift acceleration ``Jdot v`` ``(6,)`` in the frame's axes [m/s^2, rad/s^2].
        drift_world: The same in world axes.
        velocity_world: Velocity ``(6,)`` of the frame origin in world axes [m/s, rad/s].

    """

    placement: pin.SE3 | None = None
    jacobian_local: np.ndarray | None = None
    jacobian_world: np.ndarray | None = None
    drift_local: np.ndarray | None = None
    drift_world: np.ndarray | None = None
    velocity_world: np.ndarray | None = None


class DynamicsTerms(NamedTuple):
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

    A call computes every frame's quantities unless told which it needs: a support sole only its local
    Jacobian and drift, a tracked frame (kick sole, torso) only its placement and world-aligned terms. What
    it computes is the same to the bit either way.

    Args:
        robot: The robot model.
        frames: Names of the frames whose kinematics are needed (e.g. ``l_sole``, ``r_sole``, ``torso``).

    """

    def __init__(self, robot: Robot, frames: tuple[str, ...]) -> None:
        self.robot = robot
        self.data = robot.model.createData()
        self._frames = {name: robot.frame_id(name) for name in frames}
        self._zero = np.zeros(robot.nv)
        self._below_diagonal = np.tril(np.ones((robot.nv, robot.nv), dtype=bool), -1)

    def __call__(
        self,
        q: np.ndarray,
        v: np.ndarray,
        local: Iterable[str] | None = None,
        world: Iterable[str] | None = None,
    ) -> DynamicsTerms:
        """Compute the terms at ``(q, v)``.

        Args:
            q: Configuration ``(n_q,)`` (Pinocchio layout, unit quaternion).
            v: Velocity ``(n_v,)``.
            local: Frames whose local Jacobian and drift are needed (default: all frames).
            world: Frames whose placement, world-aligned Jacobian, drift and velocity are needed (default: all
                frames). A frame in neither has no entry in :attr:`DynamicsTerms.frames`.

        """
        model, data = self.robot.model, self.data
        local = self._frames if local is None else local
        world = self._frames if world is None else world
        pin.computeAllTerms(model, data, q, v)
        mass = data.M.copy()  # Pinocchio fills the upper triangle: mirror it
        np.copyto(mass, mass.T, where=self._below_diagonal)
        nle = data.nle.copy()
        com_jac = data.Jcom.copy()
        com = data.com[0].copy()
        com_vel = data.vcom[0].copy()
        jac_local = {name: pin.getFrameJacobian(model, data, self._frames[name], LOCAL) for name in local}
        jac_world = {}
        for name in world:  # getFrameJacobian returns arrays of their own
            fid = self._frames[name]
            pin.updateFramePlacement(model, data, fid)
            jac_world[name] = (data.oMf[fid].copy(), pin.getFrameJacobian(model, data, fid, WORLD_ALIGNED))
        # Drift terms: accelerations with q_dd = 0.
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.centerOfMass(model, data, pin.KinematicLevel.ACCELERATION, False)
        com_drift = data.acom[0].copy()
        frames = {}
        for name, jl in jac_local.items():
            fid = self._frames[name]
            dl = pin.getFrameClassicalAcceleration(model, data, fid, LOCAL).vector.copy()
            frames[name] = FrameTerms(jacobian_local=jl, drift_local=dl)
        for name, (placement, jw) in jac_world.items():
            fid = self._frames[name]
            dw = pin.getFrameClassicalAcceleration(model, data, fid, WORLD_ALIGNED).vector.copy()
            vw = pin.getFrameVelocity(model, data, fid, WORLD_ALIGNED).vector.copy()
            frames[name] = frames.get(name, FrameTerms())._replace(
                placement=placement, jacobian_world=jw, drift_world=dw, velocity_world=vw
            )
        return DynamicsTerms(q, v, mass, nle, com, com_vel, com_jac, com_drift, frames)
