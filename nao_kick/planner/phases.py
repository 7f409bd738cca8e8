"""From a request to the two phase specs: foot choice, strike target, strike window and pre-checks.

The kick phase runs from lift-off to the start of the strike window, the return phase from the end of
the follow-through to touch-down; between them the foot moves at the constant impact velocity.
"""

from __future__ import annotations

import dataclasses
import math
from functools import lru_cache
from types import SimpleNamespace

import numpy as np

from .config import PlannerConfig
from .errors import InvalidRequest
from .geometry import choose_foot, strike_geometry
from .impact import aim, impact_gain
from .prechecks import check_ball, check_direction, check_point, check_start
from .qp import PhaseSpec
from .types import KickRequest

DEFAULT_CONFIG = PlannerConfig()

#: Fractions of the configured strike window and follow-through that :func:`~.kick.plan_kick` tries, in
#: order: a request that is infeasible with the full window (near the reach, the support foot or the speed
#: limits) is planned with half of it, then without (the feasible set is never smaller than without a
#: window). Without a window the impact model asks for a faster foot (``gain_factor_no_window``); where
#: that foot is infeasible the kick is planned once more without the factor (the ball then leaves slower).
WINDOW_SCALES = (1.0, 0.5, 0.0)


def lateral_bound(cfg: PlannerConfig, velocity: np.ndarray) -> PlannerConfig:
    """``cfg`` with the lateral acceleration bound of a ball request at ``velocity`` (``cfg`` where not tighter).

    The bound is ``min(a_max[1], max(lateral_accel_min, lateral_accel_per_speed x |velocity_xy|))``: a slow
    kick's wind-up need not be as fast as a strong one's, and the whole-body controller falls behind a fast
    lateral wind-up (the roll motors, the support sole's CoP) by about the same foot speed at any kick speed.

    Args:
        cfg: Planner configuration.
        velocity: The requested ball velocity [m/s], (3,).

    """
    speed = float(np.hypot(velocity[0], velocity[1]))
    bound = min(cfg.a_max[1], max(cfg.lateral_accel_min, cfg.lateral_accel_per_speed * speed))
    if bound >= cfg.a_max[1]:
        return cfg
    return derived_config(cfg, a_max=(cfg.a_max[0], bound, cfg.a_max[2]))


@lru_cache(maxsize=256)
def derived_config(cfg: PlannerConfig, **changes: object) -> PlannerConfig:
    """``dataclasses.replace(cfg, **changes)``, validated once per configuration and change.

    The searches derive the same few configurations (a slow request's lateral bound, a step's swing, the kick
    after a step, the preferred joint speeds, a strike window required) at every request, candidate stance and
    strike window.
    """
    return dataclasses.replace(cfg, **changes)


