"""The kicked ball's roll on the turf: where a launch velocity brings it to rest, and the launch for a rest point.

A kicked ball leaves the foot without spin, so it first slides: the turf's sliding friction ``mu`` decelerates
it at ``mu g`` and spins it up until it rolls without slipping. For a sphere with moment of inertia
``I = k m r^2`` (``k = 2/5`` solid, ``2/3`` hollow) the angular momentum about the contact point is conserved
while it slides, so it starts rolling at ``v1 = v0 / (1 + k)`` (5/7 of the launch speed for the solid SPL ball).
Then the rolling friction ``mu_r`` [m] (a torque ``mu_r m g``) decelerates it at ``a = g mu_r / (r (1 + k))``
(0.350 m/s^2 on the scene's turf) to rest. The distance to rest is therefore quadratic in the launch speed::

    d = (v0^2 - v1^2) / (2 mu g) + v1^2 / (2 a) = K v0^2.

Every coefficient is the scene file's (``nao_kick/assets/scene.xml``, read by :mod:`nao_kick.constants`), so the
model and MuJoCo's ball share one source; ``tests/test_kick_to_point.py`` launches the ball in MuJoCo and checks
the rest point against this model, ``tests/test_model.py`` the rolling deceleration.

All positions and velocities are in the kick frame (x forward, y left, z up; m, m/s); only the horizontal
components matter.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from nao_kick.constants import BALL_FRICTION, BALL_INERTIA, BALL_MASS, BALL_RADIUS, GRAVITY
from nao_kick.planner.errors import InvalidRequest

#: A rest target closer to the ball than this is "at the ball" [m].
MIN_DISTANCE = 1e-3


def _positive(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise InvalidRequest(f"{name} must be finite and > 0, got {value!r}")
    return value


@dataclass(frozen=True)
class RollingModel:
    """The ball's deceleration on the turf: sliding until it rolls, then rolling to rest.

    Attributes:
        rolling_deceleration: Deceleration while rolling without slipping [m/s^2].
        sliding_deceleration: Deceleration while sliding [m/s^2] (``mu g``).
        rolling_speed_ratio: Speed when the ball starts rolling per launch speed [-] (``1 / (1 + k)``; 1: no
            sliding phase, the constant-deceleration model ``v^2 = 2 a d``).

    Raises:
        InvalidRequest: A deceleration not finite and positive, or a ratio outside (0, 1].

    """

    rolling_deceleration: float
    sliding_deceleration: float
    rolling_speed_ratio: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "rolling_deceleration", _positive("rolling_deceleration", self.rolling_deceleration))
        object.__setattr__(self, "sliding_deceleration", _positive("sliding_deceleration", self.sliding_deceleration))
        ratio = float(self.rolling_speed_ratio)
        if not 0.0 < ratio <= 1.0:
            raise InvalidRequest(f"rolling_speed_ratio must lie in (0, 1], got {self.rolling_speed_ratio!r}")
        object.__setattr__(self, "rolling_speed_ratio", ratio)

    @classmethod
    def from_scene(cls) -> RollingModel:
        """The model of the scene's ball on the scene's turf (mass, inertia, radius, friction, gravity)."""
        k = BALL_INERTIA / (BALL_MASS * BALL_RADIUS**2)
        mu, _, mu_roll = BALL_FRICTION
        return cls(
            rolling_deceleration=GRAVITY * mu_roll / (BALL_RADIUS * (1.0 + k)),
            sliding_deceleration=mu * GRAVITY,
            rolling_speed_ratio=1.0 / (1.0 + k),
        )

    @property
    def distance_per_speed_squared(self) -> float:
        """``K`` [s^2/m]: the distance to rest of a launch at speed ``v0`` is ``K v0^2``."""
        c2 = self.rolling_speed_ratio**2
        return (1.0 - c2) / (2.0 * self.sliding_deceleration) + c2 / (2.0 * self.rolling_deceleration)

    def rest_distance(self, speed: float) -> float:
        """Distance [m] a ball launched at ``speed`` [m/s] (horizontal, no spin) rolls to rest."""
        speed = float(speed)
        if not math.isfinite(speed) or speed < 0.0:
            raise InvalidRequest(f"speed must be finite and >= 0, got {speed!r}")
        return self.distance_per_speed_squared * speed**2

    def launch_speed(self, distance: float) -> float:
        """Launch speed [m/s] that brings the ball to rest ``distance`` [m] away."""
        distance = float(distance)
        if not math.isfinite(distance) or distance < 0.0:
            raise InvalidRequest(f"distance must be finite and >= 0, got {distance!r}")
        return math.sqrt(distance / self.distance_per_speed_squared)


#: The scene's ball on the scene's turf.
TURF = RollingModel.from_scene()


def _point(name: str, value: Any, sizes: tuple[int, ...]) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidRequest(f"{name} must be numeric, got {value!r}") from exc
    if arr.ndim != 1 or arr.shape[0] not in sizes:
        raise InvalidRequest(f"{name} must have shape {' or '.join(f'({n},)' for n in sizes)}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InvalidRequest(f"{name} must be finite (no NaN/inf), got {arr.tolist()}")
    return arr


def launch_velocity(ball: Any, target: Any, model: RollingModel = TURF) -> np.ndarray:
    """The ball velocity at launch that brings the ball to rest at ``target``.

    Args:
        ball: Ball centre ``(3,)`` or its floor point ``(2,)`` [m, kick frame].
        target: Rest point ``(2,)`` [m, kick frame].
        model: The rolling model.

    Returns:
        Launch velocity ``(3,)`` [m/s, kick frame]: horizontal, from the ball towards the target.

    Raises:
        InvalidRequest: Non-numeric, non-finite or wrongly shaped input; a target at the ball (closer than
            :data:`MIN_DISTANCE`) or behind it (a kick cannot send the ball backwards, towards -x).

    """
    b = _point("ball", ball, (2, 3))[:2]
    t = _point("target", target, (2,))
    delta = t - b
    distance = float(np.hypot(*delta))
    if distance < MIN_DISTANCE:
        raise InvalidRequest(f"target {t.tolist()} is at the ball {b.tolist()} (closer than {MIN_DISTANCE} m)")
    if delta[0] < 0.0:
        raise InvalidRequest(f"target {t.tolist()} is behind the ball {b.tolist()} (x < ball x)")
    speed = model.launch_speed(distance)
    return np.array([*(speed * delta / distance), 0.0])


def rest_point(ball: Any, velocity: Any, model: RollingModel = TURF) -> np.ndarray:
    """Where a ball launched at ``velocity`` comes to rest (its horizontal part; no spin at launch).

    Args:
        ball: Ball centre ``(3,)`` or its floor point ``(2,)`` [m, kick frame] at launch.
        velocity: Launch velocity ``(3,)`` or ``(2,)`` [m/s, kick frame].
        model: The rolling model.

    Returns:
        Rest point ``(2,)`` [m, kick frame].

    Raises:
        InvalidRequest: Non-numeric, non-finite or wrongly shaped input.

    """
    b = _point("ball", ball, (2, 3))[:2]
    v = _point("velocity", velocity, (2, 3))[:2]
    speed = float(np.hypot(*v))
    if speed == 0.0:
        return b.copy()
    return b + model.rest_distance(speed) * v / speed
