"""A slow kick's lateral acceleration bound (``PlannerConfig.lateral_accel_per_speed``, ``lateral_accel_min``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_approach import uniform_requests
from test_planner import check_plan_independently

from nao_kick.planner import (
    InfeasibleRequest,
    InvalidRequest,
    KickRequest,
    PlannerConfig,
    plan_kick,
    plan_stance_kick,
    plan_step_kick,
)
from nao_kick.planner.verify import check
from nao_kick_env.config import RunnerConfig
from nao_kick_env.runner import run_kick

DEFAULT = PlannerConfig()
#: The same planner without a lateral bound of its own (``lateral_accel_min`` at ``a_max[1]``).
UNBOUNDED = dataclasses.replace(DEFAULT, lateral_accel_min=DEFAULT.a_max[1])


def expected_bound(request: KickRequest) -> float:
    """The lateral bound [m/s^2] the configuration's docstring states, from the requested ball speed."""
    speed = float(np.hypot(request.velocity[0], request.velocity[1]))
    return min(DEFAULT.a_max[1], max(DEFAULT.lateral_accel_min, DEFAULT.lateral_accel_per_speed * speed))


def test_every_plan_keeps_the_lateral_acceleration_its_speed_allows():
    """Over uniform draws, the sampled lateral acceleration (finite differences of the sampled velocity) stays
    within the speed's bound at every sample, the plan records that bound, and the rest of the plan meets every
    constraint (re-checked independently); slow requests are among them."""
    planned, slow = 0, 0
    for request in uniform_requests(60, seed=5):
        try:
            plan = plan_kick(request)
        except InfeasibleRequest:
            continue
        planned += 1
        bound = expected_bound(request)
        slow += bound < DEFAULT.a_max[1]
        check_plan_independently(plan)
        assert plan.config.a_max == pytest.approx((DEFAULT.a_max[0], bound, DEFAULT.a_max[2]), abs=1e-12)
        acc = np.diff(plan.velocity, axis=0) / DEFAULT.dt
        assert np.abs(acc[:, 1]).max() <= bound + 1e-6
    assert planned >= 15 and slow >= 5


def test_a_fast_request_is_planned_as_without_the_bound():
    """At or above the speed where the bound reaches ``a_max[1]`` the plan is the unbounded one, bit for bit."""
    angle = np.radians(40.0)
    request = KickRequest(ball=[0.16, 0.0, 0.05], velocity=[0.8 * np.cos(angle), 0.8 * np.sin(angle), 0.0])
    fast, unbounded = plan_kick(request), plan_kick(request, UNBOUNDED)
    assert fast.config == DEFAULT
    np.testing.assert_array_equal(fast.acceleration, unbounded.acceleration)


def test_a_slow_request_takes_no_more_lateral_acceleration_than_its_bound():
    """A slow kick across the body: without the bound its wind-up uses the full 6 m/s^2, with it 3 m/s^2."""
    angle = np.radians(58.0)
    request = KickRequest(ball=[0.16, 0.0, 0.05], velocity=[0.36 * np.cos(angle), 0.36 * np.sin(angle), 0.0])
    request = dataclasses.replace(request, foot="right")
    slow, unbounded = plan_kick(request), plan_kick(request, UNBOUNDED)
    lateral = [np.abs(np.diff(p.velocity[:, 1])).max() / DEFAULT.dt for p in (slow, unbounded)]
    assert lateral[0] <= DEFAULT.lateral_accel_min + 1e-6 < 0.9 * DEFAULT.a_max[1] < lateral[1]
    assert slow.impact_index > unbounded.impact_index


def fixed_at(bound: float) -> PlannerConfig:
    """The default planner with ``bound`` [m/s^2] as its lateral acceleration bound at every speed."""
    return dataclasses.replace(DEFAULT, a_max=(DEFAULT.a_max[0], bound, DEFAULT.a_max[2]), lateral_accel_min=bound)


@pytest.mark.parametrize(
    "plan,ball,velocity",
    [
        (plan_stance_kick, [0.186, 0.034, 0.05], [0.15, 0.279, 0.0]),  # 62 deg, 0.32 m/s, from the stance
        (plan_step_kick, [0.2, -0.04, 0.05], [0.7 * np.cos(np.radians(85.0)), 0.7 * np.sin(np.radians(85.0)), 0.0]),
    ],
)
def test_a_slow_side_kick_infeasible_within_its_bound_is_planned_without_it(plan, ball, velocity):
    """A slow side kick whose wind-up needs more lateral acceleration than its bound: refused within the bound
    alone, planned with ``a_max[1]`` (the plan's configuration says so), its sampled lateral acceleration
    beyond the bound and within ``a_max[1]``, and the plan passes its checks. With the feet 10 mm apart: with
    5 mm these two have room within their bound."""
    request = KickRequest(ball=ball, velocity=velocity)
    bound = expected_bound(request)
    with pytest.raises(InfeasibleRequest):
        plan(request, dataclasses.replace(fixed_at(bound), foot_margin=0.010))
    found = plan(request, dataclasses.replace(DEFAULT, foot_margin=0.010))
    kick = getattr(found, "kick", found)
    assert kick.config.lateral_accel_min == DEFAULT.a_max[1] and kick.config.a_max == DEFAULT.a_max
    lateral = np.abs(np.diff(kick.velocity[:, 1])).max() / DEFAULT.dt
    assert bound + 1e-3 < lateral <= DEFAULT.a_max[1] + 1e-6
    assert check(kick) == []


@pytest.mark.parametrize(
    "fields,name",
    [
        ({"lateral_accel_per_speed": 0.0}, "lateral_accel_per_speed"),
        ({"lateral_accel_min": -1.0}, "lateral_accel_min"),
        ({"lateral_accel_min": float("inf")}, "lateral_accel_min"),
    ],
)
def test_bad_lateral_bounds_are_refused_by_name(fields, name):
    with pytest.raises(InvalidRequest, match=name):
        PlannerConfig(**fields)


def test_a_slow_kick_across_the_body_meets_the_ball_as_planned_in_mujoco():
    """MuJoCo, nominal model: a right-foot kick 58 deg across the body at 0.36 m/s (after a step). With the
    full lateral acceleration the foot lags its wind-up and the ball leaves 30 % slow and 6.6 deg off; within
    the slow kick's bound it leaves within 10 % and 3 deg of the request."""
    angle = np.radians(58.0)
    request = KickRequest(ball=[0.202, -0.038, 0.05], velocity=[0.36 * np.cos(angle), 0.36 * np.sin(angle), 0.0])
    results = {}
    for name, planner in (("bounded", DEFAULT), ("unbounded", UNBOUNDED)):
        res, _ = run_kick(request, RunnerConfig(planner=planner))
        assert not res["fell"] and res["ball_touched"]
        results[name] = res
    bounded, unbounded = results["bounded"], results["unbounded"]
    assert bounded["ball_speed_mps"] == pytest.approx(0.36, rel=0.10)
    assert bounded["direction_error_deg"] < 3.0
    assert unbounded["ball_speed_mps"] < 0.8 * 0.36 and unbounded["direction_error_deg"] > 5.0
