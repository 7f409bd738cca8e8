"""The impact model: the ball's exit speed per planned foot speed, by strike direction and requested speed.

A ball request gives the ball's velocity as it leaves the foot; the foot is planned to strike at
``velocity / gain``. Measured in MuJoCo over the workspace (``python -m studies.impact_tables``), the ball
leaves about 1.27 times faster than the foot meets it, the same ratio for every direction and speed within
the scatter: that is the ball's contact (its restitution and the foot's mass against the ball's). What
changes with the direction is the foot's speed at the contact against the plan: a kick across the body
(towards the kicking foot's inner side, negative outward angles) swings the leg through the hip roll and
the pelvis, which lag the plan more than the forward swing does, so the foot arrives up to about 12 %
slower than planned, and more so in slow kicks across the body (their swing is short and still speeding
up where the plan already holds the impact velocity). The gain is therefore ``ball_speed_gain`` (a straight
kick's at the fastest speed knot) times a factor interpolated bilinearly in a small table over

* the outward angle of the kick, ``side * angle`` [deg] (the kick direction from the foot's forward axis
  towards its outer side; it also decides the strike surface, :func:`~.geometry.strike_surface`):
  ``PlannerConfig.gain_angle_knots_deg``;
* the requested horizontal ball speed [m/s] (the foot's speed follows from it):
  ``PlannerConfig.gain_speed_knots_mps``;

``PlannerConfig.gain_factors[i][j]`` at angle knot ``i`` and speed knot ``j``, held constant beyond the
end knots. A kick planned without a strike window and follow-through (:data:`~.phases.WINDOW_SCALES`:
where the full and the half window are infeasible) needs a faster foot (``gain_factor_no_window``): the
foot still speeds up at the planned contact and, lagging its plan, meets the ball at a speed the plan had
before it; and it brakes from the contact on, so the ball leaves only about 1.18 times the foot's speed.

The ball's direction follows the foot's less than exactly: a kick across the body leaves up to about 3 deg
more outward than the foot was aimed, an outward side kick about 2 deg less (measured over the workspace,
``python -m studies.impact_tables``). :func:`aim` therefore plans the strike along the requested direction
turned by ``PlannerConfig.direction_offsets_deg`` (interpolated over ``direction_angle_knots_deg``, the
requested outward angle) the other way.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from .errors import InvalidRequest

if TYPE_CHECKING:  # config imports this module
    from .config import PlannerConfig


def interpolate(knots: Sequence[float], values: Sequence[float], x: float) -> float:
    """Linear interpolation of a table at ``x``, constant beyond the end knots.

    Args:
        knots: Strictly increasing abscissae (at least one).
        values: The table's value at each knot.
        x: Where to evaluate.

    """
    return float(np.interp(x, knots, values))


def outward_angle_deg(velocity: Sequence[float], side: float) -> float:
    """The kick direction's angle [deg] from the foot's forward axis towards its outer side.

    Args:
        velocity: The requested ball velocity ``(3,)`` [m/s] (only its horizontal part counts).
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    return math.degrees(math.atan2(side * velocity[1], velocity[0]))


def impact_gain(cfg: PlannerConfig, velocity: Sequence[float], side: float, window: bool = True) -> float:
    """Ball exit speed per planned foot speed at impact [-] for a requested ball ``velocity`` (3,) [m/s].

    Args:
        cfg: The :class:`~.config.PlannerConfig`.
        velocity: Requested ball velocity ``(3,)`` [m/s].
        side: ``+1`` for the left kicking foot, ``-1`` for the right.
        window: Whether the plan has a strike window (else ``gain_factor_no_window`` applies).

    Returns:
        ``ball_speed_gain x`` the table's factor at the outward angle and the horizontal speed (``x
        gain_factor_no_window`` without a strike window).

    """
    angle = outward_angle_deg(velocity, side)
    speed = math.hypot(velocity[0], velocity[1])
    by_angle = [interpolate(cfg.gain_speed_knots_mps, row, speed) for row in cfg.gain_factors]
    factor = interpolate(cfg.gain_angle_knots_deg, by_angle, angle)
    return cfg.ball_speed_gain * factor * (1.0 if window else cfg.gain_factor_no_window)


def direction_offset_deg(cfg: PlannerConfig, velocity: Sequence[float], side: float) -> float:
    """How much more outward than aimed the ball leaves [deg] for a requested ball ``velocity`` (3,) [m/s].

    ``PlannerConfig.direction_offsets_deg`` interpolated at the requested outward angle
    (:func:`outward_angle_deg`), constant beyond the end knots.
    """
    angle = outward_angle_deg(velocity, side)
    return interpolate(cfg.direction_angle_knots_deg, cfg.direction_offsets_deg, angle)


def aim(cfg: PlannerConfig, velocity: Sequence[float], side: float) -> np.ndarray:
    """The ball velocity ``(3,)`` [m/s] to plan the strike for, so that the ball leaves along ``velocity``.

    The requested velocity turned about z by the direction offset (:func:`direction_offset_deg`) towards the
    kicking foot's inner side: the same speed and vertical part.

    Args:
        cfg: The :class:`~.config.PlannerConfig`.
        velocity: Requested ball velocity ``(3,)`` [m/s].
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    v = np.asarray(velocity, dtype=float)
    t = -side * math.radians(direction_offset_deg(cfg, v, side))
    c, s = math.cos(t), math.sin(t)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


def check_knots(owner: str, name: str, knots: Sequence[float], lo: float, hi: float) -> None:
    """Validate a table's knots: at least one, strictly increasing, within ``[lo, hi]``.

    Raises:
        InvalidRequest: Empty, not strictly increasing or out of range.

    """
    if len(knots) < 1:
        raise InvalidRequest(f"{owner}.{name}: needs at least one knot")
    if any(b <= a for a, b in zip(knots[:-1], knots[1:], strict=True)):
        raise InvalidRequest(f"{owner}.{name}: {tuple(knots)} must be strictly increasing")
    if knots[0] < lo or knots[-1] > hi:
        raise InvalidRequest(f"{owner}.{name}: {tuple(knots)} must lie within [{lo}, {hi}]")
