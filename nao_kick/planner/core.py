"""Minimum-time kick-foot trajectory planner (thesis section 3.2, redone as a checked fast QP).

Collision model of the support foot (replaces the thesis's 105 mm lateral rule): both feet are
flat with equal yaw, so their outlines (rectangle + toe half-disc, y in [-0.038, +0.048] for the
left foot in its own frame, mirrored for the right) cannot overlap whenever the lateral gap between
the inner edges is at least ``foot_margin``.  For a right kicking foot this is the linear constraint
``y_kick <= y_support - (0.038 + 0.038 + foot_margin)`` at every sample (mirrored for the left foot),
i.e. a centre-to-centre separation >= 0.086 m by default.  It is conservative (it ignores that the
feet may be separated in x or z).
"""

from __future__ import annotations

import math
import time
from functools import lru_cache
from types import SimpleNamespace

import numpy as np

from .config import PlannerConfig
from .errors import ConstraintViolation, InfeasibleRequest, InvalidRequest
from .qp import PhaseSpec, integrate, search_min_steps
from .types import KickPlan, KickRequest

_DEFAULT_CONFIG = PlannerConfig()


@lru_cache(maxsize=64)
def _min_jerk(n: int, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    T = n * dt
    tau = np.arange(n + 1)[:, None] / n
    s = 10 * tau**3 - 15 * tau**4 + 6 * tau**5
    ds = (30 * tau**2 - 60 * tau**3 + 30 * tau**4) / T
    dds = (60 * tau - 180 * tau**2 + 120 * tau**3) / T**2
    return s, ds, dds


def _quintic(p0: np.ndarray, p1: np.ndarray, n: int, dt: float) -> tuple[np.ndarray, ...]:
    """Minimum-jerk profile from ``p0`` to ``p1`` over ``n`` steps, sampled at ``n + 1`` points."""
    s, ds, dds = _min_jerk(n, dt)
    d = (p1 - p0)[None, :]
    return p0[None, :] + s * d, ds * d, dds * d


def _choose_foot(req: KickRequest, cfg: PlannerConfig, left: np.ndarray, right: np.ndarray) -> str:
    if req.foot != "auto":
        return req.foot
    if req.ball is not None:
        dl = abs(req.ball[1] - (left[1] + cfg.toe_y_offset))
        dr = abs(req.ball[1] - (right[1] - cfg.toe_y_offset))
        return "left" if dl < dr else "right"
    for v in (req.foot_target[1], req.velocity[1]):
        if v > 0:
            return "left"
        if v < 0:
            return "right"
    return "right"


def _outline_distance(q: np.ndarray, cfg: PlannerConfig, side: float) -> float:
    """Horizontal distance from ``q`` (foot frame, (2,)) to the foot outline (0 inside).

    Outline: rectangle ``x in [foot_x_back, foot_x_toe]`` x ``y in [-inner, +outer]`` (mirrored for
    the right foot, ``side = -1``) united with the toe disc of radius ``toe_radius``.
    """
    y_in, y_out = -cfg.foot_inner_half_width, cfg.toe_y_offset + cfg.toe_radius
    lo_y, hi_y = (y_in, y_out) if side > 0 else (-y_out, -y_in)
    dx = max(cfg.foot_x_back - q[0], 0.0, q[0] - cfg.foot_x_toe)
    dy = max(lo_y - q[1], 0.0, q[1] - hi_y)
    d_rect = math.hypot(dx, dy)
    d_disc = max(0.0, math.hypot(q[0] - cfg.foot_x_toe, q[1] - side * cfg.toe_y_offset) - cfg.toe_radius)
    return min(d_rect, d_disc)


def _vz_bound(cfg: PlannerConfig, z: float) -> float:
    return min(cfg.v_max[2], cfg.v_z0 + cfg.v_z_slope * z)


#: Fractions of the configured strike window and follow-through that :func:`plan_kick` tries, in order: a
#: request that is infeasible with the full window (near the reach, the support foot or the speed limits)
#: is planned with half of it, then without (the feasible set is never smaller than without a window).
WINDOW_SCALES = (1.0, 0.5, 0.0)


def _prepare(request: KickRequest, config: PlannerConfig | None, window_scale: float = 1.0) -> SimpleNamespace:
    """Validate the request, choose the foot and strike geometry, and run the boundary pre-checks."""
    cfg = _DEFAULT_CONFIG if config is None else config
    if not isinstance(cfg, PlannerConfig):
        raise InvalidRequest(f"config must be a PlannerConfig, got {type(cfg).__name__}")
    if not isinstance(request, KickRequest):
        raise InvalidRequest(f"request must be a KickRequest, got {type(request).__name__}")
    left = np.array(request.left_sole if request.left_sole is not None else cfg.left_sole, dtype=float)
    right = np.array(request.right_sole if request.right_sole is not None else cfg.right_sole, dtype=float)
    left[2] = right[2] = 0.0
    foot = _choose_foot(request, cfg, left, right)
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
    vel = kick_vel / cfg.ball_speed_gain if request.ball is not None else kick_vel.copy()  # foot at impact
    vxy = float(np.hypot(vel[0], vel[1]))
    toe_off = np.array([cfg.foot_x_toe, side * cfg.toe_y_offset, 0.0])
    off = np.array([0.0, 0.0, cfg.ankle_height])

    d = None
    strike = None
    ball = None
    if request.ball is not None:
        ball = np.array(request.ball, dtype=float)
        if vxy < 1e-9:
            raise InvalidRequest("velocity must have a horizontal component to define the kick direction")
        d = np.array([vel[0] / vxy, vel[1] / vxy, 0.0])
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
        toe_imp = ball - (cfg.ball_radius + cfg.toe_radius) * d
        target = np.array([toe_imp[0] - toe_off[0], toe_imp[1] - toe_off[1], ball[2] - cfg.strike_height])
        strike = np.array([ball[0] - cfg.ball_radius * d[0], ball[1] - cfg.ball_radius * d[1], ball[2]])
        if ball[2] - cfg.ball_radius < cfg.ankle_height:
            gap_sup = _outline_distance(ball[:2] - s0[:2], cfg, -side) - cfg.ball_radius
            if gap_sup < 0:
                raise InfeasibleRequest(
                    "ball_on_support_foot",
                    f"the ball overlaps the support foot's outline by {-gap_sup:.3f} m",
                    -gap_sup,
                    0.0,
                )
        gap = float(d @ (target - p0))
        if gap < 0:
            raise InfeasibleRequest(
                "ball_behind_foot",
                f"the ball is behind (or overlapping) the toe along the kick direction: the toe would "
                f"have to move {gap:.3f} m backwards to reach the strike position",
                gap,
                0.0,
            )
    else:
        target = p0 + np.array([0.0, 0.0, cfg.min_clearance]) + np.asarray(request.foot_target, dtype=float)
        if vxy > 1e-9:
            d = np.array([vel[0] / vxy, vel[1] / vxy, 0.0])

    # ---- pre-checks on the boundary states (clear messages naming the limit) ----
    names = ("x", "y")
    for ax in (0, 1):
        if abs(vel[ax]) > cfg.v_max[ax]:
            raise InfeasibleRequest(
                f"v_max_{names[ax]}",
                f"|v_{names[ax]}| = {abs(vel[ax]):.3f} m/s exceeds the foot velocity limit "
                f"v_max_{names[ax]} = {cfg.v_max[ax]:.3f} m/s",
                abs(vel[ax]),
                cfg.v_max[ax],
            )
    sep_bound = s0[1] + side * cfg.foot_separation
    r_cut = cfg.reach_max - cfg.reach_cut_margin
    _check_start(cfg, p0, s0, side, sep_bound, hip, off)
    _check_point(cfg, "impact", target, vel, s0, side, sep_bound, hip, off, r_cut)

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
            _check_point(cfg, what, pt, vel, s0, side, sep_bound, hip, off, r_cut, limit="strike_window")

    zero = np.zeros(3)
    spec1 = PhaseSpec(
        x0=p0,
        v0=zero,
        xf=pre,
        vf=vel,
        fixed_xy="start",
        clear_from=cfg.k_lift,
        clear_to_end=0,
        halfplane=d if ball is not None else None,
        sep_sign=side,
        sep_bound=sep_bound,
        hip=hip,
        cuts=[],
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
        sep_bound=sep_bound,
        off=off,
        spec1=spec1,
        window=(k_pre, k_post),
        post=post,
        kick_vel=kick_vel,
    )


def _check_start(
    cfg: PlannerConfig, p0: np.ndarray, s0: np.ndarray, side: float, sep_bound: float, hip: np.ndarray, off: np.ndarray
) -> None:
    """Pre-check the kicking sole's start: support-foot clearance and reach."""
    if side * (p0[1] - sep_bound) < -1e-12:
        raise InfeasibleRequest(
            "support_foot_clearance",
            f"start sole y = {p0[1]:.4f} m is within {cfg.foot_separation:.3f} m (centre-to-centre) of the "
            f"support foot at y = {s0[1]:.4f} m",
            abs(float(p0[1] - s0[1])),
            cfg.foot_separation,
        )
    dist = float(np.linalg.norm(p0 + off - hip))
    if dist > cfg.reach_max:
        raise InfeasibleRequest(
            "reach",
            f"start hip-to-ankle distance {dist:.4f} m exceeds the leg reach {cfg.reach_max:.4f} m",
            dist,
            cfg.reach_max,
        )


def _check_point(
    cfg: PlannerConfig,
    what: str,
    pt: np.ndarray,
    vel: np.ndarray,
    s0: np.ndarray,
    side: float,
    sep_bound: float,
    hip: np.ndarray,
    off: np.ndarray,
    r_cut: float,
    limit: str | None = None,
) -> None:
    """Pre-check a sole point the foot passes at velocity ``vel`` (the impact, the strike window's ends).

    Height within [min_clearance, max_height], the vertical speed bound at that height, the support-foot
    clearance and the reach (cut radius). Each raises :class:`InfeasibleRequest` naming its limit, or
    ``limit`` for all of them (the strike window reports ``"strike_window"``: a smaller one may fit).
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
    vzb = _vz_bound(cfg, z)
    if abs(vel[2]) > vzb:
        raise fail(
            "v_max_z",
            f"|v_z| = {abs(vel[2]):.3f} m/s exceeds the vertical velocity limit {vzb:.3f} m/s at height {z:.3f} m",
            abs(vel[2]),
            vzb,
        )
    if side * (pt[1] - sep_bound) < -1e-12:
        raise fail(
            "support_foot_clearance",
            f"sole y = {pt[1]:.4f} m is within {cfg.foot_separation:.3f} m "
            f"(centre-to-centre) of the support foot at y = {s0[1]:.4f} m",
            abs(float(pt[1] - s0[1])),
            cfg.foot_separation,
        )
    dist = float(np.linalg.norm(pt + off - hip))
    if dist > r_cut:
        raise fail("reach", f"hip-to-ankle distance {dist:.4f} m exceeds the leg reach {r_cut:.4f} m", dist, r_cut)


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
        halfplane=None,
        sep_sign=s1.sep_sign,
        sep_bound=s1.sep_bound,
        hip=s1.hip,
        cuts=list(s1.cuts),
        families=set(s1.families) - {"half"},
    )


def phase_specs(request: KickRequest, config: PlannerConfig | None = None) -> tuple[PhaseSpec, PhaseSpec]:
    """Return the two phase specs (lift-off -> impact, impact -> touch-down) of a request.

    Use with :func:`nao_kick.planner.qp.build_problem` to inspect the QP for a given number of steps.

    Raises:
        InvalidRequest, InfeasibleRequest: as :func:`plan_kick` (pre-checks).

    """
    ctx = _prepare(request, config)
    return ctx.spec1, return_spec(ctx.spec1, ctx.cfg, ctx.post)


def _search_phases(ctx: SimpleNamespace, counter: list) -> tuple:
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
            f"({cfg.max_steps * dt:.2f} s) satisfies the limits (a_max={cfg.a_max} m/s^2, "
            f"v_max={cfg.v_max} m/s, reach {cfg.reach_max} m, height, clearance)",
        )
    r2 = search_min_steps(return_spec(ctx.spec1, cfg, ctx.post), cfg, counter)
    if r2 is None:
        raise InfeasibleRequest(
            "min_time_search",
            f"no return trajectory from impact to touch-down within max_steps={cfg.max_steps} satisfies "
            f"the limits (a_max={cfg.a_max} m/s^2, v_max={cfg.v_max} m/s, reach {cfg.reach_max} m)",
        )
    return r1, r2


def plan_kick(request: KickRequest, config: PlannerConfig | None = None) -> KickPlan:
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
    cfg = _DEFAULT_CONFIG if config is None else config
    windowed = isinstance(cfg, PlannerConfig) and max(cfg.strike_window, cfg.follow_through) > 0
    for scale in WINDOW_SCALES if windowed else (0.0,):
        try:
            ctx = _prepare(request, config, scale)
            r1, r2 = _search_phases(ctx, counter)
            break
        except InfeasibleRequest as exc:
            if exc.limit not in ("strike_window", "min_time_search") or scale == 0.0:
                raise  # not the window's doing, or no window left to shrink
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
    i_lift = ns
    i_imp = ns + n1 + kp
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
    cp, cv, ca = _quintic(com0, com_t, ns, dt)
    com_p[: ns + 1], com_v[: ns + 1], com_a[: ns + 1] = cp, cv, ca
    com_p[ns : i_td + 1] = com_t
    com_v[ns : i_td + 1] = 0.0
    com_a[ns : i_td + 1] = 0.0
    cp, cv, ca = _quintic(com_t, com0, nb, dt)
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
        strike_point=strike,
        kick_direction=d,
        ball=ball,
        start_position=p0,
        support_position=s0,
        hip_position=hip,
        min_floor_clearance_m=float(np.min(pos[lifted, 2])),
        min_foot_separation_m=float(np.min(sepd)),
        min_foot_gap_m=float(np.min(sepd) - 2 * cfg.foot_inner_half_width),
        max_reach_m=float(np.max(reach)),
        max_acceleration_mps2=float(np.max(np.abs(acc))),
        max_speed_mps=float(np.max(np.linalg.norm(velo, axis=1))),
        solver=cfg.solver,
        qp_solves=counter[0],
        config=cfg,
    )
    verify(plan)
    object.__setattr__(plan, "solve_time_ms", (time.perf_counter() - t_start) * 1e3)
    return plan


def check(plan: KickPlan) -> list[str]:
    """Return the list of violated constraints of ``plan`` (empty when all hold).

    Every check is done on the final sampled arrays with tolerance ``config.verify_tol``.
    """
    cfg: PlannerConfig = plan.config
    tol = cfg.verify_tol
    dt = cfg.dt
    out: list[str] = []
    pos, vel, acc = plan.position, plan.velocity, plan.acceleration
    n = pos.shape[0]
    for name, arr in (("position", pos), ("velocity", vel), ("acceleration", acc), ("com_position", plan.com_position)):
        if arr.shape != (n, 3) or not np.all(np.isfinite(arr)):
            out.append(f"{name} has shape {arr.shape} or non-finite values")
    if out:
        return out
    if plan.t.shape != (n,) or np.abs(np.diff(plan.t) - dt).max() > 1e-9:
        out.append("t is not sampled at dt")
    # integrator equations
    ex = pos[1:] - (pos[:-1] + vel[:-1] * dt + 0.5 * acc[:-1] * dt * dt)
    ev = vel[1:] - (vel[:-1] + acc[:-1] * dt)
    if np.abs(ex).max() > 1e-9 or np.abs(ev).max() > 1e-9:
        out.append(f"integrator residual {max(np.max(np.abs(ex)), np.abs(ev).max()):.2e}")
    p0 = plan.start_position
    i_l, i_i, i_t = plan.lift_index, plan.impact_index, plan.touchdown_index
    if np.abs(pos[: i_l + 1] - p0).max() > tol or np.abs(vel[: i_l + 1]).max() > tol:
        out.append("foot not at rest at its start before lift-off")
    if np.abs(pos[i_t:] - p0).max() > tol or np.abs(vel[i_t:]).max() > tol:
        out.append("foot not back at rest at its start after touch-down")
    z = pos[:, 2]
    if z.min() < -tol:
        out.append(f"sole below the floor: min z = {z.min():.6f} m")
    if z.max() > cfg.max_height + tol:
        out.append(f"sole above max_height {cfg.max_height}: max z = {z.max():.6f} m")
    kl = cfg.k_lift
    lifted = z[i_l + kl : i_t - kl + 1]
    if lifted.size and lifted.min() < cfg.min_clearance - tol:
        out.append(f"sole below min_clearance {cfg.min_clearance} while lifted: {lifted.min():.6f} m")
    if (np.abs(acc[i_l : i_l + kl, :2]) > tol).any() or (np.abs(acc[i_t - kl : i_t, :2]) > tol).any():
        out.append("horizontal acceleration in the vertical-only lift/touch-down window")
    amax = np.asarray(cfg.a_max)
    if (np.abs(acc) > amax + 1e-6).any():
        out.append(f"acceleration beyond a_max {cfg.a_max}: {np.max(np.abs(acc), axis=0).tolist()}")
    vmax = np.asarray(cfg.v_max)
    if (np.abs(vel) > vmax + tol).any():
        out.append(f"velocity beyond v_max {cfg.v_max}: {np.max(np.abs(vel), axis=0).tolist()}")
    vzb = np.minimum(cfg.v_max[2], cfg.v_z0 + cfg.v_z_slope * z)
    if (np.abs(vel[:, 2]) > vzb + tol).any():
        out.append("vertical velocity beyond the height-dependent bound v_z0 + v_z_slope * z")
    side = 1.0 if plan.kick_foot == "left" else -1.0
    gap = side * (pos[:, 1] - plan.support_position[1]) - cfg.foot_separation
    if gap.min() < -tol:
        out.append(f"support-foot clearance violated by {-gap.min():.6f} m")
    rel = pos + np.array([0.0, 0.0, cfg.ankle_height]) - plan.hip_position
    reach = np.linalg.norm(rel, axis=1)
    if reach.max() > cfg.reach_max + tol:
        out.append(f"hip-to-ankle distance {reach.max():.6f} m beyond reach_max {cfg.reach_max}")
    if plan.ball is not None and plan.kick_direction is not None:
        d = plan.kick_direction
        hp = pos[:i_i] @ d - plan.target_position @ d
        if hp.max() > tol:
            out.append(f"foot passes the ball contact plane before impact by {hp.max():.6f} m")
    if np.abs(pos[i_i] - plan.target_position).max() > 1e-6:
        out.append(f"impact position {pos[i_i].tolist()} != target {plan.target_position.tolist()}")
    if np.abs(vel[i_i] - plan.target_velocity).max() > 1e-6:
        out.append(f"impact velocity {vel[i_i].tolist()} != target {plan.target_velocity.tolist()}")
    kp, kq = plan.window_steps
    if min(kp, kq) < 0 or i_i - kp < i_l or i_i + kq > i_t:
        out.append(f"strike window of {kp} + {kq} steps does not fit between lift-off and touch-down")
    elif np.abs(vel[i_i - kp : i_i + kq + 1] - plan.target_velocity).max() > 1e-6:
        out.append(f"velocity not constant over the strike window ({kp} steps before, {kq} after the impact)")
    if np.ptp(plan.com_position[:, 2]) > 1e-12:
        out.append("CoM height not constant")
    return out


def verify(plan: KickPlan) -> None:
    """Verify every constraint on the final sampled trajectory.

    Raises:
        ConstraintViolation: listing every violated check.

    """
    bad = check(plan)
    if bad:
        raise ConstraintViolation(bad)
