"""Independent constraint checks for planner tests (do not use the planner's own verify)."""

from __future__ import annotations

import numpy as np

from nao_kick.planner.impact import aim, impact_gain

DT = 0.01
ANKLE = 0.04519
R_MAX = 0.195
Z_CLEAR = 0.005
Z_MAX = 0.100
MARGIN = 0.005  # minimum gap between the feet's outlines [m]
#: Leg lengths (thigh, tibia) [m] and the motors' no-load speeds [rad/s] (fact sheet: roll 4.53, pitch 6.96).
THIGH, TIBIA = 0.100, 0.1029
NO_LOAD = {"roll": 4.52589, "pitch": 6.96264}
A_MAX = np.array([12.0, 6.0, 8.0])
K_LIFT = 8
TOL = 1e-6


def natural_ball(foot: str, angle_deg: float, lateral: float | None = None, forward: float = 0.04):
    """Ball placed in front of ``foot`` so that the sole at impact is ``forward`` ahead of its start.

    For angled kicks the impact sole is shifted outward by ``lateral`` (default 0.02 m) so there is
    room for the lateral wind-up next to the support foot.
    """
    s = 1.0 if foot == "left" else -1.0
    sole = np.array([0.0, s * 0.05, 0.0])
    d = np.array([np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg)), 0.0])
    if lateral is None:
        lateral = 0.02 if abs(d[1]) > 0.1 else 0.0
    imp = sole + np.array([forward, s * lateral, 0.02])
    ball = imp + np.array([0.071, s * 0.005, 0.0]) + 0.093 * d
    ball[2] = 0.05
    return ball, d


def outline_points(side: float, step: float = 0.001) -> np.ndarray:
    """Points ``(m, 2)`` along a foot's plan-view outline about its sole point (fact sheet: 162 x 86 mm sole,
    heel 48 mm behind the sole point, a toe half-disc of radius 43 mm centred 71 mm ahead, 5 mm outward)."""
    inner, outer = -0.038, 0.048
    xs = np.arange(-0.048, 0.071 + 1e-9, step)
    ys = np.arange(inner, outer + 1e-9, step)
    arc = np.linspace(-np.pi / 2, np.pi / 2, int(np.pi * 0.043 / step) + 1)
    pts = np.concatenate(
        [
            np.stack([xs, np.full_like(xs, inner)], axis=1),
            np.stack([xs, np.full_like(xs, outer)], axis=1),
            np.stack([np.full_like(ys, -0.048), ys], axis=1),
            np.stack([0.071 + 0.043 * np.cos(arc), 0.005 + 0.043 * np.sin(arc)], axis=1),
        ]
    )
    return pts * np.array([1.0, side])


def leg_angles_by_trigonometry(rel: np.ndarray) -> np.ndarray:
    """Roll, thigh, knee and tibia angles [rad], (m, 4), of ankle positions ``rel`` (m, 3) below the hip.

    Law of cosines for the knee's interior angle and law of sines for the thigh's angle to the hip-ankle
    line (the foot flat, the knee pointing forward), written apart from :mod:`nao_kick.planner.leg`.
    """
    roll = np.arctan2(rel[:, 1], -rel[:, 2])
    down = np.hypot(rel[:, 1], rel[:, 2])
    r = np.linalg.norm(rel, axis=1)
    interior = np.arccos((THIGH**2 + TIBIA**2 - r**2) / (2 * THIGH * TIBIA))
    thigh = np.arctan2(rel[:, 0], down) + np.arcsin(TIBIA * np.sin(interior) / r)
    knee = np.pi - interior
    return np.stack([roll, thigh, knee, thigh - knee], axis=1)


