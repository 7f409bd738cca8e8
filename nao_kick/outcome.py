"""The outcome of a kick: how far the ball's direction and speed are from the request, and success.

Computed once, here, from the ball's velocity as it left the foot and the requested kick, for everyone who
needs it: the simulation's kick result, the environment's reward, the benchmark and the studies.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: A kick succeeds when the ball's direction is within this of the request [deg] ...
DIRECTION_TOLERANCE_DEG = 10.0
#: ... and its speed within this share of the requested speed (and the robot did not fall).
SPEED_TOLERANCE = 0.20


def direction_deg(v: np.ndarray) -> float:
    """Horizontal direction of a vector ``(2,)`` or ``(3,)`` from +x [deg], + to the left (counter-clockwise)."""
    return float(np.degrees(np.arctan2(v[1], v[0])))


def angle_difference_deg(a: float, b: float) -> float:
    """``a - b`` wrapped to [-180, 180) [deg]."""
    return (a - b + 180.0) % 360.0 - 180.0


@dataclass(frozen=True)
class KickOutcome:
    """A kick's outcome against its request (kick frame).

    Attributes:
        ball_velocity: The ball's velocity as it left the foot ``(3,)`` [m/s], or ``None`` (never kicked).
        requested_velocity: The requested ball velocity ``(3,)`` [m/s].
        requested_direction_deg: The requested horizontal direction [deg].
        fell: Whether the robot fell.

    """

    ball_velocity: np.ndarray | None
    requested_velocity: np.ndarray
    requested_direction_deg: float
    fell: bool = False

    @property
    def touched(self) -> bool:
        """Whether the ball was kicked."""
        return self.ball_velocity is not None

    @property
    def requested_speed(self) -> float:
        """Requested ball speed [m/s]."""
        return float(np.linalg.norm(self.requested_velocity))

    @property
    def ball_speed(self) -> float:
        """Horizontal ball speed [m/s] (0 if never kicked)."""
        return 0.0 if self.ball_velocity is None else float(np.linalg.norm(self.ball_velocity[:2]))

    @property
    def ball_direction_deg(self) -> float | None:
        """Horizontal ball direction [deg] (``None`` if never kicked)."""
        return None if self.ball_velocity is None else direction_deg(self.ball_velocity)

    @property
    def direction_error_deg(self) -> float | None:
        """``|ball direction - requested direction|`` [deg] in [0, 180] (``None`` if never kicked)."""
        d = self.ball_direction_deg
        return None if d is None else float(abs(angle_difference_deg(d, self.requested_direction_deg)))

    @property
    def speed_error(self) -> float | None:
        """``|ball speed - requested speed| / requested speed`` (``None`` if never kicked or nothing requested)."""
        req = self.requested_speed
        if self.ball_velocity is None or req <= 0.0:
            return None
        return abs(self.ball_speed - req) / req

    def success(self, direction_tol_deg: float = DIRECTION_TOLERANCE_DEG, speed_tol: float = SPEED_TOLERANCE) -> bool:
        """Kicked, not fallen, direction and speed within the tolerances ([deg], relative)."""
        if self.fell or self.ball_velocity is None or self.speed_error is None:
            return False
        return self.direction_error_deg <= direction_tol_deg and 100 * self.speed_error <= 100 * speed_tol


def requested_direction_deg(kick_velocity: np.ndarray) -> float:
    """The requested direction [deg] of a plan: its requested kick velocity's ``(3,)`` (``KickPlan.kick_velocity``).

    Not the plan's strike direction (``KickPlan.kick_direction``): the impact model aims the strike off the
    request so that the ball leaves along it (:func:`nao_kick.planner.impact.aim`).
    """
    return direction_deg(kick_velocity)


def capped_errors(outcome: KickOutcome) -> tuple[float, float]:
    """``(direction error [deg] capped at 90, speed error capped at 1)``; a ball never kicked counts as both caps.

    These are what a learning signal can use: bounded, and a miss is the worst case.
    """
    if outcome.ball_velocity is None:
        return 90.0, 1.0
    speed = outcome.speed_error
    return min(outcome.direction_error_deg, 90.0), (1.0 if speed is None else min(speed, 1.0))


__all__ = [
    "DIRECTION_TOLERANCE_DEG",
    "SPEED_TOLERANCE",
    "KickOutcome",
    "angle_difference_deg",
    "capped_errors",
    "direction_deg",
    "requested_direction_deg",
]
