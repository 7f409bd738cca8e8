"""The kick frame: where a kick request's coordinates live.

Its origin is on the floor midway between the two sole points at the start of the kick, x points forward
along the left sole's heading, y to the left and z up. Requests, plans and reported ball velocities are in
this frame; the controller works in the world frame of whatever measures the robot (MuJoCo, odometry).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class KickFrame:
    """A planar frame on the floor: origin and heading.

    Attributes:
        origin: Frame origin ``(3,)`` [m, world], on the floor (z = 0).
        rotation: Rotation ``(3, 3)`` from kick-frame to world coordinates (a rotation about z).

    """

    origin: np.ndarray
    rotation: np.ndarray

    @classmethod
    def from_soles(cls, left: np.ndarray, right: np.ndarray, left_rotation: np.ndarray) -> KickFrame:
        """The kick frame of two sole points and the left sole's orientation.

        Args:
            left: Left sole point ``(3,)`` [m, world].
            right: Right sole point ``(3,)`` [m, world].
            left_rotation: Left sole orientation ``(3, 3)`` (world from sole); only its heading is used.

        """
        origin = 0.5 * (np.asarray(left, float) + np.asarray(right, float))
        origin[2] = 0.0
        yaw = np.arctan2(*(np.asarray(left_rotation).reshape(3, 3)[[1, 0], 0]))
        c, s = np.cos(yaw), np.sin(yaw)
        return cls(origin, np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))

    def to_world(self, p_kick: np.ndarray) -> np.ndarray:
        """Kick-frame points ``(..., 3)`` [m] to world coordinates."""
        return np.asarray(p_kick) @ self.rotation.T + self.origin

    def to_kick(self, p_world: np.ndarray) -> np.ndarray:
        """World points ``(..., 3)`` [m] to kick-frame coordinates."""
        return (np.asarray(p_world) - self.origin) @ self.rotation

    def vector_to_world(self, v_kick: np.ndarray) -> np.ndarray:
        """A kick-frame vector ``(3,)`` (velocity, acceleration) in world coordinates."""
        return self.rotation @ v_kick

    def vector_to_kick(self, v_world: np.ndarray) -> np.ndarray:
        """A world vector ``(3,)`` in kick-frame coordinates."""
        return self.rotation.T @ v_world
