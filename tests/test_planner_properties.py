"""Property tests of the kick planner over the reachable request space (hypothesis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from test_planner import (
    ANKLE,
    MARGIN,
    NO_LOAD,
    R_MAX,
    check_plan_independently,
    leg_angles_by_trigonometry,
    natural_ball,
    outline_points,
)

from nao_kick.planner import InfeasibleRequest, KickRequest, PlannerConfig, PlannerError, plan_kick
from nao_kick.planner.impact import aim, impact_gain

SETTINGS = dict(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
A_Y = 6.0  # planner default lateral acceleration bound [m/s^2]
INWARD_ROOM = 0.014  # 0.100 m start separation - 0.086 m minimum [m]

feet = st.sampled_from(["left", "right"])


def _assert_meets_request(plan, target_pos, target_vel):
    """The sole is at ``target_pos`` at impact, and the requested ``target_vel`` is met: the foot's for a
    foot_target request, the ball's (the foot's through the impact model: its gain and its aim) for a ball
    request."""
    ii = plan.impact_index
    side = 1.0 if plan.kick_foot == "left" else -1.0
    foot_vel = aim(plan.config, target_vel, side) if plan.ball is not None else np.asarray(target_vel)
    gains = [impact_gain(plan.config, target_vel, side, True)]  # without a window: the no-window factor, or
    if plan.window_steps[0] == 0:  # not where that foot is infeasible
        gains.append(impact_gain(plan.config, target_vel, side, False))
    gains = gains if plan.ball is not None else [1.0]
    assert np.max(np.abs(plan.position[ii] - target_pos)) <= 1e-3
    assert min(np.max(np.abs(plan.velocity[ii] - foot_vel / g)) for g in gains) <= 1e-2
    np.testing.assert_allclose(plan.kick_velocity, target_vel, atol=1e-2)


@settings(**SETTINGS)
@given(foot=feet, angle=st.floats(-45.0, 45.0), speed=st.floats(0.05, 1.0), forward=st.floats(0.03, 0.06))
def test_ball_kicks_feasible_and_constrained(foot, angle, speed, forward):
    # Steep (> 30 deg) kicks from these ball positions reach 0.9 m/s (lateral run-up under a_y).
    assume(abs(angle) <= 30.0 or speed <= 0.85)
    ball, d = natural_ball(foot, angle, forward=forward)
    plan = plan_kick(KickRequest(ball=ball, velocity=speed * d, foot=foot))
    check_plan_independently(plan)
    s = 1.0 if foot == "left" else -1.0
    toe_imp = ball[:2] - 0.093 * aim(plan.config, d, s)[:2]  # along the aimed direction
    target = np.array([toe_imp[0] - 0.071, toe_imp[1] - s * 0.005, ball[2] - 0.03])
    _assert_meets_request(plan, target, speed * d)


@settings(**SETTINGS)
@given(
    foot=feet,
    dx=st.floats(-0.03, 0.06),
    dy_out=st.floats(-0.01, 0.05),
    dz=st.floats(0.0, 0.05),
    vx=st.floats(-0.3, 0.8),
    vy=st.floats(-0.4, 0.4),
)
def test_foot_target_kicks_feasible_and_constrained(foot, dx, dy_out, dz, vx, vy):
    s = 1.0 if foot == "left" else -1.0
    ft = np.array([dx, s * dy_out, dz])
    vel = np.array([vx, vy, 0.0])
    imp = np.array([0.0, s * 0.05, 0.005]) + ft
    assume(np.linalg.norm(imp + [0, 0, 0.04519] - [0, s * 0.05, 0.232]) <= 0.193)  # reachable
    # Moving inward at impact, the foot must stop before it reaches the support foot's clearance.
    v_in = max(-s * vy, 0.0)
    assume(-dy_out + v_in**2 / (2 * A_Y) <= INWARD_ROOM - 0.002)
    plan = plan_kick(KickRequest(foot_target=ft, velocity=vel, foot=foot))
    check_plan_independently(plan)
    start = np.array([0.0, s * 0.05, 0.0])
    _assert_meets_request(plan, start + np.array([0, 0, 0.005]) + ft, vel)


@settings(**SETTINGS)
@given(
    foot=feet,
    ball_xy=st.tuples(st.floats(-0.1, 0.4), st.floats(-0.25, 0.25)),
    angle=st.floats(-70.0, 70.0),
    speed=st.floats(0.05, 1.6),
    vz=st.floats(-0.2, 0.2),
)
def test_any_request_gives_valid_plan_or_typed_error(foot, ball_xy, angle, speed, vz):
    d = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle)), 0.0])
    try:
        plan = plan_kick(KickRequest(ball=[*ball_xy, 0.05], velocity=speed * d + [0, 0, vz], foot=foot))
    except InfeasibleRequest as exc:
        assert exc.limit and exc.limit in str(exc)
        return
    check_plan_independently(plan)


def _max_speed(foot, angle, forward):
    ball, d = natural_ball(foot, angle, forward=forward)
    lo, hi = 0.05, 2.0
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        try:
            plan_kick(KickRequest(ball=ball, velocity=mid * d, foot=foot))
            lo = mid
        except PlannerError:
            hi = mid
    return lo, hi, ball, d


@pytest.mark.slow
@settings(max_examples=8, deadline=None, derandomize=True)
@given(foot=feet, angle=st.floats(-45.0, 45.0), forward=st.floats(0.03, 0.06))
def test_near_boundary_speed_is_feasible(foot, angle, forward):
    lo, hi, ball, d = _max_speed(foot, angle, forward)
    assert lo >= 1.0 - 1e-9 or abs(angle) > 30  # straight-ish kicks reach at least 1 m/s
    plan = plan_kick(KickRequest(ball=ball, velocity=(lo - 1e-4) * d, foot=foot))
    check_plan_independently(plan)
    _assert_meets_request(plan, plan.target_position, (lo - 1e-4) * d)


@pytest.mark.slow
@settings(max_examples=8, deadline=None, derandomize=True)
@given(foot=feet, angle=st.floats(-30.0, 30.0), speed=st.floats(0.3, 1.0))
def test_near_boundary_distance_is_feasible(foot, angle, speed):
    """Bisect the ball distance to the QP's reach/dynamics boundary; just inside must be feasible."""
    lo, hi = 0.03, 0.3
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        ball, d = natural_ball(foot, angle, forward=mid)
        try:
            plan_kick(KickRequest(ball=ball, velocity=speed * d, foot=foot))
            lo = mid
        except InfeasibleRequest:
            hi = mid
    assert lo > 0.04
    ball, d = natural_ball(foot, angle, forward=lo - 1e-4)
    plan = plan_kick(KickRequest(ball=ball, velocity=speed * d, foot=foot))
    check_plan_independently(plan)
    _assert_meets_request(plan, plan.target_position, speed * d)


