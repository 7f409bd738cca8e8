"""Kinematics of the kicking leg with the foot held flat: joint rates of a foot velocity.

The planner keeps the kicking foot flat with zero yaw (HipYawPitch is shared with the support leg and
stays put). Then three joints place the ankle: HipRoll rolls the leg's plane about x by ``phi``, and in
that plane the thigh (length ``L1``) swings forward by ``alpha`` from the downward vertical and the tibia
(``L2``) by ``beta``; the knee flexion is ``alpha - beta``. Two more joints keep the sole flat: AnklePitch
turns at the tibia's rate ``beta'`` and AnkleRoll at ``-phi'``. With ``rel`` the ankle relative to the hip
joint centre,

``rel = R_x(phi) [L1 sin(alpha) + L2 sin(beta), 0, -(L1 cos(alpha) + L2 cos(beta))]``,

and the Jacobian ``d rel / d(phi, alpha, beta)`` has the columns ``e_x x rel``, ``R_x(phi) L1 (cos alpha,
0, sin alpha)`` and ``R_x(phi) L2 (cos beta, 0, sin beta)``. :func:`rate_map` returns, per sample, the
linear map from the ankle's velocity [m/s] to the rates of the motors that a foot velocity asks for
(:data:`RATE_JOINTS`); the planner bounds each by the motor's no-load speed times a fraction (a motor at
its no-load speed has no torque left). The knee points forward (the NAO's knee flexes only one way).
"""

from __future__ import annotations

import numpy as np

from .config import PlannerConfig

#: The motors whose rates :func:`rate_map` returns, in row order: HipRoll (with AnkleRoll at the same
#: rate), HipPitch, KneePitch, AnklePitch.
RATE_JOINTS = ("HipRoll", "HipPitch", "KneePitch", "AnklePitch")


def leg_angles(rel: np.ndarray, thigh: float, tibia: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse kinematics of the flat-foot leg: ``(phi, alpha, beta)`` [rad] of ankle positions ``rel``.

    Args:
        rel: Ankle relative to the hip joint centre [m], (m, 3).
        thigh: Hip-to-knee length ``L1`` [m].
        tibia: Knee-to-ankle length ``L2`` [m].

    Returns:
        Leg roll, thigh angle and tibia angle [rad], each (m,). A point beyond the stretched leg is
        given the stretched leg's angles (the reach limit keeps the planner's points inside).

    """
    rel = np.atleast_2d(rel)
    phi = np.arctan2(rel[:, 1], -rel[:, 2])
    sz = np.hypot(rel[:, 1], rel[:, 2])  # downward extent in the rolled leg plane
    r = np.hypot(rel[:, 0], sz)
    line = np.arctan2(rel[:, 0], sz)  # forward angle of the hip-ankle line
    cos_g = np.clip((thigh**2 + r**2 - tibia**2) / (2.0 * thigh * r), -1.0, 1.0)
    cos_k = np.clip((r**2 - thigh**2 - tibia**2) / (2.0 * thigh * tibia), -1.0, 1.0)
    alpha = line + np.arccos(cos_g)
    beta = alpha - np.arccos(cos_k)
    return phi, alpha, beta


def ankle_position(phi: np.ndarray, alpha: np.ndarray, beta: np.ndarray, thigh: float, tibia: float) -> np.ndarray:
    """Forward kinematics: the ankle relative to the hip [m], (m, 3), of leg angles [rad], each (m,)."""
    sx = thigh * np.sin(alpha) + tibia * np.sin(beta)
    sz = -(thigh * np.cos(alpha) + tibia * np.cos(beta))
    return np.stack([sx, -np.sin(phi) * sz, np.cos(phi) * sz], axis=1)


def _rolled(u: np.ndarray, w: np.ndarray, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """The vectors ``(u, 0, w)`` rolled about x by angles of cosine ``c`` and sine ``s``, (m, 3)."""
    return np.stack([u, -s * w, c * w], axis=1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise cross products of (m, 3) arrays (the products and differences of :func:`numpy.cross`)."""
    out = np.empty_like(a)
    out[:, 0] = a[:, 1] * b[:, 2] - a[:, 2] * b[:, 1]
    out[:, 1] = a[:, 2] * b[:, 0] - a[:, 0] * b[:, 2]
    out[:, 2] = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
    return out


