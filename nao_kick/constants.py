"""Geometric and physical constants of the robot and the scene, read from their files at import.

The robot file ``nao_kick/assets/nao_v5.xml`` (written by ``tools/build_model.py`` from the fact sheet) and
the scene file ``scene.xml`` that includes it are the only description of the robot and its surroundings;
the constants that several modules need (planner, controller, simulation measurements) are read from them
here with :mod:`xml.etree`, so this module imports neither MuJoCo nor Pinocchio.

Foot frame: the sole frame of the left foot (``l_sole``, on the sole below the ankle; x forward, y left,
z up); the right foot mirrors y. All lengths in metres.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

#: The robot file (MJCF), the single description of the robot.
MODEL_PATH = Path(__file__).resolve().parent / "assets" / "nao_v5.xml"
#: The scene file (floor, ball, ``stand`` keyframe) that includes :data:`MODEL_PATH`.
SCENE_PATH = MODEL_PATH.with_name("scene.xml")

#: MuJoCo's gravity where a file sets none [m/s^2].
_MUJOCO_DEFAULT_GRAVITY = "0 0 -9.81"

_ROBOT = ET.parse(MODEL_PATH).getroot()
_SCENE = ET.parse(SCENE_PATH).getroot()


def _element(root: ET.Element, tag: str, name: str) -> ET.Element:
    for el in root.iter(tag):
        if el.attrib.get("name") == name:
            return el
    raise ValueError(f"no <{tag} name={name!r}> in {root.attrib.get('model', 'the model file')}")


def _numbers(text: str) -> tuple[float, ...]:
    return tuple(float(x) for x in text.split())


def _foot(name: str) -> float:
    (value,) = _numbers(_element(_ROBOT, "numeric", f"foot:{name}").attrib["data"])
    return value


def _gravity() -> float:
    """Magnitude of the scene's gravity (the scene's ``<option>``, else the robot file's, else MuJoCo's)."""
    text = _MUJOCO_DEFAULT_GRAVITY
    for root in (_ROBOT, _SCENE):  # the scene's option overrides the included robot file's
        for option in root.iter("option"):
            text = option.attrib.get("gravity", text)
    gx, gy, gz = _numbers(text)
    if gx or gy or gz >= 0:
        raise ValueError(f"gravity {text!r} does not point down along -z")
    return -gz


def _coupled_joints() -> tuple[str, str]:
    """``(leader, follower)`` of the hip yaw-pitch equality ``q_follower = q_leader``."""
    eq = _element(_ROBOT, "joint", "hip_yaw_pitch_coupling")
    if _numbers(eq.attrib.get("polycoef", "0 1 0 0 0")) != (0.0, 1.0, 0.0, 0.0, 0.0):
        raise ValueError(f"hip_yaw_pitch_coupling: polycoef {eq.attrib['polycoef']!r} is not q1 = q2")
    return eq.attrib["joint2"], eq.attrib["joint1"]


#: Sole point below the ankle (AnkleRoll axis) [m]: the ``l_sole`` site's depth (fact sheet: 45.19 mm).
SOLE_BELOW_ANKLE: float = -_numbers(_element(_ROBOT, "site", "l_sole").attrib["pos"])[2]
#: Rear edge of the foot outline [m] (negative: behind the sole point).
FOOT_X_BACK: float = _foot("x_back")
#: Toe cylinder axis [m]: the front end of the flat part of the sole; the toe is rounded beyond it.
FOOT_X_TOE: float = _foot("x_toe")
#: Toe tip, the front end of the outline [m] (``FOOT_X_TOE + TOE_RADIUS``).
FOOT_X_TIP: float = _foot("x_tip")
#: Sole point to the inner edge of the foot (towards the other foot) [m], a positive distance.
FOOT_Y_INNER: float = _foot("y_inner")
#: Sole point to the outer edge of the foot [m].
FOOT_Y_OUTER: float = _foot("y_outer")
#: Outward offset of the toe cylinder's axis from the sole point [m].
TOE_Y_OFFSET: float = _foot("toe_y")
#: Radius of the toe cylinder (half the foot's width) [m].
TOE_RADIUS: float = _foot("toe_radius")
#: Height of the foot's collision box and toe cylinder above the sole [m].
FOOT_HEIGHT: float = _foot("height")
#: Plan-view sole outline per foot, ``((x_min, x_max), (y_min, y_max))`` [m] in that foot's sole frame.
SOLE_OUTLINE: dict[str, tuple[tuple[float, float], tuple[float, float]]] = {
    "left": ((FOOT_X_BACK, FOOT_X_TIP), (-FOOT_Y_INNER, FOOT_Y_OUTER)),
    "right": ((FOOT_X_BACK, FOOT_X_TIP), (-FOOT_Y_OUTER, FOOT_Y_INNER)),
}
#: The coupled joint pair ``(leader, follower)``: one motor drives both, the follower repeats the leader.
COUPLED_JOINTS: tuple[str, str] = _coupled_joints()
#: Ball radius [m] (the scene's ``ball`` geom).
BALL_RADIUS: float = _numbers(_element(_SCENE, "geom", "ball").attrib["size"])[0]
#: Ball mass [kg] (the ``ball`` body's inertial).
BALL_MASS: float = float(_element(_SCENE, "body", "ball").find("inertial").attrib["mass"])
#: Ball moment of inertia about its centre [kg m^2] (the inertial's first diagonal entry; a sphere's are equal).
BALL_INERTIA: float = _numbers(_element(_SCENE, "body", "ball").find("inertial").attrib["diaginertia"])[0]
#: Ball-turf friction ``(sliding [-], torsional [m], rolling [m])``: the ball geom's, which has contact priority
#: over the floor, so MuJoCo uses its coefficients for the ball's floor contacts.
BALL_FRICTION: tuple[float, float, float] = _numbers(_element(_SCENE, "geom", "ball").attrib["friction"])
#: Half the size ``(x, y)`` [m] of the field patch (the ``floor`` plane, centred on the world origin): the SPL
#: carpet's total size 10.4 m x 7.4 m (field lines plus the border strip).
FIELD_HALF_SIZE: tuple[float, float] = _numbers(_element(_SCENE, "geom", "floor").attrib["size"])[:2]
#: Gravitational acceleration [m/s^2] (magnitude, along -z).
GRAVITY: float = _gravity()

#: The gear efficiency the robot file's servo stall torques assume (``servo:gear_efficiency``).
GEAR_EFFICIENCY: float = float(_element(_ROBOT, "numeric", "servo:gear_efficiency").attrib["data"])


def _no_load_speed(joint: str) -> float:
    """No-load speed [rad/s] of the ``dcmotor`` driving ``joint`` (the third ``nominal`` entry)."""
    for el in _ROBOT.iter("dcmotor"):
        if el.attrib.get("joint") == joint:
            return _numbers(el.attrib["nominal"])[2]
    raise ValueError(f"no <dcmotor joint={joint!r}> in the robot file")


#: Hip-to-knee length of the leg [m] (the ``LTibia`` body's offset below the thigh).
THIGH_LENGTH: float = -_numbers(_element(_ROBOT, "body", "LTibia").attrib["pos"])[2]
#: Knee-to-ankle length of the leg [m] (the ``LAnklePitch`` body's offset below the knee).
TIBIA_LENGTH: float = -_numbers(_element(_ROBOT, "body", "LAnklePitch").attrib["pos"])[2]
#: No-load speed [rad/s] of the motor behind each leg joint (left leg; the right leg mirrors it).
LEG_NO_LOAD_SPEED: dict[str, float] = {
    j: _no_load_speed(f"L{j}") for j in ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
}


def _capsule(name: str) -> tuple[float, float, float]:
    """``(radius, top, bottom)`` of a capsule geom along its body's -z axis [m] (``fromto="0 0 -top 0 0 -bottom"``)."""
    el = _element(_ROBOT, "geom", name)
    x0, y0, z0, x1, y1, z1 = _numbers(el.attrib["fromto"])
    if x0 or y0 or x1 or y1:
        raise ValueError(f"{name}: capsule not along the body's z axis")
    return _numbers(el.attrib["size"])[0], -z0, -z1


#: The shin's collision capsule: radius, and its ends' distances below the knee along the tibia [m].
SHIN_RADIUS, SHIN_TOP, SHIN_BOTTOM = _capsule("LTibia_geom")