def assert_joint_rates_within_no_load(plan, slack: float = 0.03) -> None:
    """The leg motors' rates, finite differences of the joint angles between samples, stay within the
    planned share of their no-load speeds over each motor's ``joint_rate_share`` (the share of the leg-alone
    rate it turns at in the whole-body kick); ``slack``: the difference quotient is the mean rate over a step,
    the bound holds at the samples."""
    hip = plan.hip_position
    rel = plan.position + np.array([0.0, 0.0, ANKLE]) - hip
    rates = np.abs(np.diff(leg_angles_by_trigonometry(rel), axis=0)) / DT
    frac = plan.config.joint_speed_fraction
    limits = frac * np.array([NO_LOAD["roll"], NO_LOAD["pitch"], NO_LOAD["pitch"], NO_LOAD["pitch"]])
    limits = limits / np.asarray(plan.config.joint_rate_share)
    assert np.all(rates <= limits * (1.0 + slack)), (rates.max(axis=0), limits)


def check_plan_independently(plan, tol: float = TOL) -> None:
    """Assert every spatial/dynamic constraint at every sample, recomputed from the raw arrays."""
    x, v, a, t = plan.position, plan.velocity, plan.acceleration, plan.t
    n = len(t)
    assert x.shape == v.shape == a.shape == (n, 3)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(v)) and np.all(np.isfinite(a))
    np.testing.assert_allclose(np.diff(t), DT, atol=1e-12)
    # integrator equations: recompute x, v from a
    xr = np.empty_like(x)
    vr = np.empty_like(v)
    xr[0], vr[0] = x[0], v[0]
    for k in range(n - 1):
        xr[k + 1] = xr[k] + vr[k] * DT + 0.5 * a[k] * DT**2
        vr[k + 1] = vr[k] + a[k] * DT
    np.testing.assert_allclose(xr, x, atol=1e-9)
    np.testing.assert_allclose(vr, v, atol=1e-9)
    il, ii, it = plan.lift_index, plan.impact_index, plan.touchdown_index
    assert 0 < il < ii < it < n
    p0 = x[0]
    assert abs(p0[2]) < 1e-12
    np.testing.assert_allclose(x[: il + 1], np.broadcast_to(p0, (il + 1, 3)), atol=tol)
    np.testing.assert_allclose(x[it:], np.broadcast_to(p0, (n - it, 3)), atol=tol)
    np.testing.assert_allclose(v[it:], 0.0, atol=tol)
    np.testing.assert_allclose(v[: il + 1], 0.0, atol=tol)
    z = x[:, 2]
    assert z.min() >= -tol
    assert z.max() <= Z_MAX + tol
    assert z[il + K_LIFT : it - K_LIFT + 1].min() >= Z_CLEAR - tol
    # vertical-only lift-off / touch-down windows
    np.testing.assert_allclose(a[il : il + K_LIFT, :2], 0.0, atol=tol)
    np.testing.assert_allclose(a[it - K_LIFT : it, :2], 0.0, atol=tol)
    assert np.all(np.abs(a) <= A_MAX + 1e-6)
    assert_joint_rates_within_no_load(plan)
    # support-foot clearance: the outlines, drawn as points 1 mm apart, at least foot_margin apart
    s = 1.0 if plan.kick_foot == "left" else -1.0
    kick_pts, sup_pts = outline_points(s), outline_points(-s)
    rel = x[:, :2] - plan.support_position[:2]
    near = np.flatnonzero(np.linalg.norm(rel, axis=1) < 0.35)
    for k in near:
        d = np.linalg.norm((kick_pts + rel[k])[:, None, :] - sup_pts[None, :, :], axis=2).min()
        assert d >= MARGIN - tol, (k, d)
    # the kicking sole's outward distance from the support sole point while it swings
    assert (s * (x[il : it + 1, 1] - plan.support_position[1])).max() <= plan.config.max_foot_spread + tol
    # reach
    hip = np.array([0.0, 0.05 if plan.kick_foot == "left" else -0.05, 0.232])
    reach = np.linalg.norm(x + np.array([0, 0, ANKLE]) - hip, axis=1)
    assert reach.max() <= R_MAX + tol
    assert abs(plan.max_reach_m - reach.max()) < 1e-9
    # ball: the foot's outline (points 1 mm apart) stays out of the ball's disc (radius 0.05) before the
    # impact, and at the impact the toe cylinder (radius 0.043) touches it
    if plan.ball is not None:
        for k in range(ii):
            dist = np.linalg.norm(kick_pts + x[k, :2] - plan.ball[:2], axis=1).min()
            assert dist >= 0.05 - 1e-4, (k, dist)  # the points' chords lie up to 0.1 mm inside the toe arc
        toe = x[ii, :2] + np.array([0.071, s * 0.005])
        assert abs(np.linalg.norm(toe - plan.ball[:2]) - 0.093) < 1e-6
    # CoM
    assert np.ptp(plan.com_position[:, 2]) < 1e-12
    assert np.all(plan.support[:il] == "double") and np.all(plan.support[it:] == "double")
    assert np.all(plan.support[il:it] == plan.support_foot)
    assert plan.phase[ii] == "impact"
    # strike window: constant impact velocity (zero acceleration) from k_pre steps before to k_post after
    kp, kq = plan.window_steps
    assert kp >= 0 and kq >= 0 and il < ii - kp and ii + kq < it
    np.testing.assert_allclose(v[ii - kp : ii + kq + 1], np.broadcast_to(v[ii], (kp + kq + 1, 3)), atol=1e-9)
    np.testing.assert_allclose(a[ii - kp : ii + kq], 0.0, atol=1e-9)
    # impact model: the foot strikes at the requested (ball) velocity / the impact gain; without a window the
    # no-window factor applies, or, where that foot is infeasible, not
    side = 1.0 if plan.kick_foot == "left" else -1.0
    gains = [impact_gain(plan.config, plan.kick_velocity, side, True)]
    if plan.window_steps[0] == 0:
        gains.append(impact_gain(plan.config, plan.kick_velocity, side, False))
    gains = gains if plan.ball is not None else [1.0]
    # ... along the request turned by the direction offset at its outward angle, towards the inner side
    aimed = np.asarray(plan.kick_velocity, dtype=float)
    if plan.ball is not None:
        outward = np.degrees(np.arctan2(side * aimed[1], aimed[0]))
        table = (plan.config.direction_angle_knots_deg, plan.config.direction_offsets_deg)
        turn = -side * np.radians(np.interp(outward, *table))
        c, s = np.cos(turn), np.sin(turn)
        aimed = np.array([c * aimed[0] - s * aimed[1], s * aimed[0] + c * aimed[1], aimed[2]])
    assert any(np.allclose(v[ii] * g, aimed, rtol=0, atol=1e-9) for g in gains)