def rate_map(rel: np.ndarray, thigh: float, tibia: float) -> np.ndarray:
    """Per sample, the map from the ankle's velocity to the motor rates of :data:`RATE_JOINTS`.

    Args:
        rel: Ankle relative to the hip joint centre [m], (m, 3).
        thigh: Hip-to-knee length [m].
        tibia: Knee-to-ankle length [m].

    Returns:
        ``B`` (m, 4, 3): ``B[k] @ v`` are the rates [rad/s] of HipRoll, HipPitch, KneePitch and AnklePitch
        (signed; AnkleRoll turns at minus the HipRoll rate) for the ankle velocity ``v`` [m/s] at sample
        ``k`` (the sole moves with the ankle, the foot being flat).

    """
    rel = np.atleast_2d(np.asarray(rel, dtype=float))
    phi, alpha, beta = leg_angles(rel, thigh, tibia)
    c, s = np.cos(phi), np.sin(phi)
    c0 = np.stack([np.zeros(rel.shape[0]), -rel[:, 2], rel[:, 1]], axis=1)  # e_x x rel
    c1 = _rolled(thigh * np.cos(alpha), thigh * np.sin(alpha), c, s)
    c2 = _rolled(tibia * np.cos(beta), tibia * np.sin(beta), c, s)
    # the inverse of each 3 x 3 Jacobian from its columns: row i = (c_j x c_k) / det (cyclic i, j, k)
    inv = np.stack([_cross(c1, c2), _cross(c2, c0), _cross(c0, c1)], axis=1)
    inv /= np.einsum("ij,ij->i", c0, inv[:, 0])[:, None, None]  # rows: phi', alpha', beta'
    out = np.empty((rel.shape[0], 4, 3))
    out[:, 0] = inv[:, 0]  # HipRoll = phi'
    out[:, 1] = -inv[:, 1]  # HipPitch = -alpha' (negative pitch swings the thigh forward)
    out[:, 2] = inv[:, 1] - inv[:, 2]  # KneePitch = alpha' - beta' (flexion)
    out[:, 3] = inv[:, 2]  # AnklePitch = beta' (keeps the sole flat)
    return out


def leg_rate_maps(pos: np.ndarray, hip: np.ndarray, cfg: PlannerConfig) -> np.ndarray:
    """The leg's rate maps ``(m, 4, 3)`` at sole positions ``pos`` [m], (m, 3), for hip ``hip`` [m], (3,).

    Each motor's row is :func:`rate_map`'s times its ``PlannerConfig.joint_rate_share``: the rate the motor
    turns at in the whole-body kick, where the pelvis and torso take part of the leg-alone model's motion.
    A sample beyond ``reach_max`` (an intermediate solution before its reach cuts) is taken at the reach
    along the same ray, where the Jacobian is regular.
    """
    rel = pos + np.array([0.0, 0.0, cfg.ankle_height]) - hip
    dist = np.sqrt(np.einsum("ij,ij->i", rel, rel))
    rel = rel * np.minimum(1.0, cfg.reach_max / np.maximum(dist, 1e-12))[:, None]
    return rate_map(rel, cfg.thigh_length, cfg.tibia_length) * np.asarray(cfg.joint_rate_share)[:, None]


def joint_speeds(pos: np.ndarray, vel: np.ndarray, hip: np.ndarray, cfg: PlannerConfig) -> np.ndarray:
    """Motor rates [rad/s], (m, 4), of the foot's samples ``pos, vel`` ((m, 3) each), see :func:`leg_rate_maps`."""
    return np.einsum("kij,kj->ki", leg_rate_maps(pos, hip, cfg), vel)


def knee_position(rel: np.ndarray, thigh: float, tibia: float) -> np.ndarray:
    """The knee relative to the hip [m], (m, 3), of ankle positions ``rel`` (m, 3) relative to the hip."""
    phi, alpha, _ = leg_angles(rel, thigh, tibia)
    down = -thigh * np.cos(alpha)
    return np.stack([thigh * np.sin(alpha), -np.sin(phi) * down, np.cos(phi) * down], axis=1)


def segment_distance(p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray) -> np.ndarray:
    """Distance [m], (m,), between segments ``p1-q1`` and ``p2-q2`` (each (m, 3)); closest points clamped."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    den = a * e - b * b
    s = np.where(den > 1e-15, np.clip((b * f - c * e) / np.where(den > 1e-15, den, 1.0), 0.0, 1.0), 0.0)
    t = (b * s + f) / e
    # t outside [0, 1]: clamp it and recompute s for that end
    t_c = np.clip(t, 0.0, 1.0)
    s = np.where(t != t_c, np.clip((b * t_c - c) / a, 0.0, 1.0), s)
    return np.linalg.norm(p1 + d1 * s[:, None] - (p2 + d2 * t_c[:, None]), axis=1)


def shin_gap(
    kick_ankle: np.ndarray, kick_hip: np.ndarray, support_ankle: np.ndarray, support_hip: np.ndarray, cfg: PlannerConfig
) -> np.ndarray:
    """Distance [m], (m,), between the two shins' collision capsules (robot file) at each sample.

    Args:
        kick_ankle: The kicking ankle [m], (m, 3).
        kick_hip: The kicking hip joint centre [m], (3,).
        support_ankle: The support ankle [m], (3,).
        support_hip: The support hip joint centre [m], (3,).
        cfg: Planner configuration (leg lengths).

    """
    from nao_kick.constants import SHIN_BOTTOM, SHIN_RADIUS, SHIN_TOP

    ends = []
    for ankle, hip in ((kick_ankle, kick_hip), (np.broadcast_to(support_ankle, kick_ankle.shape), support_hip)):
        knee = hip + knee_position(ankle - hip, cfg.thigh_length, cfg.tibia_length)
        u = (ankle - knee) / cfg.tibia_length
        ends.append((knee + SHIN_TOP * u, knee + SHIN_BOTTOM * u))
    return segment_distance(*ends[0], *ends[1]) - 2.0 * SHIN_RADIUS
