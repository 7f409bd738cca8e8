"""Kicks planned within ``joint_speed_preferred`` of the motors' no-load speed where they can be."""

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
    StepKick,
    plan_kick,
    plan_stance_kick,
    plan_step_kick,
)
from nao_kick.planner.leg import joint_speeds
from nao_kick.planner.step_kick import preferred

CFG = PlannerConfig()
TIGHT = preferred(CFG)


def _ratio(plan) -> float:
    """The plan's peak joint rate over the no-load speed, recomputed from its sampled trajectory."""
    rates = joint_speeds(plan.position, plan.velocity, plan.hip_position, CFG)
    return float(np.max(np.abs(rates) / np.asarray(CFG.joint_speed_max)))


def _forward(speed: float) -> KickRequest:
    return KickRequest(ball=[0.2, -0.055, 0.05], velocity=[speed, 0.0, 0.0], foot="right")


def test_the_preferred_configuration_is_the_tighter_one():
    assert TIGHT.joint_speed_fraction == CFG.joint_speed_preferred < CFG.joint_speed_fraction
    assert preferred(dataclasses.replace(CFG, joint_speed_preferred=1.0)) is None


def test_a_stance_kick_that_can_keep_the_margin_keeps_it():
    """1.3 m/s forward: within 0.8 of no-load where the plan within the full speed asks 0.88."""
    plan, fastest = plan_stance_kick(_forward(1.3)), plan_kick(_forward(1.3))
    assert _ratio(fastest) > CFG.joint_speed_preferred + 0.02
    assert _ratio(plan) <= CFG.joint_speed_preferred + 1e-6
    assert plan.config == TIGHT
    check_plan_independently(plan)


def test_a_stance_kick_that_cannot_is_planned_within_the_full_speed():
    """1.4 m/s forward needs 0.95 of no-load: the plan within the full speed, to the last bit."""
    plan, fastest = plan_stance_kick(_forward(1.4)), plan_kick(_forward(1.4))
    assert CFG.joint_speed_preferred < _ratio(plan) <= CFG.joint_speed_fraction + 1e-6
    np.testing.assert_array_equal(plan.position, fastest.position)
    assert plan.config == CFG


def test_a_refusal_names_the_limit_of_the_full_speed():
    """1.7 m/s forward is beyond the motors at full speed: the refusal within the full speed."""
    with pytest.raises(InfeasibleRequest) as got:
        plan_stance_kick(_forward(1.7))
    with pytest.raises(InfeasibleRequest) as want:
        plan_kick(_forward(1.7))
    assert got.value.limit == want.value.limit == "joint_speed"
    assert str(got.value) == str(want.value)


def _stage(found) -> int:
    """0 for a kick from the stance, 1 after a step of the support foot, 2 after a walk-up."""
    if not isinstance(found, StepKick):
        return 0
    return 2 if found.walk else 1


def test_a_step_kick_exceeds_the_margin_only_where_nothing_as_short_keeps_it():
    """Over uniform workspace draws: the search takes as few steps as the search within the full speed alone
    (stance, one step, walk-up), and within that stage the plan exceeds the preferred speed only where no plan of
    that stage keeps it. (The search for a strike window first is off here: :mod:`test_strike_window_first`.)"""
    cfg = dataclasses.replace(CFG, step=dataclasses.replace(CFG.step, strike_window_first=False))
    tight = preferred(cfg)
    full_only = dataclasses.replace(cfg, joint_speed_preferred=cfg.joint_speed_fraction)
    no_walk = dataclasses.replace(tight, step=dataclasses.replace(tight.step, walk_up=False))
    kept = full = 0
    for request in uniform_requests(24, seed=3):
        try:
            found = plan_step_kick(request, cfg)
        except InfeasibleRequest:
            with pytest.raises(InfeasibleRequest):
                plan_step_kick(request, full_only)
            continue
        stage = _stage(found)
        assert stage == _stage(plan_step_kick(request, full_only))
        kick = found.kick if isinstance(found, StepKick) else found
        if kick.config.joint_speed_fraction == tight.joint_speed_fraction:
            kept += 1
            assert _ratio(kick) <= tight.joint_speed_fraction + 1e-6
        else:
            full += 1
            if stage == 0:
                with pytest.raises(InfeasibleRequest):
                    plan_kick(request, tight)
            else:
                try:
                    within = plan_step_kick(request, tight if stage == 2 else no_walk)
                except InfeasibleRequest:
                    continue
                assert _stage(within) > stage
    assert kept >= 10


@pytest.mark.parametrize("value", [0.0, 1.5])
def test_a_preference_outside_the_unit_interval_is_refused(value):
    with pytest.raises(InvalidRequest, match="joint_speed_preferred"):
        PlannerConfig(joint_speed_preferred=value)


def test_no_step_where_the_stance_makes_the_kick_beyond_the_margin():
    """1.4 m/s forward from the standing stance needs more than 0.8 of the pitch motors' no-load speed, and a
    step of the support foot would make it within 0.8: the kick is planned from the stance, within the full
    speed."""
    stance = plan_stance_kick(_forward(1.4))
    assert _ratio(stance) > CFG.joint_speed_preferred
    assert isinstance(plan_step_kick(_forward(1.4), TIGHT), StepKick)
    found = plan_step_kick(_forward(1.4))
    assert not isinstance(found, StepKick)
    np.testing.assert_array_equal(found.position, stance.position)
