"""The kicking leg's joints against their motors' limits over one simulated kick (``nao-kick kick --plot-joints``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from nao_kick.robot import LEG_JOINTS
from nao_kick_env.runner import KickSimulation


def plot_joints(sim: KickSimulation, path: Path | str) -> Path:
    """Plot each kicking-leg joint's velocity and servo torque over the kick, with the motor's limits.

    Velocity against the no-load speed ``+-w_0``; torque against the torque-speed line at the measured
    velocity (``tau_s (1 - w / w_0)`` above, ``-tau_s (1 + w / w_0)`` below, both capped at the stall torque).

    Args:
        sim: A simulation whose kick has run (its metrics hold the joint trace).
        path: PNG to write.

    Returns:
        The path written.

    Raises:
        ValueError: The simulation has no plan or no recorded ticks.

    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    trace = sim.metrics.joint_trace
    if sim.plan is None or not trace:
        raise ValueError("plot_joints: no kick was simulated")
    t = np.array([e[0] for e in trace])
    qd = np.array([e[1] for e in trace])
    tau = np.array([e[2] for e in trace])
    names = list(sim.smap.names)
    joints = LEG_JOINTS[sim.plan.kick_foot]
    fig, axes = plt.subplots(len(joints), 2, figsize=(10, 2.0 * len(joints)), sharex=True)
    for row, joint in enumerate(joints):
        servo = sim.robot.servo_of(joint)
        w = qd[:, names.index(joint)]
        a = sim.model.actuator(joint).id if joint in sim.robot.servos else sim.model.actuator(servo.joint).id
        lo, hi = servo.torque_bounds(w)
        ax_v, ax_t = axes[row]
        ax_v.plot(t, w, lw=1)
        ax_v.axhline(servo.no_load_speed, color="r", lw=0.8, ls="--")
        ax_v.axhline(-servo.no_load_speed, color="r", lw=0.8, ls="--")
        ax_v.set_ylabel(f"{joint}\n[rad/s]", fontsize=8)
        ax_t.plot(t, tau[:, a], lw=1)
        ax_t.plot(t, hi, "r--", lw=0.8)
        ax_t.plot(t, lo, "r--", lw=0.8)
        ax_t.set_ylabel("[N m]", fontsize=8)
        for ax in (ax_v, ax_t):
            ax.axvline(sim.plan.t[sim.plan.impact_index], color="k", lw=0.6, ls=":")
            ax.grid(True, lw=0.3)
    axes[0, 0].set_title("joint velocity, no-load speed (dashed)")
    axes[0, 1].set_title("servo torque, its torque-speed limit (dashed)")
    axes[-1, 0].set_xlabel("time since the kick started [s]")
    axes[-1, 1].set_xlabel("time since the kick started [s]")
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
