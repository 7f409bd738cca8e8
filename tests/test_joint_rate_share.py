"""The study behind ``PlannerConfig.joint_rate_share``: its leg-alone planner and its quantiles' selection."""

from __future__ import annotations

import numpy as np
import pytest

from nao_kick.planner import InfeasibleRequest, KickRequest, PlannerConfig, plan_kick
from studies.joint_rate_share import leg_alone, shares

NO_LOAD = np.array([4.53, 6.96, 6.96, 6.96])


def _record(model, meas) -> dict:
    return {"model": np.array(model), "meas": np.array(meas), "no_load": NO_LOAD, "fell": False}


def test_the_shares_leave_out_saturated_motors_and_idle_ones():
    """Measured over model per motor, without a motor near its no-load speed (0.85) or one the plan barely moves."""
    records = [
        _record([2.0, 5.0, 4.0, 8.0], [1.0, 4.0, 6.5, 5.6]),  # knee at 0.93 of no-load: saturated
        _record([0.5, 4.0, 2.0, 6.0], [0.4, 4.4, 1.0, 3.0]),  # roll's model under 1 rad/s
    ]
    got = shares(records)
    np.testing.assert_allclose(got["HipRoll"], [0.5])
    np.testing.assert_allclose(got["HipPitch"], [0.8, 1.1])
    np.testing.assert_allclose(got["KneePitch"], [0.5])
    np.testing.assert_allclose(got["AnklePitch"], [0.7, 0.5])


def test_the_leg_alone_planner_plans_what_the_default_refuses_for_the_ankle():
    """The study's planner (every share 1, AnklePitch's planned speed 1.6 x) plans a 1.8 m/s forward kick that
    the default planner refuses for AnklePitch, so the study measures the ankle beyond where the plans stop."""
    request = KickRequest(ball=[0.2, -0.055, 0.05], velocity=[1.8, 0.0, 0.0], foot="right")
    cfg = leg_alone(PlannerConfig())
    assert cfg.joint_rate_share == (1.0, 1.0, 1.0, 1.0)
    assert cfg.joint_speed_max[3] == 1.6 * PlannerConfig().joint_speed_max[3]
    assert plan_kick(request, cfg).max_joint_speed_ratio > 0.9
    with pytest.raises(InfeasibleRequest, match="AnklePitch") as refused:
        plan_kick(request)
    assert refused.value.limit == "joint_speed"
