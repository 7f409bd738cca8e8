"""Pre-checks of the states a kick must pass: each raises :class:`InfeasibleRequest` naming its limit.

They run before any QP so that an impossible request fails with the limit that makes it impossible
(``reach``, ``support_foot_clearance``, ``joint_speed``, ...) rather than with a failed minimum-time search.
"""

from __future__ import annotations

import math

import numpy as np

from .config import PlannerConfig
from .errors import InfeasibleRequest
from .geometry import outline_distance
from .leg import RATE_JOINTS, joint_speeds
from .outline import ball_gap, outline_gap


def check_start(
    cfg: PlannerConfig, p0: np.ndarray, s0: np.ndarray, side: float, hip: np.ndarray, off: np.ndarray
) -> None:
    """Pre-check the kicking sole's start: support-foot clearance, reach and spread."""
    check_clearance_and_reach(cfg, "start", p0, s0, side, hip, off, cfg.reach_max)
    check_spread(cfg, "start", p0, s0, side)


def check_spread(
    cfg: PlannerConfig, what: str, pt: np.ndarray, s0: np.ndarray, side: float, limit: str | None = None
) -> None:
    """Pre-check a sole point's outward lateral distance from the support sole point (``max_foot_spread``).

    Raises :class:`InfeasibleRequest` naming ``"foot_spread"`` (or ``limit``), its message starting with ``what``.
    """
    spread = float(side * (pt[1] - s0[1]))
    if spread > cfg.max_foot_spread:
        raise InfeasibleRequest(
            limit or "foot_spread",
            f"{what}: the kicking sole at y = {pt[1]:.4f} m is {spread:.4f} m out from the support sole "
            f"(y = {s0[1]:.4f} m), beyond max_foot_spread {cfg.max_foot_spread:.3f} m",
            spread,
            cfg.max_foot_spread,
        )


def check_clearance_and_reach(
    cfg: PlannerConfig,
    what: str,
    pt: np.ndarray,
    s0: np.ndarray,
    side: float,
    hip: np.ndarray,
    off: np.ndarray,
    reach: float,
    limit: str | None = None,
) -> None:
    """Pre-check a sole point: its foot outline clear of the support foot's, within ``reach`` [m] of the hip.

    Raises :class:`InfeasibleRequest` naming ``"support_foot_clearance"`` or ``"reach"`` (or ``limit`` for both),
    its message starting with ``what``.
    """
    gap = float(outline_gap((pt[:2] - s0[:2])[None, :], cfg, side)[0])
    if gap < cfg.foot_margin - 1e-12:
        raise InfeasibleRequest(
            limit or "support_foot_clearance",
            f"{what}: the kicking foot's outline at sole ({pt[0]:.4f}, {pt[1]:.4f}) m comes within {gap:.4f} m "
            f"of the support foot's (sole at ({s0[0]:.4f}, {s0[1]:.4f}) m), less than foot_margin "
            f"{cfg.foot_margin:.3f} m",
            gap,
            cfg.foot_margin,
        )
    dist = float(np.linalg.norm(pt + off - hip))
    if dist > reach:
        raise InfeasibleRequest(
            limit or "reach",
            f"{what} hip-to-ankle distance {dist:.4f} m exceeds the leg reach {reach:.4f} m",
            dist,
            reach,
        )


def check_point(
    cfg: PlannerConfig,
    what: str,
    pt: np.ndarray,
    vel: np.ndarray,
    s0: np.ndarray,
    side: float,
    hip: np.ndarray,
    off: np.ndarray,
    r_cut: float,
    limit: str | None = None,
) -> None:
    """Pre-check a sole point the foot passes at velocity ``vel`` (the impact, the strike window's ends).

    Height within [min_clearance, max_height], the support-foot clearance, the reach (cut radius), the
    foot's spread (:func:`check_spread`) and the leg motors' rates at that posture (:func:`check_joint_speed`).
    Each raises :class:`InfeasibleRequest` naming its limit, or ``limit`` for all of them (the strike window
    reports ``"strike_window"``: a smaller one may fit).
    """

    def fail(name: str, msg: str, value: float, bound: float) -> InfeasibleRequest:
        return InfeasibleRequest(limit or name, f"{what} {msg}", value, bound)

    z = float(pt[2])
    if z < cfg.min_clearance - 1e-12:
        raise fail(
            "min_clearance",
            f"sole height {z:.4f} m is below the floor clearance {cfg.min_clearance:.4f} m",
            z,
            cfg.min_clearance,
        )
    if z > cfg.max_height:
        raise fail(
            "max_height", f"sole height {z:.4f} m exceeds max foot height {cfg.max_height:.3f} m", z, cfg.max_height
        )
    check_clearance_and_reach(cfg, what, pt, s0, side, hip, off, r_cut, limit)
    check_spread(cfg, what, pt, s0, side, limit)
    check_joint_speed(cfg, what, pt, vel, hip, limit)