# ------------------------------------------------------------------------------------------------
# tests
# ------------------------------------------------------------------------------------------------
import json  # noqa: E402

import pytest  # noqa: E402

from eval.cases import THESIS_CASES  # noqa: E402
from nao_kick.planner import (  # noqa: E402
    ConstraintViolation,
    InfeasibleRequest,
    KickPlan,
    KickRequest,
    PlannerConfig,
    build_problem,
    plan_kick,
    verify,
)
from nao_kick.planner.qp import PhaseSpec  # noqa: E402
from nao_kick.planner.solve import solve_checked  # noqa: E402


@pytest.mark.parametrize("foot,target,vel", THESIS_CASES)
def test_thesis_cases_meet_targets(foot, target, vel):
    plan = plan_kick(KickRequest(foot_target=target, velocity=vel, foot=foot))
    assert isinstance(plan, KickPlan)
    assert plan.kick_foot == foot
    start = np.array([0.0, 0.05 if foot == "left" else -0.05, 0.0])
    expected = start + np.array([0.0, 0.0, Z_CLEAR]) + np.array(target)
    np.testing.assert_allclose(plan.position[plan.impact_index], expected, atol=1e-6)
    np.testing.assert_allclose(plan.velocity[plan.impact_index], vel, atol=1e-6)
    check_plan_independently(plan)
    verify(plan)
    # much faster than the thesis's 0.3..2 s kick times with a 1 m/s^2 limit
    assert 0.09 < plan.impact_time_s < 0.5
    assert plan.max_acceleration_mps2 > 1.0


