"""The kick cases the tests and the studies kick: the thesis's six cases and the ball kicks beyond them.

``THESIS_CASES``: ``(foot, foot_target, velocity)``, a foot target [m] in the kick frame and the foot's
velocity at it [m/s]. ``BALL_CASES``: ``(foot, ball, velocity)``, a ball position [m] and the requested ball
velocity [m/s]: 1 m/s forward kicks and +-45 deg kicks from natural ball positions.
"""

from __future__ import annotations

S = 0.5**0.5

THESIS_CASES = [
    ("right", (0.08, -0.06, 0.04), (0.3, 0.0, 0.0)),
    ("right", (0.0, -0.06, 0.04), (0.3, 0.0, 0.0)),
    ("right", (0.0, -0.06, 0.04), (0.0, 0.3, 0.0)),
    ("right", (0.03, 0.0, 0.0), (0.2, 0.0, 0.0)),
    ("left", (0.0, 0.03, 0.0), (0.0, 0.2, 0.0)),
    ("left", (0.02, 0.02, 0.0), (0.1, 0.1, 0.0)),
]

BALL_CASES = [
    ("right", (0.20, -0.055, 0.05), (1.0, 0.0, 0.0)),
    ("left", (0.20, 0.055, 0.05), (1.0, 0.0, 0.0)),
    ("right", (0.20, -0.02, 0.05), (S, S, 0.0)),  # +45 deg, inward, 1 m/s
    ("left", (0.20, 0.02, 0.05), (S, -S, 0.0)),  # -45 deg, inward, 1 m/s
    ("right", (0.20, -0.12, 0.05), (0.5 * S, -0.5 * S, 0.0)),  # -45 deg, outward, 0.5 m/s
    ("left", (0.20, 0.12, 0.05), (0.5 * S, 0.5 * S, 0.0)),  # +45 deg, outward, 0.5 m/s
]
