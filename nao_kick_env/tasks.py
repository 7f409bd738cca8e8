"""The kick tasks the environment asks for: a ball position, a ball velocity and a kicking foot.

:func:`sample_request` draws one request from :class:`~nao_kick_env.config.TaskConfig`'s ranges with the
generator passed in: uniformly over the workspace, or at a natural ball position for a foot.
"""

from __future__ import annotations

import math

import numpy as np

from nao_kick.planner import KickRequest, PlannerConfig
from nao_kick_env.config import TaskConfig


def sample_request(rng: np.random.Generator, task: TaskConfig, planner: PlannerConfig) -> KickRequest:
    """Draw a kick request from the task ranges (``task.placement``: over the workspace, or natural).

    Args:
        rng: Random generator (the environment's ``np_random``).
        task: Sampling ranges.
        planner: Planner configuration (default sole positions, toe offset, ball radius).

    Returns:
        The request (ball form, kick frame).

    """
    if task.placement == "workspace":
        return _workspace_request(rng, task, planner)
    foot = _foot(rng, task)
    out = 1.0 if foot == "left" else -1.0  # sign of the outward lateral direction
    theta = float(rng.uniform(*task.direction_deg))
    inward = -out * theta / 45.0  # > 0: kick towards the other foot, 1 at 45 deg
    sole_y = (planner.left_sole if foot == "left" else planner.right_sole)[1]
    y = sole_y + out * planner.toe_y_offset
    lo, hi = task.speed
    if inward >= 0:
        y -= out * task.inward_offset * inward
    else:
        y += out * task.outward_offset * (-inward)
        hi = max(lo, min(hi, hi - (hi - task.outward_speed_at_max) * (-inward)))
    speed = float(rng.uniform(lo, hi))
    x = float(rng.uniform(*task.ball_x))
    y += float(rng.uniform(*task.ball_y_jitter))
    rad = math.radians(theta)
    return KickRequest(
        ball=(x, y, planner.ball_radius),
        velocity=(speed * math.cos(rad), speed * math.sin(rad), 0.0),
        foot=foot,
    )


def _workspace_request(rng: np.random.Generator, task: TaskConfig, planner: PlannerConfig) -> KickRequest:
    """A request drawn uniformly over the workspace: ball x, y, direction, speed, then the foot."""
    x = float(rng.uniform(*task.ball_x))
    y = float(rng.uniform(*task.ball_y))
    rad = math.radians(float(rng.uniform(*task.direction_deg)))
    speed = float(rng.uniform(*task.speed))
    foot = _foot(rng, task)
    return KickRequest(
        ball=(x, y, planner.ball_radius),
        velocity=(speed * math.cos(rad), speed * math.sin(rad), 0.0),
        foot=foot,
    )


def _foot(rng: np.random.Generator, task: TaskConfig) -> str:
    """The requested foot: ``task.foot``, or for ``"both"`` left or right with probability 1/2 (one draw)."""
    return task.foot if task.foot != "both" else ("left", "right")[int(rng.integers(2))]
