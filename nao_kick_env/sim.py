"""MuJoCo side of the one robot file: loading the scene and mapping state to Pinocchio by name.

MuJoCo's free joint stores ``qpos = [p, quat_wxyz]`` and ``qvel = [v_world, omega_body]``; Pinocchio's
free flyer uses ``q = [p, quat_xyzw]`` and ``v = [v_body, omega_body]`` (linear velocity of the torso
origin in the torso frame). :class:`StateMap` converts both ways; joints are matched by name.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from nao_kick.robot import JOINT_NAMES, SCENE_PATH, Robot


def load_scene(path: Path | str = SCENE_PATH) -> tuple[mujoco.MjModel, mujoco.MjData]:
    """Load the scene (robot file + floor + ball) into MuJoCo.

    Args:
        path: Scene MJCF path.

    Returns:
        ``(model, data)``.

    """
    model = mujoco.MjModel.from_xml_path(str(path))
    return model, mujoco.MjData(model)


def quat_wxyz_to_matrix(quat: np.ndarray) -> np.ndarray:
    """Rotation matrix ``(3, 3)`` of a unit quaternion ``(w, x, y, z)``."""
    mat = np.zeros(9)
    mujoco.mju_quat2Mat(mat, np.asarray(quat, dtype=float))
    return mat.reshape(3, 3)


@dataclass(frozen=True)
class StateMap:
    """Index maps between MuJoCo's ``qpos``/``qvel`` and Pinocchio's ``q``/``v``, by joint name.

    Attributes:
        root_qpos: MuJoCo ``qpos`` address of the robot's free joint.
        root_qvel: MuJoCo ``qvel`` address of the robot's free joint.
        mj_qpos: MuJoCo ``qpos`` address per joint, shape ``(24,)``, aligned with ``pin_q``.
        mj_qvel: MuJoCo ``qvel`` address per joint, shape ``(24,)``.
        pin_q: Pinocchio ``q`` index per joint, shape ``(24,)``.
        pin_v: Pinocchio ``v`` index per joint, shape ``(24,)``.
        names: The joint names these arrays are aligned with.
        nq: Pinocchio ``n_q``.
        nv: Pinocchio ``n_v``.

    """

    root_qpos: int
    root_qvel: int
    mj_qpos: np.ndarray
    mj_qvel: np.ndarray
    pin_q: np.ndarray
    pin_v: np.ndarray
    names: tuple[str, ...]
    nq: int
    nv: int

    @classmethod
    def build(cls, mj_model: mujoco.MjModel, robot: Robot, root: str = "root") -> StateMap:
        """Match the two models' joints by name.

        Args:
            mj_model: MuJoCo model of the scene (or the robot file).
            robot: Pinocchio robot built from the same robot file.
            root: Name of the robot's free joint.

        Returns:
            The map.

        """
        jroot = mj_model.joint(root)
        names = JOINT_NAMES
        return cls(
            root_qpos=int(jroot.qposadr[0]),
            root_qvel=int(jroot.dofadr[0]),
            mj_qpos=np.array([mj_model.joint(n).qposadr[0] for n in names]),
            mj_qvel=np.array([mj_model.joint(n).dofadr[0] for n in names]),
            pin_q=np.array([robot.idx_q(n) for n in names]),
            pin_v=np.array([robot.idx_v(n) for n in names]),
            names=names,
            nq=robot.nq,
            nv=robot.nv,
        )

    def to_pinocchio(self, qpos: np.ndarray, qvel: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """MuJoCo ``(qpos, qvel)`` -> Pinocchio ``(q (n_q,), v (n_v,))``."""
        q = np.empty(self.nq)
        v = np.empty(self.nv)
        r, rv = self.root_qpos, self.root_qvel
        q[:3] = qpos[r : r + 3]
        w, x, y, z = qpos[r + 3 : r + 7]
        q[3:7] = (x, y, z, w)
        rot = quat_wxyz_to_matrix(qpos[r + 3 : r + 7])
        v[:3] = rot.T @ qvel[rv : rv + 3]
        v[3:6] = qvel[rv + 3 : rv + 6]
        q[self.pin_q] = qpos[self.mj_qpos]
        v[self.pin_v] = qvel[self.mj_qvel]
        return q, v

    def to_mujoco(self, q: np.ndarray, v: np.ndarray, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Write Pinocchio ``(q, v)`` into MuJoCo's ``qpos``/``qvel`` in place (other entries untouched)."""
        r, rv = self.root_qpos, self.root_qvel
        qpos[r : r + 3] = q[:3]
        x, y, z, w = q[3:7]
        qpos[r + 3 : r + 7] = (w, x, y, z)
        rot = quat_wxyz_to_matrix(qpos[r + 3 : r + 7])
        qvel[rv : rv + 3] = rot @ v[:3]
        qvel[rv + 3 : rv + 6] = v[3:6]
        qpos[self.mj_qpos] = q[self.pin_q]
        qvel[self.mj_qvel] = v[self.pin_v]

    def velocity_jacobian(self, q: np.ndarray) -> np.ndarray:
        """``T`` ``(n_v, n_v)`` with MuJoCo's robot velocity (Pinocchio joint order) ``= T @ v``.

        Only the linear base block differs from the identity: ``v_world = R v_body``.

        Args:
            q: Pinocchio configuration ``(n_q,)``.

        """
        t = np.eye(self.nv)
        x, y, z, w = q[3:7]
        t[:3, :3] = quat_wxyz_to_matrix(np.array([w, x, y, z]))
        return t
