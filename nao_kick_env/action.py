"""The residual action: which joints it corrects, how it is mirrored, and how it reaches the servo targets."""

from __future__ import annotations

import numpy as np

from nao_kick.robot import COUPLED_JOINTS, LEG_JOINTS
from nao_kick_env.runner import SIDES

#: Joints of the kicking leg corrected with ``kick_leg_only`` (prefixed ``L``/``R``), and the mirror sign of
#: each for the right leg: roll joints flip, so that +1 means the same motion (outward roll) for either foot.
KICK_LEG_JOINTS = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
_KICK_LEG_MIRROR = (-1.0, 1.0, 1.0, 1.0, -1.0)


def residual_joint_names(kick_foot: str | None = None) -> tuple[str, ...]:
    """The joints the action corrects: the servo-driven leg joints, or the kicking leg's.

    ``RHipYawPitch`` has no servo of its own (it is coupled to ``LHipYawPitch``), so it is not part of the
    action; its target always takes the ``LHipYawPitch`` value.

    Args:
        kick_foot: ``"left"``/``"right"``: only the kicking leg's :data:`KICK_LEG_JOINTS` (``None``: both legs).

    """
    if kick_foot is not None:
        return tuple(f"{kick_foot[0].upper()}{j}" for j in KICK_LEG_JOINTS)
    return tuple(n for side in SIDES for n in LEG_JOINTS[side] if n != COUPLED_JOINTS[1])


def mirror_signs(kick_foot: str | None, n: int) -> np.ndarray:
    """Mirror sign of each of the ``n`` residual joints: the right leg's rolls flip with ``kick_leg_only``."""
    return np.array(_KICK_LEG_MIRROR if kick_foot == "right" else (1.0,) * n)


def corrected_targets(
    baseline: np.ndarray,
    index: np.ndarray,
    correction: np.ndarray,
    coupled: tuple[int, int],
    limits: tuple[np.ndarray, np.ndarray],
) -> np.ndarray:
    """The servo targets ``(24,)`` [rad]: the baseline plus a correction of some joints, within the limits.

    Args:
        baseline: The engine's targets ``(24,)`` [rad].
        index: Joint indices of the corrected joints ``(n,)``.
        correction: Their corrections ``(n,)`` [rad].
        coupled: ``(driving, following)`` joint indices of the coupled hip yaw-pitch pair: the follower
            takes the driver's target.
        limits: ``(lower, upper)`` joint limits ``(24,)`` [rad]; a corrected target is clipped to them, never
            further in than the baseline's own target.

    """
    targets = baseline.copy()
    targets[index] += correction
    targets[coupled[1]] = targets[coupled[0]]
    lo, hi = limits
    return np.minimum(np.maximum(targets, np.minimum(lo, baseline)), np.maximum(hi, baseline))
