"""The servos on a dyno: each motor type's torque-speed line from the robot file, with measured samples.

For one joint of each motor type the dyno (``nao_kick_env.dyno``: torso fixed, gravity off) drives the
joint against loads of 0-75 % of its stall torque and measures the steady speed; each sample (speed,
load + joint friction) should lie on the line from the stall torque at rest to zero at the no-load speed.
The table gives the measured speed against the line's speed at that torque (the arms' short travel leaves
their light-load samples short of settling).
Prints the table and writes the plot.

Usage::

    python -m studies.servo_dyno [--out docs/figures/torque_speed.png]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from nao_kick.robot import load_robot
from nao_kick_env.dyno import joint_friction, steady_speed

#: One joint per motor type and gear: (label, joint).
JOINTS = (
    ("type 1, 201.3:1 (hip yaw-pitch, hip roll, ankle roll)", "LHipRoll"),
    ("type 1, 130.85:1 (hip pitch, knee, ankle pitch)", "LKneePitch"),
    ("type 3, 150.27:1 (head yaw, shoulder pitch, elbow yaw)", "LShoulderPitch"),
    ("type 3, 173.22:1 (head pitch, shoulder roll, elbow roll)", "LShoulderRoll"),
    ("type 2, 50.61:1 (wrist yaw)", "LWristYaw"),
)
SHARES = (0.0, 0.25, 0.5, 0.75)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("docs/figures/torque_speed.png"))
    args = ap.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robot = load_robot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    print("| motor | joint | stall torque [N m] | no-load speed [rad/s] | load [% stall] | speed [rad/s] | "
          "speed off the line [%] |")  # fmt: skip
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for label, joint in JOINTS:
        s = robot.servos[joint]
        friction = joint_friction(joint)
        w = np.linspace(0.0, s.no_load_speed, 50)
        (line,) = ax.plot(w, s.torque_limit * (1 - w / s.no_load_speed), lw=1, label=label)
        for share in SHARES:
            load = share * s.torque_limit
            speed = steady_speed(joint, load)
            torque = load + friction
            off = 100 * (speed / (s.no_load_speed * (1 - torque / s.torque_limit)) - 1)  # speed against the line
            ax.plot(speed, torque, "o", color=line.get_color(), ms=4)
            print(f"| {label} | {joint} | {s.torque_limit:.3f} | {s.no_load_speed:.3f} | {100 * share:.0f} | "
                  f"{speed:.3f} | {off:+.2f} |")  # fmt: skip
    ax.set_xlabel("joint speed [rad/s]")
    ax.set_ylabel("joint torque [N m]")
    ax.set_title("servo torque-speed lines (robot file) and dyno samples (MuJoCo)")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    args.out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