def check_joint_speed(
    cfg: PlannerConfig, what: str, pt: np.ndarray, vel: np.ndarray, hip: np.ndarray, limit: str | None = None
) -> None:
    """Pre-check the leg motors' rates when the sole passes ``pt`` [m], (3,), at ``vel`` [m/s], (3,).

    Raises :class:`InfeasibleRequest` ``"joint_speed"`` (or ``limit``) naming the fastest motor relative to
    its planned bound ``joint_speed_fraction x no-load speed``.
    """
    rates = np.abs(joint_speeds(pt[None, :], vel[None, :], hip, cfg)[0])
    ratio = rates / np.asarray(cfg.joint_speed_limit)
    j = int(np.argmax(ratio))
    if ratio[j] > 1.0:
        raise InfeasibleRequest(
            limit or "joint_speed",
            f"{what}: the foot velocity {np.round(vel, 3).tolist()} m/s asks {RATE_JOINTS[j]} for "
            f"{rates[j]:.2f} rad/s, beyond {cfg.joint_speed_fraction:.2f} x its motor's no-load speed "
            f"({cfg.joint_speed_limit[j]:.2f} rad/s)",
            float(rates[j]),
            float(cfg.joint_speed_limit[j]),
        )


def check_direction(cfg: PlannerConfig, d: np.ndarray, vel: np.ndarray, vxy: float) -> None:
    """Pre-check a ball kick's direction: within ``max_kick_angle_deg`` of +x and not too steep.

    Args:
        cfg: Planner configuration.
        d: Unit horizontal kick direction, (3,).
        vel: Foot velocity at impact [m/s], (3,).
        vxy: Its horizontal speed [m/s].

    """
    ang = math.degrees(math.atan2(d[1], d[0]))
    if abs(ang) > cfg.max_kick_angle_deg:
        raise InfeasibleRequest(
            "max_kick_angle_deg",
            f"kick direction {ang:.1f} deg is outside +-{cfg.max_kick_angle_deg:.1f} deg of +x",
            abs(ang),
            cfg.max_kick_angle_deg,
        )
    if abs(vel[2]) > cfg.max_vz_fraction * vxy:
        raise InfeasibleRequest(
            "max_vz_fraction",
            f"|v_z| = {abs(vel[2]):.3f} m/s exceeds max_vz_fraction={cfg.max_vz_fraction} x "
            f"|v_xy| = {cfg.max_vz_fraction * vxy:.3f} m/s",
            abs(vel[2]),
            cfg.max_vz_fraction * vxy,
        )


def check_ball(cfg: PlannerConfig, ball: np.ndarray, p0: np.ndarray, s0: np.ndarray, side: float) -> None:
    """Pre-check a ball's place: on neither foot's outline (where it is low enough to touch a foot).

    The ball may lie anywhere else: the kick phase's ``"ball"`` rows keep the foot's outline out of it until
    the impact, so the foot goes around it where it must.

    Args:
        cfg: Planner configuration.
        ball: Ball centre [m], (3,).
        p0: Kicking sole start [m], (3,).
        s0: Support sole [m], (3,).
        side: ``+1`` for the left kicking foot, ``-1`` for the right.

    """
    if ball[2] - cfg.ball_radius >= cfg.ankle_height:
        return
    gap_sup = outline_distance(ball[:2] - s0[:2], cfg, -side) - cfg.ball_radius
    if gap_sup < 0:
        raise InfeasibleRequest(
            "ball_on_support_foot",
            f"the ball overlaps the support foot's outline by {-gap_sup:.3f} m",
            -gap_sup,
            0.0,
        )
    gap = float(ball_gap((ball[:2] - p0[:2])[None, :], cfg, side)[0])
    if gap < 0:
        raise InfeasibleRequest(
            "ball_on_kicking_foot",
            f"the ball overlaps the kicking foot's outline at its start by {-gap:.3f} m",
            -gap,
            0.0,
        )