# Forward and inward 45 deg kicks at 1 m/s; outward 45 deg kicks at 0.5 m/s (an outward kick at
# 1 m/s needs a lateral run-up of v^2 / (2 a_y) = 0.08 m that the support foot and the reach leave no
# room for).
NATURAL_KICKS = [
    ("left", 0.0, 1.0), ("right", 0.0, 1.0),
    ("right", 45.0, 1.0), ("left", -45.0, 1.0),
    ("right", -45.0, 0.5), ("left", 45.0, 0.5),
]  # fmt: skip


@pytest.mark.parametrize("foot,angle,speed", NATURAL_KICKS)
def test_natural_kicks_feasible(foot, angle, speed):
    inward = (foot == "right") == (angle > 0)
    ball, d = natural_ball(foot, angle, lateral=0.035 if inward else None)
    assert 0.15 < ball[0] < 0.22  # ball roughly 0.2 m ahead of the sole point
    plan = plan_kick(KickRequest(ball=ball, velocity=speed * d, foot="auto" if angle == 0 else foot))
    assert plan.kick_foot == foot
    check_plan_independently(plan)
    side = 1.0 if foot == "left" else -1.0
    gain = impact_gain(plan.config, speed * d, side, plan.window_steps[0] > 0)
    np.testing.assert_allclose(plan.impact_velocity, aim(plan.config, speed * d, side) / gain, atol=1e-6)
    np.testing.assert_allclose(plan.kick_velocity, speed * d, atol=1e-12)
    # toe cylinder axis at ball - (r_ball + r_toe) d; strike point on the ball surface along -d (d: the aimed
    # direction)
    d = aim(plan.config, d, side)
    toe = plan.impact_position[:2] + np.array([0.071, side * 0.005])
    np.testing.assert_allclose(toe, ball[:2] - 0.093 * d[:2], atol=1e-6)
    np.testing.assert_allclose(plan.strike_point, [*(ball[:2] - 0.05 * d[:2]), ball[2]], atol=1e-9)
    assert plan.impact_position[2] == pytest.approx(0.02, abs=1e-6)