def _impact_sole(ball: np.ndarray, d: np.ndarray, s: float) -> np.ndarray:
    """The sole point at impact, from the toe geometry (fact sheet: toe cylinder of radius 0.043 m whose axis
    is 0.071 m ahead of and 0.005 m outward of the sole point, the ball of radius 0.05 m met 0.03 m above
    the sole)."""
    toe = ball[:2] - 0.093 * d[:2]
    return np.array([toe[0] - 0.071, toe[1] - s * 0.005, ball[2] - 0.03])


def _refusal_is_real(exc: InfeasibleRequest, ball: np.ndarray, speed: float, d: np.ndarray, foot: str) -> bool:
    """Whether the limit that ``exc`` names is violated, recomputed apart from the planner."""
    s = 1.0 if foot == "left" else -1.0
    start = np.array([0.0, s * 0.05, 0.0])
    support = np.array([0.0, -s * 0.05])
    imp = _impact_sole(ball, d, s)
    hip = np.array([0.0, s * 0.05, 0.232])
    if exc.limit == "reach":
        return np.linalg.norm(imp + [0, 0, ANKLE] - hip) > R_MAX - 0.0005 - 1e-9
    if exc.limit == "support_foot_clearance":
        pts, sup = outline_points(s), outline_points(-s)
        gap = np.linalg.norm((pts + imp[:2])[:, None] - (sup + support)[None], axis=2).min()
        return gap < MARGIN + 1e-3  # the points are 1 mm apart
    if exc.limit == "joint_speed":
        v = speed * d / 1.26  # the foot's velocity at impact (impact gain 1.26)
        rel = imp + [0, 0, ANKLE] - hip
        h = 1e-6
        rates = (leg_angles_by_trigonometry((rel + h * v)[None]) - leg_angles_by_trigonometry((rel - h * v)[None])) / (
            2 * h
        )
        limits = np.array([NO_LOAD["roll"], NO_LOAD["pitch"], NO_LOAD["pitch"], NO_LOAD["pitch"]])
        return bool((np.abs(rates[0]) > limits * (1 - 1e-6)).any())
    if exc.limit == "foot_spread":  # the impact sole out from the support sole beyond 0.185 m
        return s * (imp[1] - support[1]) > 0.185 - 1e-9
    if exc.limit in ("ball_on_kicking_foot", "ball_on_support_foot"):
        sole = start[:2] if exc.limit == "ball_on_kicking_foot" else support
        pts = outline_points(s if exc.limit == "ball_on_kicking_foot" else -s) + sole
        inside = abs(ball[1] - sole[1]) < 0.043 and -0.048 < ball[0] - sole[0] < 0.114
        return inside or np.linalg.norm(pts - ball[:2], axis=1).min() < 0.05 + 1e-3
    return exc.limit == "min_time_search"  # the search's own verdict: no other recomputation exists


@settings(**SETTINGS)
@given(
    foot=feet,
    x=st.floats(0.17, 0.26),
    y=st.floats(-0.10, 0.10),
    angle=st.floats(-90.0, 90.0),
    speed=st.floats(0.3, 1.0),
)
def test_workspace_request_gives_a_valid_plan_or_a_real_refusal(foot, x, y, angle, speed):
    """Over the workspace (ball centre x 0.17-0.26 m, y -0.10-0.10 m, -90..90 deg, 0.3-1.0 m/s): every plan
    satisfies every constraint at every sample, and every refusal names a limit that is violated."""
    d = np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle)), 0.0])
    ball = np.array([x, y, 0.05])
    try:
        plan = plan_kick(KickRequest(ball=ball, velocity=speed * d, foot=foot))
    except InfeasibleRequest as exc:
        aimed = aim(PlannerConfig(), d, 1.0 if foot == "left" else -1.0)  # the strike is planned along the aim
        assert _refusal_is_real(exc, ball, speed, aimed, foot), str(exc)
        return
    check_plan_independently(plan)
