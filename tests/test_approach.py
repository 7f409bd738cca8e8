"""The kick phase's gentle approach (``PlannerConfig.approach_steps``, ``approach_accel_fraction``)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_planner import check_plan_independently

from nao_kick.planner import InfeasibleRequest, InvalidRequest, KickRequest, PlannerConfig, plan_kick
from nao_kick.planner.qp import PhaseSpec, build_problem
from nao_kick.planner.verify import check

GENTLE = dataclasses.replace(PlannerConfig(), approach_steps=6, approach_accel_fraction=0.5)


def uniform_requests(n: int, seed: int) -> list[KickRequest]:
    """Uniform requests over the workspace (ball x, y, direction, speed), foot auto."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        x, y = rng.uniform(0.17, 0.26), rng.uniform(-0.10, 0.10)
        a, s = np.radians(rng.uniform(-90.0, 90.0)), rng.uniform(0.3, 1.0)
        out.append(KickRequest(ball=[x, y, 0.05], velocity=[s * np.cos(a), s * np.sin(a), 0.0]))
    return out


def test_every_plan_approaches_the_contact_within_the_gentle_bound():
    """Over uniform draws, the last ``approach_steps`` steps before the strike window's start have a horizontal
    acceleration (finite differences of the sampled velocity) within ``approach_accel_fraction x a_max``, and
    the rest of the plan meets every constraint (re-checked independently)."""
    planned = 0
    bound = GENTLE.approach_accel_fraction * np.asarray(GENTLE.a_max[:2])
    for request in uniform_requests(40, seed=11):
        try:
            plan = plan_kick(request, GENTLE)
        except InfeasibleRequest:
            continue
        planned += 1
        check_plan_independently(plan)
        end = plan.impact_index - plan.window_steps[0]
        start = max(end - GENTLE.approach_steps, plan.lift_index + GENTLE.k_lift)
        acc = np.diff(plan.velocity, axis=0) / GENTLE.dt
        assert (np.abs(acc[start:end, :2]) <= bound + 1e-6).all()
    assert planned >= 10  # the standing stance plans about a third of the workspace


def test_the_gentle_approach_takes_longer_where_the_default_accelerates_hard():
    """A kick across the body whose default plan reverses the foot at full lateral acceleration into the
    contact: the gentle approach meets the same impact state later."""
    angle = np.radians(52.0)
    request = KickRequest(ball=[0.174, -0.044, 0.05], velocity=[0.42 * np.cos(angle), 0.42 * np.sin(angle), 0.0])
    request = dataclasses.replace(request, foot="right")
    hard, gentle = plan_kick(request), plan_kick(request, GENTLE)
    end = hard.impact_index - hard.window_steps[0]
    assert np.abs(np.diff(hard.velocity, axis=0)[end - 6 : end, 1]).max() / hard.config.dt > 0.9 * hard.config.a_max[1]
    assert gentle.impact_index > hard.impact_index
    np.testing.assert_allclose(gentle.position[gentle.impact_index], hard.position[hard.impact_index], atol=1e-9)
    np.testing.assert_allclose(gentle.velocity[gentle.impact_index], hard.velocity[hard.impact_index], atol=1e-9)


def test_verify_rejects_a_plan_that_approaches_harder_than_the_bound():
    """The same plan checked against a gentler configuration names the approach."""
    angle = np.radians(52.0)
    request = KickRequest(
        ball=[0.171, -0.044, 0.05], velocity=[0.41 * np.cos(angle), 0.41 * np.sin(angle), 0.0], foot="right"
    )
    hard = plan_kick(request)
    assert check(hard) == []
    judged = dataclasses.replace(hard, config=GENTLE)
    assert any(m.startswith("approach acceleration beyond") for m in check(judged))


@pytest.mark.parametrize(
    "fields,error,name",
    [
        ({"approach_steps": -1}, InvalidRequest, "approach_steps"),
        ({"approach_steps": 1.5}, TypeError, "approach_steps"),
        ({"approach_accel_fraction": 0.0}, InvalidRequest, "approach_accel_fraction"),
        ({"approach_accel_fraction": 1.5}, InvalidRequest, "approach_accel_fraction"),
    ],
)
def test_bad_approach_settings_are_refused_by_name(fields, error, name):
    with pytest.raises(error, match=name):
        PlannerConfig(**fields)


def test_a_soft_end_needs_free_steps_at_the_phase_end():
    """The approach bound applies to the steps that end a phase; a phase ending in a touch-down has none."""
    z = np.zeros(3)
    spec = PhaseSpec(
        x0=z, v0=z, xf=np.array([0.05, 0.0, 0.0]), vf=z, fixed_xy="end", clear_from=0, clear_to_end=8,
        ball=None, side=1.0, support=np.array([0.0, -0.1, 0.0]), hip=np.array([0.0, 0.05, 0.23]), soft_end=3,
    )  # fmt: skip
    with pytest.raises(ValueError, match="soft_end"):
        build_problem(spec, 30, PlannerConfig())