def test_plan_fields_and_timeline():
    ball, d = natural_ball("right", 0.0)
    plan = plan_kick(KickRequest(ball=ball, velocity=0.8 * d))
    n = len(plan.t)
    for arr in (
        plan.position,
        plan.velocity,
        plan.acceleration,
        plan.com_position,
        plan.com_velocity,
        plan.com_acceleration,
    ):
        assert arr.shape == (n, 3)
    assert plan.phase.shape == plan.support.shape == (n,)
    assert set(plan.phase) == {"shift", "lift", "swing", "impact", "return", "land", "shift_back"}
    assert plan.impact_time_s == pytest.approx((plan.impact_index - plan.lift_index) * DT)
    assert plan.duration_s == pytest.approx(plan.t[-1])
    assert plan.support_foot == "left"
    # CoM: from the kick-frame origin to above the support foot's support-rectangle centre and back
    np.testing.assert_allclose(plan.com_position[0, :2], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(plan.com_position[plan.lift_index, :2], [0.02, 0.05 + 0.0034], atol=1e-12)
    np.testing.assert_allclose(plan.com_position[plan.touchdown_index, :2], [0.02, 0.0534], atol=1e-12)
    np.testing.assert_allclose(plan.com_position[-1, :2], [0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(plan.com_velocity[[0, plan.lift_index, -1]], 0.0, atol=1e-12)
    assert plan.com_position[0, 2] == pytest.approx(0.26)
    # metrics
    assert plan.min_floor_clearance_m >= Z_CLEAR - 1e-6
    assert plan.min_foot_gap_m >= MARGIN - 1e-6
    assert plan.max_acceleration_mps2 <= 12.0 + 1e-6
    d_json = plan.to_json_dict()
    json.dumps(d_json)
    assert len(d_json["trajectory"]["t"]) == n


def test_minimum_time_is_minimal():
    """One step fewer than the planned kick phase must be infeasible for the QP."""
    cfg = PlannerConfig()
    plan = plan_kick(KickRequest(foot_target=(0.08, -0.06, 0.04), velocity=(0.3, 0, 0), foot="right"), cfg)
    kp = plan.window_steps[0]
    assert kp > 0  # the kick phase ends where the strike window starts
    n1 = plan.impact_index - kp - plan.lift_index
    p0 = plan.start_position
    pre = plan.target_position - plan.target_velocity * kp * cfg.dt
    spec = PhaseSpec(
        x0=p0,
        v0=np.zeros(3),
        xf=pre,
        vf=plan.target_velocity,
        fixed_xy="start",
        clear_from=cfg.k_lift,
        clear_to_end=0,
        ball=None,
        side=-1.0,
        support=np.array([0.0, 0.05, 0.0]),
        hip=plan.hip_position,
        cuts=[],
    )
    prob, _ = build_problem(spec, n1 - 1, cfg)
    assert solve_checked(prob, "daqp") is None
    prob, _ = build_problem(spec, n1, cfg)
    assert prob.P.shape[0] == prob.G.shape[1]
    assert solve_checked(prob, "daqp") is not None


@pytest.mark.parametrize("solver", ["daqp", "proxqp", "osqp"])
def test_solvers_agree(solver):
    cfg = PlannerConfig(solver=solver)
    req = KickRequest(foot_target=(0.0, -0.06, 0.04), velocity=(0.3, 0, 0), foot="right")
    ref = plan_kick(req)
    plan = plan_kick(req, cfg)
    check_plan_independently(plan)
    assert abs(plan.impact_time_s - ref.impact_time_s) <= 0.011


def test_verify_rejects_a_broken_plan():
    plan = plan_kick(KickRequest(foot_target=(0.03, 0.0, 0.0), velocity=(0.2, 0, 0), foot="right"))
    import dataclasses

    pos = plan.position.copy()
    pos[plan.impact_index - 3, 2] = -0.01
    bad = dataclasses.replace(plan, position=pos)
    with pytest.raises(ConstraintViolation, match="floor|integrator"):
        verify(bad)


def test_phase_specs_give_inspectable_problem():
    from nao_kick.planner import phase_specs

    req = KickRequest(ball=natural_ball("left", 0.0)[0], velocity=(1.0, 0, 0), foot="left")
    s1, s2 = phase_specs(req)
    prob, free = build_problem(s1, 20, PlannerConfig())
    assert prob.G.shape[1] == free.size == 3 * 20 - 2 * 8
    assert prob.A.shape == (6, free.size)
    np.testing.assert_allclose(prob.ub, np.r_[np.full(12, 12.0), np.full(12, 6.0), np.full(20, 8.0)])
    assert np.allclose(s2.xf, s1.x0) and np.allclose(s2.vf, 0.0) and np.allclose(s2.v0, s1.vf)
    # the kick phase ends where the strike window starts, the return starts where the follow-through ends
    plan = plan_kick(req)
    kp, kq = plan.window_steps
    np.testing.assert_allclose(s1.xf, plan.position[plan.impact_index - kp], atol=1e-9)
    np.testing.assert_allclose(s2.x0, plan.position[plan.impact_index + kq], atol=1e-9)
    np.testing.assert_allclose(s2.x0 - s1.xf, (kp + kq) * 0.01 * s1.vf, atol=1e-12)


def test_measured_soles_com_start_and_hip_shift():
    cfg = PlannerConfig(hip_shift_y=0.01)
    req = KickRequest(
        foot_target=(0.03, 0.0, 0.0),
        velocity=(0.4, 0, 0),
        foot="left",
        left_sole=(0.01, 0.055, 0.0005),
        right_sole=(-0.01, -0.052, 0.0),
        com_start=(0.005, 0.001, 0.25),
    )
    plan = plan_kick(req, cfg)
    np.testing.assert_allclose(plan.position[0], [0.01, 0.055, 0.0])
    np.testing.assert_allclose(plan.position[-1], [0.01, 0.055, 0.0], atol=1e-6)
    np.testing.assert_allclose(plan.hip_position, [0.0, 0.04, 0.232])  # shifted toward the right foot
    np.testing.assert_allclose(plan.com_position[0], [0.005, 0.001, 0.25])
    np.testing.assert_allclose(plan.com_position[plan.lift_index], [-0.01 + 0.02, -0.052 - 0.0034, 0.25])
    assert plan.support_foot == "right"
    assert plan.min_foot_gap_m >= MARGIN - 1e-6  # measured from the given support sole
    np.testing.assert_allclose(plan.impact_position, [0.04, 0.055, 0.005], atol=1e-6)


def test_ball_on_support_foot_rejected():
    # ball right in front of the left (support) toe while kicking with the right foot toward +x
    with pytest.raises(InfeasibleRequest) as exc:
        plan_kick(KickRequest(ball=(0.13, 0.06, 0.05), velocity=(0.5, -0.5, 0.0), foot="right"))
    assert exc.value.limit == "ball_on_support_foot"


# ---------------------------------------------------------------------------------- strike window
@pytest.mark.parametrize("speed", [0.3, 0.6, 1.0])
def test_strike_window_covers_the_configured_distance(speed):
    """The foot moves at the impact velocity over at least strike_window before and follow_through after."""
    cfg = PlannerConfig()
    plan = plan_kick(KickRequest(ball=natural_ball("right", 0.0)[0], velocity=(speed, 0, 0), foot="right"), cfg)
    check_plan_independently(plan)
    step = np.linalg.norm(plan.target_velocity) * cfg.dt  # distance per step at the impact velocity [m]
    for k, w in zip(plan.window_steps, (cfg.strike_window, cfg.follow_through), strict=True):
        assert k * step >= w - 1e-12 and (k - 1) * step < w  # the fewest whole steps that cover w
    ii, (kp, kq) = plan.impact_index, plan.window_steps
    travelled = plan.position[ii + kq] - plan.position[ii - kp]
    np.testing.assert_allclose(travelled, (kp + kq) * cfg.dt * plan.target_velocity, atol=1e-12)


def test_strike_window_shrinks_where_the_full_one_is_infeasible():
    """An inward 45 deg kick at 1 m/s, 2 cm inside the foot, has no room for the full window: it is planned
    with a smaller one, and the feasible set is the one without a window (the feet 10 mm apart: with 5 mm the
    full window fits)."""
    import dataclasses

    from nao_kick.planner.kick import search_phases
    from nao_kick.planner.phases import prepare

    ball, d = natural_ball("right", 45.0, lateral=0.02)
    req = KickRequest(ball=ball, velocity=1.0 * d, foot="right")
    cfg = PlannerConfig(gain_factors=((1.0, 1.0),) * 6, gain_factor_no_window=1.0, foot_margin=0.010)  # one gain
    with pytest.raises(InfeasibleRequest) as exc:
        search_phases(prepare(req, cfg, 1.0), [0])
    assert exc.value.limit in ("strike_window", "min_time_search")
    full = prepare(req, cfg, 1.0).window
    plan = plan_kick(req, cfg)
    check_plan_independently(plan)
    assert sum(plan.window_steps) < sum(full)
    none = dataclasses.replace(cfg, strike_window=0.0, follow_through=0.0)
    assert plan_kick(req, none).window_steps == (0, 0)
