"""The NAO V5 as the controller sees it: Pinocchio on the project's one robot file.

The robot file ``nao_kick/assets/nao_v5.xml`` (MJCF) is the only description of the robot. MuJoCo
simulates it and Pinocchio loads it here with :func:`pinocchio.buildModelFromMJCF`; joints are always
addressed by name. Things Pinocchio's MJCF parser does not keep (actuator torque limits and servo gains,
joint velocity limits) are read from the same file with :mod:`xml.etree`, the hip yaw-pitch coupling by
:mod:`nao_kick.constants`.

This module depends on numpy and pinocchio only (no mujoco, no gymnasium).

Conventions (Pinocchio's): ``q = [p_torso (3), quat_xyzw (4), joints (24)]`` with ``n_q = 31``;
``v = [v_torso (3, torso frame), omega_torso (3, torso frame), joint rates (24)]`` with ``n_v = 30``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from nao_kick.constants import COUPLED_JOINTS, MODEL_PATH, SCENE_PATH

__all__ = [
    "COUPLED_JOINTS",
    "JOINT_NAMES",
    "LEG_JOINTS",
    "MODEL_PATH",
    "SCENE_PATH",
    "SOLE_FRAMES",
    "Robot",
    "ServoSpec",
    "keyframe_configuration",
    "load_robot",
    "read_keyframe",
]

#: The 24 body joints in the fact sheet's order.
JOINT_NAMES: tuple[str, ...] = (
    "HeadYaw", "HeadPitch",
    "LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw",
    "RShoulderPitch", "RShoulderRoll", "RElbowYaw", "RElbowRoll", "RWristYaw",
    "LHipYawPitch", "LHipRoll", "LHipPitch", "LKneePitch", "LAnklePitch", "LAnkleRoll",
    "RHipYawPitch", "RHipRoll", "RHipPitch", "RKneePitch", "RAnklePitch", "RAnkleRoll",
)  # fmt: skip
#: Leg joints of each side, hip to ankle.
LEG_JOINTS = {
    side: tuple(f"{p}{j}" for j in ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll"))
    for side, p in (("left", "L"), ("right", "R"))
}
#: Sole frames (45.19 mm below each ankle).
SOLE_FRAMES = {"left": "l_sole", "right": "r_sole"}


@dataclass(frozen=True)
class ServoSpec:
    """One servo as written in the robot file: a DC motor at the joint with the motor board's position loop.

    Attributes:
        joint: Joint name (also the actuator's name).
        kp: Position-loop stiffness [N m/rad].
        kv: Position-loop damping [N m s/rad] (on the joint velocity).
        torque_limit: Stall torque at the joint [N m]: the most torque at rest.
        no_load_speed: Speed at which the torque falls to zero [rad/s].

    """

    joint: str
    kp: float
    kv: float
    torque_limit: float
    no_load_speed: float

    def torque_bounds(self, velocity: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """The torque-speed line at joint ``velocity`` [rad/s]: ``(lower, upper)`` torque [N m].

        ``upper = tau_s (1 - w / w_0)`` and ``lower = -tau_s (1 + w / w_0)``, both capped to ``[-tau_s, tau_s]``:
        a DC motor with its drive voltage clamped, the torque falling linearly with the back-EMF.
        """
        w = np.asarray(velocity, float) / self.no_load_speed
        return np.maximum(-self.torque_limit * (1.0 + w), -self.torque_limit), np.minimum(
            self.torque_limit * (1.0 - w), self.torque_limit
        )


def _numbers(text: str) -> list[float]:
    return [float(x) for x in text.split()]


def _parse_servos(path: Path) -> dict[str, ServoSpec]:
    root = ET.parse(path).getroot()
    servos: dict[str, ServoSpec] = {}
    for act in root.iter("dcmotor"):
        voltage, stall, no_load = _numbers(act.attrib["nominal"])
        kp, _, kd, _, _, vmax = _numbers(act.attrib["controller"])
        if vmax != voltage:
            raise ValueError(f"actuator {act.attrib['name']}: drive voltage clamp {vmax} is not the nominal {voltage}")
        joint = act.attrib["joint"]
        servos[joint] = ServoSpec(joint=joint, kp=kp, kv=kd, torque_limit=stall, no_load_speed=no_load)
    return servos


@dataclass(frozen=True)
class Robot:
    """Pinocchio model of the NAO V5 plus the name maps and limits the controller needs.

    Build it with :func:`load_robot`. All index arrays follow Pinocchio's ``q``/``v`` layout.

    Attributes:
        model: The Pinocchio model (free-flyer torso + 24 revolute joints).
        path: The robot file it was built from.
        servos: Servo data per actuated joint name (23: ``RHipYawPitch`` has no motor of its own).

    """

    model: pin.Model
    path: Path
    servos: dict[str, ServoSpec] = field(repr=False)

    @cached_property
    def joint_names(self) -> tuple[str, ...]:
        """Names of the 24 revolute joints in Pinocchio's order."""
        return tuple(self.model.names[i] for i in range(2, self.model.njoints))

    def idx_q(self, name: str) -> int:
        """Index of joint ``name`` in ``q``."""
        return int(self.model.joints[self.model.getJointId(name)].idx_q)

    def idx_v(self, name: str) -> int:
        """Index of joint ``name`` in ``v``."""
        return int(self.model.joints[self.model.getJointId(name)].idx_v)

    def frame_id(self, name: str, kind: pin.FrameType | None = None) -> int:
        """Pinocchio frame id of ``name`` (raises ``KeyError`` if absent).

        Args:
            name: Frame name (a site such as ``l_sole``, or a body name).
            kind: Frame type, needed where a body and a joint share a name (``LAnklePitch``);
                default: an operational frame (site) if one has the name, else a body.

        """
        if kind is None:
            kind = pin.FrameType.OP_FRAME if self.model.existFrame(name, pin.FrameType.OP_FRAME) else pin.FrameType.BODY
        fid = self.model.getFrameId(name, kind)
        if fid >= self.model.nframes:
            raise KeyError(f"no frame named {name!r} in {self.path.name}")
        return int(fid)

    @property
    def nq(self) -> int:
        """Configuration size ``n_q`` (31)."""
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        """Velocity size ``n_v`` (30)."""
        return int(self.model.nv)

    @cached_property
    def total_mass(self) -> float:
        """Total mass [kg]."""
        return float(sum(inertia.mass for inertia in self.model.inertias))

    @cached_property
    def q_lower(self) -> np.ndarray:
        """Lower joint position limits [rad], shape ``(24,)`` in :attr:`joint_names` order."""
        return np.array([self.model.lowerPositionLimit[self.idx_q(n)] for n in self.joint_names])

    @cached_property
    def q_upper(self) -> np.ndarray:
        """Upper joint position limits [rad], shape ``(24,)``."""
        return np.array([self.model.upperPositionLimit[self.idx_q(n)] for n in self.joint_names])

    @cached_property
    def v_limit(self) -> np.ndarray:
        """Joint velocity limits [rad/s], shape ``(24,)`` in :attr:`joint_names` order: each motor's no-load speed."""
        return np.array([self.servo_of(n).no_load_speed for n in self.joint_names])

    def servo_of(self, joint: str) -> ServoSpec:
        """The servo that drives ``joint`` (``RHipYawPitch``: the shared hip yaw-pitch motor)."""
        return self.servos[COUPLED_JOINTS[0] if joint == COUPLED_JOINTS[1] else joint]

    @cached_property
    def torque_limit(self) -> np.ndarray:
        """Per-joint torque limit [N m], shape ``(24,)``; the coupled pair shares its motor's limit."""
        lim = []
        for n in self.joint_names:
            src = COUPLED_JOINTS[0] if n == COUPLED_JOINTS[1] else n
            lim.append(self.servos[src].torque_limit)
        return np.array(lim)


def load_robot(path: Path | str = MODEL_PATH) -> Robot:
    """Load the robot file into Pinocchio.

    Args:
        path: The MJCF robot file (not a scene that includes it).

    Returns:
        The :class:`Robot`.

    Raises:
        ValueError: If the file does not hold the 24 NAO body joints or the servo data.

    """
    path = Path(path)
    model = pin.buildModelFromMJCF(str(path))
    robot = Robot(model=model, path=path, servos=_parse_servos(path))
    if set(robot.joint_names) != set(JOINT_NAMES):
        raise ValueError(f"{path.name}: joints {robot.joint_names} are not the 24 NAO body joints")
    missing = set(JOINT_NAMES) - set(robot.servos) - {COUPLED_JOINTS[1]}
    if missing:
        raise ValueError(f"{path.name}: no servo for joints {sorted(missing)}")
    return robot


def read_keyframe(name: str = "stand", scene: Path | str = SCENE_PATH) -> dict[str, float]:
    """Joint angles of a scene keyframe, by joint name, read from the scene file.

    The keyframe's ``qpos`` follows the scene's document order (the robot's free joint, its 24 hinges,
    then the ball); the joint order is read from the included robot file.

    Args:
        name: Keyframe name.
        scene: Scene file path.

    Returns:
        ``{"torso_pos": (3,), "torso_quat_wxyz": (4,), joint_name: angle [rad], ...}`` as a dict whose
        torso entries are numpy arrays.

    """
    scene = Path(scene)
    root = ET.parse(scene).getroot()
    include = root.find("include")
    robot_file = scene.parent / include.attrib["file"] if include is not None else MODEL_PATH
    joints = [j.attrib["name"] for j in ET.parse(robot_file).getroot().iter("joint") if "type" in j.attrib]
    for key in root.iter("key"):
        if key.attrib.get("name") == name:
            qpos = np.array([float(x) for x in key.attrib["qpos"].split()])
            out: dict = {"torso_pos": qpos[:3], "torso_quat_wxyz": qpos[3:7]}
            out.update({n: float(qpos[7 + i]) for i, n in enumerate(joints)})
            return out
    raise KeyError(f"no keyframe {name!r} in {scene.name}")


def keyframe_configuration(robot: Robot, name: str = "stand", scene: Path | str = SCENE_PATH) -> np.ndarray:
    """Pinocchio configuration ``q`` ``(n_q,)`` of a scene keyframe (joints mapped by name).

    Args:
        robot: The loaded robot.
        name: Keyframe name.
        scene: Scene file path.

    Returns:
        ``q`` with the torso quaternion in Pinocchio's ``xyzw`` order.

    """
    key = read_keyframe(name, scene)
    q = pin.neutral(robot.model)
    q[:3] = key["torso_pos"]
    w, x, y, z = key["torso_quat_wxyz"]
    q[3:7] = (x, y, z, w)
    for n in robot.joint_names:
        q[robot.idx_q(n)] = key[n]
    return q
