"""The kick's plan: minimum-time search of both phases and the assembled timeline.

The timeline is: CoM shift onto the support foot, lift-off, swing to the strike window, impact,
follow-through, return, touch-down and the CoM shift back. The foot's accelerations of the two phases come
from :func:`~.search.search_min_steps`, the strike window has zero acceleration, and the CoM shifts are
minimum-jerk profiles at constant height.
"""

from __future__ import annotations

import dataclasses
import time
from functools import lru_cache
from types import SimpleNamespace

import numpy as np

from .config import PlannerConfig
from .errors import InfeasibleRequest
from .geometry import choose_foot, strike_surface
from .integrator import integrate
from .leg import joint_speeds
from .outline import outline_gap
from .phases import DEFAULT_CONFIG, WINDOW_SCALES, prepare, return_spec
from .search import search_min_steps
from .types import KickPlan, KickRequest
from .verify import verify


@lru_cache(maxsize=64)
def _min_jerk(n: int, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    T = n * dt
    tau = np.arange(n + 1)[:, None] / n
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
    return s, ds, dds


def quintic(p0: np.ndarray, p1: np.ndarray, n: int, dt: float) -> tuple[np.ndarray, ...]:
    """Minimum-jerk profile from ``p0`` to ``p1`` over ``n`` steps, sampled at ``n + 1`` points."""
    s, ds, dds = _min_jerk(n, dt)
    d = (p1 - p0)[None, :]
    return p0[None, :] + s * d, ds * d, dds * d


def search_phases(ctx: SimpleNamespace, counter: list) -> tuple:
    """Minimum-time search of the kick phase (lift-off -> window start) and the return (window end -> rest).

    Raises:
        InfeasibleRequest: ``min_time_search``, when either phase has no solution.

    """
    cfg, dt = ctx.cfg, ctx.cfg.dt
    r1 = search_min_steps(ctx.spec1, cfg, counter)
    if r1 is None:
        raise InfeasibleRequest(
            "min_time_search",
            f"no trajectory from lift-off to impact within max_steps={cfg.max_steps} "
            f"({cfg.max_steps * dt:.2f} s) satisfies the limits (a_max={cfg.a_max} m/s^2, joint speeds "
            f"{cfg.joint_speed_fraction} x no-load, reach {cfg.reach_max} m, height, clearance)",
        )
    r2 = search_min_steps(return_spec(ctx.spec1, cfg, ctx.post), cfg, counter)
    if r2 is None:
        raise InfeasibleRequest(
            "min_time_search",
            f"no return trajectory from impact to touch-down within max_steps={cfg.max_steps} satisfies "
            f"the limits (a_max={cfg.a_max} m/s^2, joint speeds {cfg.joint_speed_fraction} x no-load, "
            f"reach {cfg.reach_max} m)",
        )
    return r1, r2


def plan_kick(request: KickRequest, config: PlannerConfig | None = None) -> KickPlan:
    """Plan the whole kick (see :func:`plan_one_foot`); ``foot="auto"`` with a ball plans both feet.

    With ``foot="auto"`` and a ball, each foot is planned; the feasible one kicks, and of two feasible ones
    the one whose plan asks the lower peak share of its motors' no-load speed (the more margin left to the
    servos, so the closer the kick follows the plan), the shorter kick on a tie. ``plan.foot_choice`` says
    which and why.

    Raises:
        InvalidRequest, InfeasibleRequest, ConstraintViolation: as :func:`plan_one_foot`; with ``"auto"``
            the refusal of the foot whose toe is laterally closer to the ball, its message naming both.

    """
    if request.foot != "auto":
        return plan_one_foot(request, config)
    if request.ball is None:
        plan = plan_one_foot(request, config)
        object.__setattr__(plan, "foot_choice", f"{plan.kick_foot}: the side the foot target (or velocity) points to")
        return plan
    t_start = time.perf_counter()
    cfg = DEFAULT_CONFIG if config is None else config
    if not isinstance(cfg, PlannerConfig):
        return plan_one_foot(request, config)  # which refuses it with the type it got
    left = request.left_sole if request.left_sole is not None else cfg.left_sole
    right = request.right_sole if request.right_sole is not None else cfg.right_sole
    first = choose_foot(request, cfg, np.asarray(left, dtype=float), np.asarray(right, dtype=float))
    second = "right" if first == "left" else "left"
    plans: dict[str, KickPlan] = {}
    refused: dict[str, InfeasibleRequest] = {}
    for foot in (first, second):
        try:
            plans[foot] = plan_one_foot(dataclasses.replace(request, foot=foot), config)
        except InfeasibleRequest as exc:
            refused[foot] = exc
    if not plans:
        exc = refused[first]
        raise InfeasibleRequest(
            exc.limit, f"{first} foot: {exc}; {second} foot: {refused[second]}", exc.value, exc.bound
        ) from exc
    if len(plans) == 1:
        (foot, plan), (bad, exc) = next(iter(plans.items())), next(iter(refused.items()))
        why = f"{foot}: the {bad} foot is refused ({exc.limit}: {exc})"
    else:
        foot = min(plans, key=lambda f: (round(plans[f].max_joint_speed_ratio, 3), plans[f].duration_s))
        other = second if foot == first else first
        why = (
            f"{foot}: both feet can; it asks {plans[foot].max_joint_speed_ratio:.0%} of its motors' no-load "
            f"speed, the {other} foot {plans[other].max_joint_speed_ratio:.0%}"
        )
    plan = plans[foot]
    object.__setattr__(plan, "foot_choice", why)
    object.__setattr__(plan, "solve_time_ms", (time.perf_counter() - t_start) * 1e3)
    return plan


def plan_one_foot(request: KickRequest, config: PlannerConfig | None = None) -> KickPlan:
    """Plan the whole kick: CoM shift, lift-off, wind-up/swing, impact, return, touch-down, shift back.

    Args:
        request: The kick request (ball or foot_target form).
        config: Planner configuration (default :class:`PlannerConfig()`).

    Returns:
        A :class:`KickPlan` that has passed :func:`verify`.

    Raises:
        InvalidRequest: malformed request/config (also a ``ValueError``).
        InfeasibleRequest: a limit makes the request impossible; ``.limit`` names it.
        ConstraintViolation: the final trajectory failed verification (never returned).

    """
    t_start = time.perf_counter()
    counter = [0]
    cfg = DEFAULT_CONFIG if config is None else config
    windowed = isinstance(cfg, PlannerConfig) and max(cfg.strike_window, cfg.follow_through) > 0
    tries = [(scale, True) for scale in (WINDOW_SCALES if windowed else (0.0,))]
    if isinstance(cfg, PlannerConfig) and cfg.gain_factor_no_window < 1.0:
        tries.append((0.0, False))  # without a window, a foot too fast for the limits: the ball leaves slower
    if isinstance(cfg, PlannerConfig) and cfg.strike_window_required:
        tries = [t for t in tries if t[0] > 0.0]  # the half window's refusal is the request's
    for i, (scale, faster) in enumerate(tries):
        try:
            ctx = prepare(request, config, scale, faster)
            r1, r2 = search_phases(ctx, counter)
            break
        except InfeasibleRequest as exc:
            last = i == len(tries) - 1
            if last or (scale > 0.0 and exc.limit not in ("strike_window", "min_time_search")):
                raise  # not the window's doing, or nothing left to try
    cfg, foot, support_foot, p0, s0, hip = ctx.cfg, ctx.foot, ctx.support_foot, ctx.p0, ctx.s0, ctx.hip
    vel, d, strike, ball, target, off = ctx.vel, ctx.d, ctx.strike, ctx.ball, ctx.target, ctx.off
    dt = cfg.dt
    zero = np.zeros(3)
    n1, acc1 = r1
    n2, acc2 = r2
    kp, kq = ctx.window

    # ---- assemble the whole timeline (the strike window has zero acceleration) ----
    ns = max(1, int(round(cfg.shift_time / dt)))
    nb = max(1, int(round(cfg.shift_back_time / dt)))
    i_lift = ns + int(round(cfg.dwell_time / dt))  # the CoM holds over the support foot until lift-off
    i_imp = i_lift + n1 + kp
    i_td = i_imp + kq + n2
    n_tot = i_td + nb + 1
    acc = np.zeros((n_tot, 3))
    acc[i_lift : i_lift + n1] = acc1
    acc[i_imp + kq : i_td] = acc2
    pos, velo = integrate(p0, zero, acc[:-1], dt)
    t = np.arange(n_tot) * dt

    com0 = (
        np.array(request.com_start, dtype=float)
        if request.com_start is not None
        else np.array([0.0, 0.0, cfg.com_height])
    )
    offs = cfg.com_offset_left if support_foot == "left" else cfg.com_offset_right
    com_t = np.array([s0[0] + offs[0], s0[1] + offs[1], com0[2]])
    com_p = np.empty((n_tot, 3))
    com_v = np.zeros((n_tot, 3))
    com_a = np.zeros((n_tot, 3))
    cp, cv, ca = quintic(com0, com_t, ns, dt)
    com_p[: ns + 1], com_v[: ns + 1], com_a[: ns + 1] = cp, cv, ca
    com_p[ns : i_td + 1] = com_t
    com_v[ns : i_td + 1] = 0.0
    com_a[ns : i_td + 1] = 0.0
    cp, cv, ca = quintic(com_t, com0, nb, dt)
    com_p[i_td:], com_v[i_td:], com_a[i_td:] = cp, cv, ca

    k = np.arange(n_tot)
    phase = np.full(n_tot, "swing", dtype="<U10")
    phase[k < i_lift] = "shift"
    phase[(k >= i_lift) & (k < i_lift + cfg.k_lift)] = "lift"
    phase[(k > i_imp) & (k < i_td - cfg.k_lift)] = "return"
    phase[(k >= i_td - cfg.k_lift) & (k <= i_td)] = "land"
    phase[k > i_td] = "shift_back"
    phase[i_imp] = "impact"
    support = np.full(n_tot, "double", dtype="<U6")
    support[(k >= i_lift) & (k < i_td)] = support_foot

    lifted = slice(i_lift + cfg.k_lift, i_td - cfg.k_lift + 1)
    rel = pos + off - hip
    reach = np.sqrt(np.einsum("ij,ij->i", rel, rel))
    sepd = np.abs(pos[:, 1] - s0[1])
    for arr in (t, pos, velo, acc, com_p, com_v, com_a, phase, support):
        arr.setflags(write=False)
    plan = KickPlan(
        t=t,
        position=pos,
        velocity=velo,
        acceleration=acc,
        com_position=com_p,
        com_velocity=com_v,
        com_acceleration=com_a,
        phase=phase,
        support=support,
        kick_foot=foot,
        support_foot=support_foot,
        lift_index=i_lift,
        impact_index=i_imp,
        touchdown_index=i_td,
        impact_time_s=(n1 + kp) * dt,
        return_time_s=(kq + n2) * dt,
        window_steps=(kp, kq),
        duration_s=float(t[-1]),
        solve_time_ms=0.0,
        impact_position=pos[i_imp].copy(),
        impact_velocity=velo[i_imp].copy(),
        target_position=target,
        target_velocity=vel,
        kick_velocity=ctx.kick_vel,
        impact_gain=ctx.gain,
        strike_point=strike,
        kick_direction=d,
        surface=strike_surface(d, 1.0 if foot == "left" else -1.0) if ball is not None else None,
        ball=ball,
        start_position=p0,
        support_position=s0,
        hip_position=hip,
        min_floor_clearance_m=float(np.min(pos[lifted, 2])),
        min_foot_separation_m=float(np.min(sepd)),
        min_foot_gap_m=float(np.min(outline_gap(pos[:, :2] - s0[None, :2], cfg, 1.0 if foot == "left" else -1.0))),
        max_reach_m=float(np.max(reach)),
        max_acceleration_mps2=float(np.max(np.abs(acc))),
        max_speed_mps=float(np.max(np.linalg.norm(velo, axis=1))),
        max_joint_speed_ratio=float(
            np.max(np.abs(joint_speeds(pos, velo, hip, cfg)) / np.asarray(cfg.joint_speed_max))
        ),
        solver=cfg.solver,
        qp_solves=counter[0],
        config=cfg,
    )
    verify(plan)
    object.__setattr__(plan, "solve_time_ms", (time.perf_counter() - t_start) * 1e3)
    return plan
