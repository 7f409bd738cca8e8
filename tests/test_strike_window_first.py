"""The step search tries for a kick with a strike window first (``StepConfig.strike_window_first``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_approach import uniform_requests

from nao_kick.planner import InfeasibleRequest, InvalidRequest, KickRequest, PlannerConfig, StepKick, plan_step_kick
from nao_kick.planner.step_kick import window_first
from nao_kick.planner.verify import check

CFG = PlannerConfig()
WITHOUT = dataclasses.replace(CFG, step=dataclasses.replace(CFG.step, strike_window_first=False))
REQUIRED = dataclasses.replace(WITHOUT, strike_window_required=True)


def _kick(found):
    return found.kick if isinstance(found, StepKick) else found


def _windowed(found) -> bool:
    return _kick(found).window_steps[0] > 0


def _request(x: float, y: float, direction_deg: float, speed: float) -> KickRequest:
    a = np.radians(direction_deg)
    return KickRequest(ball=[x, y, 0.05], velocity=[speed * np.cos(a), speed * np.sin(a), 0.0])


#: A forward kick of a ball far ahead of the left foot: from the standing stance only without a window.
FAR_OUT = _request(0.2565, 0.045, 2.47, 0.638)


def test_the_window_first_configuration_requires_the_window():
    first = window_first(CFG)
    assert first == dataclasses.replace(CFG, strike_window_required=True)
    assert window_first(WITHOUT) is None and window_first(first) is None
    assert window_first(dataclasses.replace(CFG, strike_window=0.0, follow_through=0.0)) is None


def test_a_required_window_without_one_configured_is_refused():
    with pytest.raises(InvalidRequest, match="strike_window_required"):
        PlannerConfig(strike_window=0.0, follow_through=0.0, strike_window_required=True)


def test_a_kick_the_stance_makes_only_without_a_window_is_made_after_a_step_with_one():
    """Without the window first the stance's kick has no window; with it, the kick after a step has one."""
    stance = plan_step_kick(FAR_OUT, WITHOUT)
    assert not isinstance(stance, StepKick) and not _windowed(stance)
    found = plan_step_kick(FAR_OUT, CFG)
    assert isinstance(found, StepKick) and _windowed(found)
    assert found.kick.config.strike_window_required  # the robot plans it again after the step with the window
    assert "strike_window" in found.direct_refusal
    assert check(found.kick) == []
    with pytest.raises(InfeasibleRequest) as refused:
        plan_step_kick(dataclasses.replace(FAR_OUT), dataclasses.replace(REQUIRED, step=dataclasses.replace(
            REQUIRED.step, enabled=False)))  # fmt: skip
    assert refused.value.limit == "strike_window"


def test_the_search_with_the_window_first_changes_only_the_kicks_without_one():
    """Over uniform workspace draws: the same requests are planned; where the search without the window first
    finds a kick with a window, the search with it finds the same plan to the last bit; where it finds one
    without, the other finds a kick with a window or the same plan; every plan with a required window has one."""
    changed = same = 0
    for request in uniform_requests(30, seed=5):
        try:
            old = plan_step_kick(request, WITHOUT)
        except InfeasibleRequest as exc:
            with pytest.raises(InfeasibleRequest) as new:
                plan_step_kick(request, CFG)
            assert new.value.limit == exc.limit
            continue
        new = plan_step_kick(request, CFG)
        if _kick(new).config.strike_window_required:
            assert _windowed(new)
        if _windowed(old) or not _windowed(new):
            np.testing.assert_array_equal(_kick(new).position, _kick(old).position)
            assert type(new) is type(old)
            same += 1
        else:
            changed += 1
    assert same >= 10 and changed >= 2
