"""The kick's start and impact pre-checks over many candidate stances at once, for the step and walk-up searches.

The same necessary conditions as :func:`~.phases.prepare` (outlines apart, reach), vectorised over the stances
and with a little slack: a stance they rule out would be refused there, so only the planning time changes.
"""

from __future__ import annotations

import numpy as np

from .config import PlannerConfig
from .geometry import strike_geometry
from .impact import aim
from .outline import outline_gap
from .step import stance_hips
from .types import KickRequest


def may_kick(
    cfg: PlannerConfig, request: KickRequest, foot: str, starts: np.ndarray, supports: np.ndarray, shift: float
) -> np.ndarray:
    """Which stances pass the kick's start and impact pre-checks, (m,) bool.

    Args:
        cfg: Planner configuration.
        request: The ball-form request (its ball and velocity).
        foot: The kicking foot.
        starts: The kicking sole's start [m], (3,) for every stance, or one per stance, (m, 3).
        supports: The support soles [m], (m, 3).
        shift: How far towards the support foot its hips stand [m] (:func:`~.step.stance_hips`).

    """
    side = 1.0 if foot == "left" else -1.0
    kick_velocity = aim(cfg, request.velocity, side)  # the direction the strike is planned along
    speed = float(np.hypot(kick_velocity[0], kick_velocity[1]))
    if speed < 1e-9:
        return np.ones(len(supports), dtype=bool)  # prepare() refuses it with its own message
    target, _ = strike_geometry(np.asarray(request.ball, dtype=float), kick_velocity * (1, 1, 0) / speed, side, cfg)
    off = np.array([0.0, 0.0, cfg.ankle_height])
    hips = stance_hips(cfg, foot, supports, cfg.step.lower, shift)[0]
    ok = np.ones(len(supports), dtype=bool)
    for point, reach in ((starts, cfg.reach_max), (target, cfg.reach_max - cfg.reach_cut_margin)):
        point = np.atleast_2d(point)
        ok &= outline_gap(point[:, :2] - supports[:, :2], cfg, side) >= cfg.foot_margin - 1e-9
        ok &= np.linalg.norm(point + off - hips, axis=1) <= reach + 1e-9
        ok &= side * (point[:, 1] - supports[:, 1]) <= cfg.max_foot_spread  # prechecks.check_spread
    return ok
