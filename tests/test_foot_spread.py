"""The kicking foot's spread: how far out from the support foot it may swing (``PlannerConfig.max_foot_spread``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_planner import check_plan_independently

from nao_kick.planner import (
    ConstraintViolation,
    InfeasibleRequest,
    InvalidRequest,
    KickRequest,
    PlannerConfig,
    plan_kick,
    verify,
)

DEFAULT = PlannerConfig()
#: The same planner with the spread left free (wider than any leg reaches).
FREE = dataclasses.replace(DEFAULT, max_foot_spread=1.0)


def ball_request(direction_deg: float, speed: float, x: float, y: float) -> KickRequest:
    """A ball request in the kick frame: ball centre ``(x, y)`` [m] on the floor, ball speed [m/s]."""
    a = np.radians(direction_deg)
    return KickRequest(ball=[x, y, 0.05], velocity=[speed * np.cos(a), speed * np.sin(a), 0.0])


def spread(plan) -> np.ndarray:
    """The kicking sole point's outward lateral distance from the support sole point [m] at every sample,
    from the plan's sampled positions."""
    side = 1.0 if plan.kick_foot == "left" else -1.0
    return side * (plan.position[:, 1] - plan.support_position[1])


def test_a_kick_that_would_swing_wider_keeps_within_the_spread():
    """A toe kick of a ball out to the left (41 deg across the body, 0.53 m/s) from the standing stance: with
    the spread free its foot swings 0.192 m out from the support sole; with the default it stays within
    0.185 m at every sample and the plan meets every other constraint (re-checked independently)."""
    request = ball_request(-41.43, 0.534, 0.1938, 0.0619)
    assert spread(plan_kick(request, FREE)).max() > DEFAULT.max_foot_spread + 0.005
    plan = plan_kick(request, DEFAULT)
    assert spread(plan).max() <= DEFAULT.max_foot_spread + 1e-6
    assert spread(plan)[0] == pytest.approx(0.10, abs=1e-9)  # the standing stance's soles
    check_plan_independently(plan)
    verify(plan)


def test_an_impact_beyond_the_spread_is_refused_by_name():
    """A ball 9 cm out to the left of the left foot, kicked 30 deg across the body: the impact point itself
    lies beyond the spread, and the refusal names it with the value and the bound."""
    request = ball_request(-29.69, 0.899, 0.1722, 0.0934)
    with pytest.raises(InfeasibleRequest) as info:
        plan_kick(request, DEFAULT)
    assert info.value.limit == "foot_spread"
    assert info.value.bound == DEFAULT.max_foot_spread
    assert info.value.value > DEFAULT.max_foot_spread
    plan_kick(request, FREE)  # the spread is what refuses it


def test_verify_rejects_a_plan_beyond_the_spread():
    """The same plan checked against a narrower spread fails ``verify`` naming it."""
    plan = plan_kick(ball_request(-41.43, 0.534, 0.1938, 0.0619), DEFAULT)
    narrower = dataclasses.replace(plan, config=dataclasses.replace(DEFAULT, max_foot_spread=spread(plan).max() - 0.01))
    with pytest.raises(ConstraintViolation, match="max_foot_spread"):
        verify(narrower)


@pytest.mark.parametrize("value", [0.0, -0.1, float("nan"), float("inf")])
def test_a_bad_spread_is_refused_by_name(value):
    with pytest.raises(InvalidRequest, match="max_foot_spread"):
        PlannerConfig(max_foot_spread=value)
