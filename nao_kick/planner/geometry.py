"""Geometry of the kick foot: which foot kicks, where its sole must be to strike, and the foot outline.

The support foot's clearance is that of the two feet's outlines (:mod:`.outline`).
"""

from __future__ import annotations

import math

import numpy as np

from .config import PlannerConfig
from .types import KickRequest


def choose_foot(req: KickRequest, cfg: PlannerConfig, left: np.ndarray, right: np.ndarray) -> str:
    """The kicking foot, ``"left"`` or ``"right"``.

    ``foot="auto"`` picks, for a ball, the foot whose toe is laterally closer to it; for a foot target, the
    side the target (or else the velocity) points to, and the right foot when both are zero.

    Args:
        req: The request.
        cfg: Planner configuration.
        left: Left sole start [m], (3,).
        right: Right sole start [m], (3,).

    """
    if req.foot != "auto":
        return req.foot
    if req.ball is not None:
        dl = abs(req.ball[1] - (left[1] + cfg.toe_y_offset))
        dr = abs(req.ball[1] - (right[1] - cfg.toe_y_offset))
        return "left" if dl < dr else "right"
    for v in (req.foot_target[1], req.velocity[1]):
        if v > 0:
            return "left"
        if v < 0:
            return "right"
    return "right"


#: Strike surfaces of the foot's outline, by the contact normal's angle from the foot's forward axis
#: towards its outer side: the toe's front (within +-45 deg), its outer side and the outer edge (beyond
#: +45 deg), its inner side and the inner edge (beyond -45 deg).
SURFACES = ("toe", "outer edge", "inner edge")
SURFACE_SPLIT_DEG = 45.0


def strike_surface(d: np.ndarray, side: float) -> str:
    """The strike surface that meets the ball for a kick along ``d`` (3,) with the foot on ``side`` (+1 left).

    With the foot flat and without yaw, the contact normal is the kick direction, so ``d`` alone decides
    the surface: the toe disc's arc for directions within +-90 deg, the straight edges at +-90 deg.
    """
    outward = math.degrees(math.atan2(side * d[1], d[0]))
    if outward > SURFACE_SPLIT_DEG:
        return "outer edge"
    if outward < -SURFACE_SPLIT_DEG:
        return "inner edge"
    return "toe"


def strike_geometry(ball: np.ndarray, d: np.ndarray, side: float, cfg: PlannerConfig) -> tuple[np.ndarray, np.ndarray]:
    """Sole position at impact and the contact point on the ball, for a kick along ``d``.

    The toe cylinder touches the ball on the line through the ball centre along the kick direction, at
    ``strike_height`` above the sole.

    Args:
        ball: Ball centre [m], (3,).
        d: Unit horizontal kick direction, (3,).
        side: ``+1`` for the left kicking foot, ``-1`` for the right (the toe's outward offset).
        cfg: Planner configuration.

    Returns:
        ``(target, strike)``: the sole point at impact [m], (3,), and the ball's contact point [m], (3,).

    """
    toe_off = np.array([cfg.foot_x_toe, side * cfg.toe_y_offset, 0.0])
    toe_imp = ball - (cfg.ball_radius + cfg.toe_radius) * d
    target = np.array([toe_imp[0] - toe_off[0], toe_imp[1] - toe_off[1], ball[2] - cfg.strike_height])
    strike = np.array([ball[0] - cfg.ball_radius * d[0], ball[1] - cfg.ball_radius * d[1], ball[2]])
    return target, strike


def outline_distance(q: np.ndarray, cfg: PlannerConfig, side: float) -> float:
    """Horizontal distance [m] from ``q`` (foot frame, (2,)) to the foot outline (0 inside).

    Outline: rectangle ``x in [foot_x_back, foot_x_toe]`` x ``y in [-inner, +outer]`` (mirrored for
    the right foot, ``side = -1``) united with the toe disc of radius ``toe_radius``.
    """
    y_in, y_out = -cfg.foot_inner_half_width, cfg.toe_y_offset + cfg.toe_radius
    lo_y, hi_y = (y_in, y_out) if side > 0 else (-y_out, -y_in)
    dx = max(cfg.foot_x_back - q[0], 0.0, q[0] - cfg.foot_x_toe)
    dy = max(lo_y - q[1], 0.0, q[1] - hi_y)
    d_rect = math.hypot(dx, dy)
    d_disc = max(0.0, math.hypot(q[0] - cfg.foot_x_toe, q[1] - side * cfg.toe_y_offset) - cfg.toe_radius)
    return min(d_rect, d_disc)
