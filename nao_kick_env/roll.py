"""Where the kicked ball comes to rest: MuJoCo rolls it on after the kick until it stops or leaves the field.

After the kick (plan and hold time) the robot stands with its servos holding the last targets sent, and MuJoCo
goes on stepping the whole scene at its timestep: the ball rolls on the turf under its own contact physics
(sliding and rolling friction), nothing is teleported or integrated outside MuJoCo. Only the engine's
whole-body QP is no longer ticked (the robot stands still), which is what makes the roll cheap: a MuJoCo
step of the scene takes tens of microseconds, a roll of several metres a fraction of a second.

The field is the scene's ``floor`` patch: the SPL carpet, 10.4 m x 7.4 m (field plus border strip,
``/work/shared/nao_v5/parameters.json`` ``spl.field.total_size_m``), centred on the robot's start. A ball whose
centre crosses its edge has left the field and is reported so, with the point where it crossed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

if TYPE_CHECKING:
    from nao_kick_env.runner import KickSimulation

#: The ball is at rest when its speed is below this [m/s] (a rolling ball this slow stops within 0.04 mm).
REST_SPEED = 0.005
#: Longest roll simulated after the kick [s] (the fastest kick, 2 m/s, rolls to rest in about 5 s).
MAX_ROLL_TIME = 30.0
#: Statuses of a roll.
STATUSES = ("rest", "left_field", "rolling")


@dataclass(frozen=True)
class BallRest:
    """The end of the ball's roll.

    Attributes:
        status: ``"rest"`` (slower than :data:`REST_SPEED`), ``"left_field"`` (its centre crossed the field's
            edge) or ``"rolling"`` (still moving after the longest roll).
        point: Ball centre's floor point ``(2,)`` [m, kick frame] when the roll ended.
        point_world: The same ``(2,)`` [m, world].
        roll_time_s: Simulated time from the end of the kick to the end of the roll [s].

    """

    status: str
    point: np.ndarray
    point_world: np.ndarray
    roll_time_s: float


def field_half_size(model: mujoco.MjModel) -> np.ndarray:
    """Half the field's size ``(x, y)`` [m, world, centred on the origin]: the scene's ``floor`` plane."""
    floor = model.geom("floor").id
    if np.any(model.geom_pos[floor][:2] != 0.0):
        raise ValueError(f"the floor is not centred on the world origin: {model.geom_pos[floor].tolist()}")
    return model.geom_size[floor][:2].copy()


def roll_to_rest(sim: KickSimulation, rest_speed: float = REST_SPEED, max_time: float = MAX_ROLL_TIME) -> BallRest:
    """Step MuJoCo on from the end of the kick until the ball rests, leaves the field or ``max_time`` passes.

    Args:
        sim: A simulation whose kick is over (:attr:`KickSimulation.done`); its state advances.
        rest_speed: Speed below which the ball is at rest [m/s].
        max_time: Longest roll [s].

    Returns:
        Where and how the roll ended.

    Raises:
        ValueError: The kick is not over, or a bound is not positive.

    """
    if not sim.done:
        raise ValueError("roll_to_rest: the kick is not over")
    if not (rest_speed > 0.0 and max_time > 0.0):
        raise ValueError(f"roll_to_rest: rest_speed {rest_speed} and max_time {max_time} must be > 0")
    m, d = sim.model, sim.data
    half = field_half_size(m)
    t0 = float(d.time)
    steps = int(np.ceil(max_time / m.opt.timestep))
    status = "rolling"
    for _ in range(steps):
        if np.any(np.abs(sim.ball_position()[:2]) > half):
            status = "left_field"
            break
        if float(np.linalg.norm(sim.ball_velocity())) < rest_speed:
            status = "rest"
            break
        mujoco.mj_step(m, d)
    mujoco.mj_forward(m, d)  # poses of the final state (mj_step leaves those of the state before it)
    world = sim.ball_position()
    return BallRest(status, sim.to_kick(world)[:2], world[:2], float(d.time) - t0)