def prepare(
    request: KickRequest, config: PlannerConfig | None, window_scale: float = 1.0, no_window_gain: bool = True
) -> SimpleNamespace:
    """Validate the request, choose the foot and strike geometry, and run the boundary pre-checks.

    Args:
        request: The kick request.
        config: Planner configuration (``None``: the default).
        window_scale: Fraction of the configured strike window and follow-through to plan with.
        no_window_gain: Whether a plan without a strike window takes ``gain_factor_no_window`` (the faster
            foot it needs); :func:`~.kick.plan_kick` plans without it where that foot is infeasible.

    Returns:
        The kick's set-up: configuration, feet, start / support soles, hip, impact velocity, the impact
        model's gain ``gain`` (``None`` for a foot target), kick direction,
        strike target, the kick phase's spec ``spec1``, the window steps ``(k_pre, k_post)`` and the
        follow-through's end ``post`` (where the return phase starts).

    Raises:
        InvalidRequest: A malformed request or configuration.
        InfeasibleRequest: A pre-check failed (``.limit`` names it).

    """
    cfg = DEFAULT_CONFIG if config is None else config
    if not isinstance(cfg, PlannerConfig):
        raise InvalidRequest(f"config must be a PlannerConfig, got {type(cfg).__name__}")
    if not isinstance(request, KickRequest):
        raise InvalidRequest(f"request must be a KickRequest, got {type(request).__name__}")
    left = np.array(request.left_sole if request.left_sole is not None else cfg.left_sole, dtype=float)
    right = np.array(request.right_sole if request.right_sole is not None else cfg.right_sole, dtype=float)
    left[2] = right[2] = 0.0
    foot = choose_foot(request, cfg, left, right)
    support_foot = "right" if foot == "left" else "left"
    p0 = left if foot == "left" else right
    s0 = right if foot == "left" else left
    side = 1.0 if foot == "left" else -1.0  # outward direction of the kicking foot
    if request.hip_position is not None:
        hip = np.array(request.hip_position, dtype=float)
    else:
        hip = np.array(cfg.hip_left if foot == "left" else cfg.hip_right, dtype=float)
        hip[1] -= side * cfg.hip_shift_y
    kick_vel = np.array(request.velocity, dtype=float)
    if request.ball is not None:
        cfg = lateral_bound(cfg, kick_vel)
    window = window_scale * cfg.strike_window > 0 or not no_window_gain
    gain = impact_gain(cfg, kick_vel, side, window) if request.ball is not None else None
    # the ball leaves off the foot's direction: the strike is aimed by the impact model's direction offset
    aimed = aim(cfg, kick_vel, side) if request.ball is not None else kick_vel
    vel = aimed / gain if gain is not None else kick_vel.copy()  # foot at impact
    vxy = float(np.hypot(vel[0], vel[1]))
    off = np.array([0.0, 0.0, cfg.ankle_height])

    d = None
    strike = None
    ball = None
    if request.ball is not None:
        ball = np.array(request.ball, dtype=float)
        if vxy < 1e-9:
            raise InvalidRequest("velocity must have a horizontal component to define the kick direction")
        d = np.array([vel[0] / vxy, vel[1] / vxy, 0.0])
        check_direction(cfg, kick_vel / float(np.hypot(kick_vel[0], kick_vel[1])), vel, vxy)  # the request's
        target, strike = strike_geometry(ball, d, side, cfg)
        check_ball(cfg, ball, p0, s0, side)
    else:
        target = p0 + np.array([0.0, 0.0, cfg.min_clearance]) + np.asarray(request.foot_target, dtype=float)
        if vxy > 1e-9:
            d = np.array([vel[0] / vxy, vel[1] / vxy, 0.0])

    # ---- pre-checks on the boundary states (clear messages naming the limit) ----
    r_cut = cfg.reach_max - cfg.reach_cut_margin
    check_start(cfg, p0, s0, side, hip, off)
    check_point(cfg, "impact", target, vel, s0, side, hip, off, r_cut)

    # ---- strike window / follow-through: steps at the impact velocity before / after the contact ----
    speed = float(np.linalg.norm(vel))
    k_pre, k_post = (
        int(math.ceil(w / (speed * cfg.dt) - 1e-9)) if w > 0 and speed > 1e-9 else 0
        for w in (window_scale * cfg.strike_window, window_scale * cfg.follow_through)
    )
    pre = target - vel * (k_pre * cfg.dt)
    post = target + vel * (k_post * cfg.dt)
    for what, pt, k in (("strike window start", pre, k_pre), ("follow-through end", post, k_post)):
        if k:  # the window is a straight line at constant velocity: its ends bound it
            check_point(cfg, what, pt, vel, s0, side, hip, off, r_cut, limit="strike_window")

    zero = np.zeros(3)
    spec1 = PhaseSpec(
        x0=p0,
        v0=zero,
        xf=pre,
        vf=vel,
        fixed_xy="start",
        clear_from=cfg.k_lift,
        clear_to_end=0,
        soft_end=cfg.approach_steps,
        ball=ball,
        side=side,
        support=s0,
        hip=hip,
        cuts=[],
        spread_max=cfg.max_foot_spread,
    )
    return SimpleNamespace(
        cfg=cfg,
        foot=foot,
        support_foot=support_foot,
        p0=p0,
        s0=s0,
        side=side,
        hip=hip,
        vel=vel,
        d=d,
        strike=strike,
        ball=ball,
        target=target,
        off=off,
        spec1=spec1,
        window=(k_pre, k_post),
        post=post,
        kick_vel=kick_vel,
        gain=gain,
    )


def return_spec(ctx_spec1: PhaseSpec, cfg: PlannerConfig, start: np.ndarray) -> PhaseSpec:
    """Return the spec of the return phase (impact -> touch-down) that follows kick phase ``ctx_spec1``.

    Args:
        ctx_spec1: The kick phase (it ends where the strike window starts).
        cfg: Planner configuration.
        start: Start position of the return [m], (3,): the follow-through's end (the kick phase's end
            advanced by the window at the impact velocity).

    """
    s1 = ctx_spec1
    return PhaseSpec(
        x0=np.asarray(start, dtype=float),
        v0=s1.vf,
        xf=s1.x0,
        vf=np.zeros(3),
        fixed_xy="end",
        clear_from=0,
        clear_to_end=cfg.k_lift,
        ball=None,
        side=s1.side,
        support=s1.support,
        hip=s1.hip,
        cuts=list(s1.cuts),
        families=set(s1.families) - {"ball"},
        spread_max=s1.spread_max,
    )


def phase_specs(request: KickRequest, config: PlannerConfig | None = None) -> tuple[PhaseSpec, PhaseSpec]:
    """Return the two phase specs (lift-off -> impact, impact -> touch-down) of a request.

    Use with :func:`nao_kick.planner.qp.build_problem` to inspect the QP for a given number of steps.

    Raises:
        InvalidRequest, InfeasibleRequest: as :func:`plan_kick` (pre-checks).

    """
    ctx = prepare(request, config)
    return ctx.spec1, return_spec(ctx.spec1, ctx.cfg, ctx.post)
