"""Write ``nao_kick/assets/nao_v5.xml`` (the robot) from the NAO V5 fact sheet.

The fact sheet is ``../shared/nao_v5/parameters.json`` (masses, centres of mass, inertia tensors about the
CoM, joint origins/axes/limits, motor data, sole geometry). This script is the only producer of the robot
file; the file is committed so that nothing at run time needs the fact sheet.
``tests/test_model.py`` regenerates it (when the fact sheet is present) and checks that the committed
file is up to date.

Usage::

    python tools/build_model.py [--params PATH] [--out PATH] [--check]

Every servo is MuJoCo's ``dcmotor`` actuator. From the fact sheet (``motors``): the motor type of each joint,
its gear ratio, and the datasheet's stall torque and no-load speed at the nominal voltage. The servo is
written as the equivalent motor at the joint (``gear`` 1), so that ``ctrl`` is the target joint angle [rad]:
stall torque ``tau_s = eta * ratio * tau_stall``, no-load speed ``w_0 = w_no_load / ratio``; MuJoCo derives
``K = V / w_0`` and ``R = K V / tau_s``, and the torque falls linearly from ``tau_s`` at rest to 0 at ``w_0``
(back-EMF) with the drive voltage clamped to ``V``. The voltage ``V`` cancels from that line; the motor
board's position loop is the actuator's own PD controller (``input="pos"``).

Choices that are not in the fact sheet (each written into the XML as a comment too; their ranges are the
model mismatch's, ``nao_kick_env/config.py``, see docs/how-it-works.md):

* Gear efficiency ``eta`` = GEAR_EFFICIENCY (0.5): the fact sheet has none. Joint stall torques at 0.5:
  6.54 N m (type 1, 201.3:1), 4.25 N m (type 1, 130.85:1), 1.07/1.24 N m (type 3), 0.24 N m (wrists).
  Independent models put a leg joint's torque anywhere from the URDF's 3.0-3.35 N m ("treat as nominal,
  not as peak", i.e. eta ~ 0.25-0.4 against the stall torque) to the datasheet's 8.5-13 N m (eta = 1).
  A multi-stage spur gearbox of this ratio loses 30-60 % of the torque; 0.5 lets the model stand and kick
  on one leg as the real NAO does.
* The motor board's position loop: ``kp`` = stall torque / 0.05 rad (NAO's boards reach full current a
  few degrees from the target at stiffness 1.0; 0.05 rad = 2.9 deg saturates it) and ``kd`` for a damping
  ratio of about 0.7 on the reflected rotor inertia plus the child chain's inertia about the joint in the
  zero posture (computed below). No published gains exist.
* Rotor inertia (``armature`` = J_rotor * ratio^2): the fact sheet has none; J_rotor is estimated from the
  size class of the three motors (22 mm: 1.0e-7 kg m^2, 17 mm and 16 mm: 3.0e-8 kg m^2).
* Joint friction (``frictionloss``): FRICTION_SHARE (1 %) of the joint's stall torque, the dry friction of
  a high-ratio gearbox back-driven at rest; the fact sheet has none.
* Actuation latency: each actuator keeps a history of its targets (``nsample`` HISTORY_SAMPLES) so that a
  ``delay`` can be set (0 nominal; the model mismatch draws one per episode).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_PARAMS = ROOT.parent / "shared" / "nao_v5" / "parameters.json"
DEFAULT_OUT = ROOT / "nao_kick" / "assets" / "nao_v5.xml"

#: Rotor inertia estimate per motor type [kg m^2] (see module docstring).
ROTOR_INERTIA = {"1": 1.0e-7, "2": 3.0e-8, "3": 3.0e-8}
#: The assumed gear efficiency (see module docstring).
GEAR_EFFICIENCY = 0.5
#: Dry joint friction as a share of the joint's stall torque (see module docstring).
FRICTION_SHARE = 0.01
#: Reference drive voltage [V]: it sets K and R but cancels from the torque-speed line (Vmax = V).
VOLTAGE = 12.0
#: Samples of each actuator's target history: enough for 0.1 s of latency at a 0.25 ms timestep.
HISTORY_SAMPLES = 512
#: Position error at which the servo saturates [rad].
SATURATION_ERROR_RAD = 0.05
#: Target damping ratio of each servo.
SERVO_DAMPING_RATIO = 0.7

#: Foot collision outline relative to the sole point (ankle frame, z up), [m]: a box over ``FOOT_X`` and a
#: vertical toe cylinder of radius ``FOOT_HALF_WIDTH`` on the box's front edge, both ``2 FOOT_HALF_WIDTH``
#: wide and centred ``FOOT_Y_CENTRE`` towards the outer side, so that the plan-view outline matches the
#: team-measured 162 x 86 mm sole rectangle of the fact sheet (``full_sole_rectangle_left_recommended``)
#: with a rounded toe. The file also states these dimensions as ``foot:*`` numerics (:func:`foot_numerics`),
#: which ``nao_kick/constants.py`` reads.
FOOT_X = (-0.048, 0.071)
FOOT_HALF_WIDTH = 0.043
FOOT_Y_CENTRE = 0.005  # towards the outer side
FOOT_HEIGHT = 0.040

#: Simple collision shapes per link (frame of the link), no meshes. (type, size, fromto or pos).
COLLISION = {
    "torso": [("box", "0.05 0.065 0.075", "pos", "-0.01 0 0.045")],
    "Head": [("sphere", "0.06", "pos", "0 0 0.055")],
    "LBicep": [("capsule", "0.028", "fromto", "0.01 0 0 0.09 0.015 0")],
    "RBicep": [("capsule", "0.028", "fromto", "0.01 0 0 0.09 -0.015 0")],
    "LForeArm": [("capsule", "0.024", "fromto", "0.0 0 0 0.05 0 0")],
    "RForeArm": [("capsule", "0.024", "fromto", "0.0 0 0 0.05 0 0")],
    "l_wrist": [("capsule", "0.02", "fromto", "0.0 0 0 0.06 0 -0.01")],
    "r_wrist": [("capsule", "0.02", "fromto", "0.0 0 0 0.06 0 -0.01")],
    "LThigh": [("capsule", "0.03", "fromto", "0 0 -0.015 0 0 -0.085")],
    "RThigh": [("capsule", "0.03", "fromto", "0 0 -0.015 0 0 -0.085")],
    "LTibia": [("capsule", "0.028", "fromto", "0 0 -0.015 0 0 -0.088")],
    "RTibia": [("capsule", "0.028", "fromto", "0 0 -0.015 0 0 -0.088")],
}


def _fmt(values) -> str:
    return " ".join(f"{float(v):.10g}" for v in values)


def _inertia_matrix(d: dict) -> np.ndarray:
    return np.array(
        [
            [d["ixx"], d["ixy"], d["ixz"]],
            [d["ixy"], d["iyy"], d["iyz"]],
            [d["ixz"], d["iyz"], d["izz"]],
        ]
    )


def _subtree_inertia_about_axis(params: dict, joint: dict) -> float:
    """Moment of inertia [kg m^2] of the chain below ``joint`` about its axis, zero posture."""
    children: dict[str, list[dict]] = {}
    for j in params["joints"]:
        children.setdefault(j["parent"], []).append(j)
    axis = np.asarray(joint["axis"], dtype=float)
    axis /= np.linalg.norm(axis)
    total = 0.0
    stack = [(joint["child"], np.zeros(3))]  # (link, link origin relative to the joint)
    while stack:
        link, origin = stack.pop()
        data = params["links"][link]
        r = origin + np.asarray(data["com"])
        r_perp = r - axis * (axis @ r)
        total += axis @ _inertia_matrix(data["inertia_com"]) @ axis + data["mass"] * (r_perp @ r_perp)
        for c in children.get(link, []):
            stack.append((c["child"], origin + np.asarray(c["origin_xyz"])))
    return float(total)


def foot_numerics() -> dict[str, float]:
    """The foot's dimensions [m] of the left foot, sole frame (x forward, y left; the right foot mirrors y).

    ``x_back`` / ``x_tip``: rear edge / toe tip of the plan-view outline; ``x_toe``: the toe cylinder's
    axis, the front end of the flat sole; ``y_inner`` / ``y_outer``: distance of the inner / outer edge
    from the sole point; ``toe_y``: outward offset of the toe axis; ``toe_radius``; ``height``: of the
    collision box and cylinder above the sole.
    """
    return {
        "x_back": FOOT_X[0],
        "x_toe": FOOT_X[1],
        "x_tip": FOOT_X[1] + FOOT_HALF_WIDTH,
        "y_inner": FOOT_HALF_WIDTH - FOOT_Y_CENTRE,
        "y_outer": FOOT_HALF_WIDTH + FOOT_Y_CENTRE,
        "toe_y": FOOT_Y_CENTRE,
        "toe_radius": FOOT_HALF_WIDTH,
        "height": FOOT_HEIGHT,
    }


def motor_table(params: dict) -> dict[str, dict[str, float]]:
    """Per motor type: stall torque [N m], no-load speed [rad/s], continuous torque [N m] from the datasheet."""
    table = {}
    for key, m in params["motors"]["motor_models_NAO6_datasheet"].items():
        if key.isdigit():
            table[key] = {
                "stall": float(m["stall_mNm"].split()[0]) * 1e-3,
                "no_load": float(m["no_load_rpm"].split()[0]) * 2.0 * math.pi / 60.0,
                "continuous": float(m["continuous_mNm"].split()[0]) * 1e-3,
            }
    return table


def build(params: dict) -> str:
    """Return the robot MJCF text for the fact sheet ``params``."""
    links = params["links"]
    joints = {j["child"]: j for j in params["joints"]}
    children: dict[str, list[str]] = {}
    for j in params["joints"]:
        children.setdefault(j["parent"], []).append(j["child"])
    sole = params["fixed_frames"]
    frames_by_parent: dict[str, list[tuple[str, dict]]] = {}
    for name, fr in sole.items():
        frames_by_parent.setdefault(fr["parent"], []).append((name, fr))

    motors = motor_table(params)
    servo: dict[str, dict[str, float]] = {}
    for j in params["joints"]:
        ratio = j["motor"]["reduction_ratio"]
        motor = motors[j["motor"]["type"]]
        armature = ROTOR_INERTIA[j["motor"]["type"]] * ratio**2
        stall = motor["stall"] * ratio * GEAR_EFFICIENCY
        kp = stall / SATURATION_ERROR_RAD
        inertia = armature + _subtree_inertia_about_axis(params, j)
        kv = 2.0 * SERVO_DAMPING_RATIO * math.sqrt(kp * inertia)
        servo[j["name"]] = {
            "armature": armature, "kp": kp, "kv": kv, "stall": stall, "no_load": motor["no_load"] / ratio,
            "continuous": motor["continuous"] * ratio * GEAR_EFFICIENCY, "friction": FRICTION_SHARE * stall,
        }  # fmt: skip

    out: list[str] = []
    w = out.append
    w('<mujoco model="nao_v5">')
    w("  <!-- NAO V5 (H25), generated by tools/build_model.py from shared/nao_v5/parameters.json.")
    w("       Do not edit by hand: edit the generator and rerun it. Facts: masses, CoMs, inertia tensors")
    w("       about the CoM, joint origins/axes/limits (Aldebaran V5 doc), sole offset 45.19 mm, motor")
    w("       types, gear ratios, datasheet stall torques and no-load speeds. Servos: dcmotor at the joint,")
    w("       stall torque = datasheet stall x ratio x gear efficiency 0.5, no-load speed = datasheet / ratio;")
    w("       position loop kp = stall / 0.05 rad, kd for damping ratio 0.7; armature = estimated rotor")
    w("       inertia x ratio^2; frictionloss = 1 % of the stall torque (choices: the generator's docstring). -->")
    w('  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>')
    w('  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>')
    w("  <default>")
    w('    <default class="nao">')
    w('      <geom contype="2" conaffinity="1" condim="3" friction="0.7 0.005 0.0001" rgba="0.85 0.85 0.9 1"/>')
    w('      <site size="0.005" rgba="1 0.2 0.2 1"/>')
    w('      <default class="foot">')
    w('        <geom condim="4" friction="0.7 0.01 0.0001" rgba="0.3 0.3 0.35 1"/>')
    w("      </default>")
    w("    </default>")
    w("  </default>")
    w("  <worldbody>")

    def emit_body(link: str, indent: int) -> None:
        pad = " " * indent
        data = links[link]
        j = joints.get(link)
        pos = j["origin_xyz"] if j else [0.0, 0.0, 0.0]
        if j is None:
            w(f'{pad}<body name="{link}" childclass="nao" pos="0 0 0.333">')
            w(f'{pad}  <freejoint name="root"/>')
        else:
            w(f'{pad}<body name="{link}" pos="{_fmt(pos)}">')
            s = servo[j["name"]]
            w(
                f'{pad}  <joint name="{j["name"]}" type="hinge" axis="{_fmt(j["axis"])}" '
                f'range="{_fmt([j["lower"], j["upper"]])}" armature="{s["armature"]:.6g}" '
                f'frictionloss="{s["friction"]:.6g}"/>'
            )
        ic = data["inertia_com"]
        w(
            f'{pad}  <inertial pos="{_fmt(data["com"])}" mass="{data["mass"]:.10g}" '
            f'fullinertia="{_fmt([ic["ixx"], ic["iyy"], ic["izz"], ic["ixy"], ic["ixz"], ic["iyz"]])}"/>'
        )
        for gtype, size, key, val in COLLISION.get(link, []):
            w(f'{pad}  <geom name="{link}_geom" type="{gtype}" size="{size}" {key}="{val}"/>')
        if link in ("l_ankle", "r_ankle"):
            side = 1.0 if link == "l_ankle" else -1.0
            h = params["foot"]["sole_offset_below_ankle"]
            zc = -h + FOOT_HEIGHT / 2
            xc = 0.5 * (FOOT_X[0] + FOOT_X[1])
            hx = 0.5 * (FOOT_X[1] - FOOT_X[0])
            yc = side * FOOT_Y_CENTRE
            prefix = "l" if side > 0 else "r"
            w(
                f'{pad}  <geom name="{prefix}_foot" class="foot" type="box" '
                f'size="{_fmt([hx, FOOT_HALF_WIDTH, FOOT_HEIGHT / 2])}" pos="{_fmt([xc, yc, zc])}"/>'
            )
            w(
                f'{pad}  <geom name="{prefix}_toe" class="foot" type="cylinder" '
                f'size="{_fmt([FOOT_HALF_WIDTH, FOOT_HEIGHT / 2])}" pos="{_fmt([FOOT_X[1], yc, zc])}"/>'
            )
        for name, fr in frames_by_parent.get(link, []):
            if fr["rpy"] and any(abs(a) > 0 for a in fr["rpy"]):
                r, p, y = fr["rpy"]
                w(f'{pad}  <site name="{name}" pos="{_fmt(fr["xyz"])}" euler="{_fmt([r, p, y])}"/>')
            else:
                w(f'{pad}  <site name="{name}" pos="{_fmt(fr["xyz"])}"/>')
        for child in children.get(link, []):
            emit_body(child, indent + 2)
        w(f"{pad}</body>")

    emit_body("torso", 4)
    w("  </worldbody>")
    w("  <contact>")
    w('    <exclude body1="torso" body2="LThigh"/>')
    w('    <exclude body1="torso" body2="RThigh"/>')
    for a in ("l_foot", "l_toe"):
        for b in ("r_foot", "r_toe"):
            w(f'    <pair geom1="{a}" geom2="{b}" condim="3" friction="0.5 0.5"/>')
    w('    <pair geom1="LTibia_geom" geom2="RTibia_geom" condim="3" friction="0.5 0.5"/>')
    w("  </contact>")
    w("  <equality>")
    w("    <!-- LHipYawPitch and RHipYawPitch are driven by one motor: q_R = q_L. -->")
    w(
        '    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" '
        'polycoef="0 1 0 0 0" solref="0.004 1"/>'
    )
    w("  </equality>")
    w("  <custom>")
    w("    <!-- The gear efficiency the stall torques below assume (not in the fact sheet: a choice). -->")
    w(f'    <numeric name="servo:gear_efficiency" data="{GEAR_EFFICIENCY:g}"/>')
    w("    <!-- Continuous (thermal) torque of each servo at the joint [N m]: datasheet continuous torque x")
    w("         ratio x gear efficiency. Not a limit of the simulation (a kick lasts 1-2 s); reported. -->")
    for j in params["joints"]:
        if j["name"] != "RHipYawPitch":
            w(f'    <numeric name="continuous_torque:{j["name"]}" data="{servo[j["name"]]["continuous"]:.6g}"/>')
    w("    <!-- Foot dimensions [m] (the left foot's sole frame; the right foot mirrors y), as the foot geoms")
    w("         are built from them, for code that needs the outline without MuJoCo. -->")
    for name, value in foot_numerics().items():
        w(f'    <numeric name="foot:{name}" data="{_fmt([value])}"/>')
    w("  </custom>")
    w("  <actuator>")
    for j in params["joints"]:
        if j["name"] == "RHipYawPitch":
            continue  # one motor drives both hip yaw-pitch joints (equality above)
        s = servo[j["name"]]
        w(
            f'    <dcmotor name="{j["name"]}" joint="{j["name"]}" input="pos" '
            f'nominal="{VOLTAGE:g} {s["stall"]:.6g} {s["no_load"]:.6g}" '
            f'controller="{s["kp"]:.6g} 0 {s["kv"]:.6g} 0 0 {VOLTAGE:g}" '
            f'ctrlrange="{_fmt([j["lower"], j["upper"]])}" nsample="{HISTORY_SAMPLES}"/>'
        )
    w("  </actuator>")
    w("</mujoco>")
    return "\n".join(out) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", type=Path, default=DEFAULT_PARAMS)
    ap.add_argument("--out", type=Path, default=DEFAULT_OUT)
    ap.add_argument("--check", action="store_true", help="exit 1 if the committed file is out of date")
    args = ap.parse_args(argv)
    text = build(json.loads(args.params.read_text()))
    if args.check:
        same = args.out.exists() and args.out.read_text() == text
        print("up to date" if same else f"{args.out} is out of date: rerun tools/build_model.py")
        return 0 if same else 1
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
