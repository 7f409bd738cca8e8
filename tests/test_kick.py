"""End-to-end kicks in MuJoCo: planner + balanced QP, measured by MuJoCo alone."""

from __future__ import annotations

import numpy as np
import pytest
from test_planner import THESIS_CASES  # the thesis's six cases: (foot, foot_target, velocity)

from nao_kick.planner import KickRequest
from nao_kick_env.runner import KickSimulation, run_kick

S = 0.5**0.5

# Far beyond the thesis: 1 m/s forward kicks and +-45 deg kicks from natural ball positions.
BALL_CASES = [
    ("right", (0.20, -0.055, 0.05), (1.0, 0.0, 0.0)),
    ("left", (0.20, 0.055, 0.05), (1.0, 0.0, 0.0)),
    ("right", (0.20, -0.02, 0.05), (S, S, 0.0)),  # +45 deg, inward, 1 m/s
    ("left", (0.20, 0.02, 0.05), (S, -S, 0.0)),  # -45 deg, inward, 1 m/s
    ("right", (0.20, -0.12, 0.05), (0.5 * S, -0.5 * S, 0.0)),  # -45 deg, outward, 0.5 m/s
    ("left", (0.20, 0.12, 0.05), (0.5 * S, 0.5 * S, 0.0)),  # +45 deg, outward, 0.5 m/s
]


@pytest.fixture(scope="module")
def sim():
    return KickSimulation()


@pytest.mark.parametrize("foot,target,velocity", THESIS_CASES)
def test_thesis_cases_execute_balanced(sim, foot, target, velocity):
    res, _ = run_kick(KickRequest(foot_target=target, velocity=velocity, foot=foot), sim=sim)
    print(foot, target, velocity, {k: res[k] for k in ("foot_tracking_max_m", "support_slip_m", "min_cop_margin_m")})
    assert not res["fell"]
    assert res["qp_failures"] == 0
    assert res["foot_tracking_max_m"] < 0.005
    assert res["support_slip_m"] < 0.002
    assert res["min_cop_margin_m"] > 0.0  # CoP inside the support polygon at every tick


@pytest.mark.parametrize("foot,ball,velocity", BALL_CASES)
def test_fast_and_angled_kicks_do_not_fall(sim, foot, ball, velocity):
    res, _ = run_kick(KickRequest(ball=ball, velocity=velocity, foot=foot), sim=sim)
    print(foot, ball, velocity, res["ball_speed_mps"], res["direction_error_deg"])
    assert not res["fell"] and res["qp_failures"] == 0
    assert res["ball_touched"]
    assert res["direction_error_deg"] < 5.0
    # The ball leaves with about the foot's speed (light ball, soft contact): within 30 %.
    assert res["ball_speed_mps"] == pytest.approx(np.linalg.norm(velocity), rel=0.3)


def test_kick_is_deterministic(sim):
    req = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.6, 0.0, 0.0))
    a, _ = run_kick(req, sim=sim)
    b, _ = run_kick(req, sim=sim)
    for key in ("ball_velocity", "foot_tracking_rmse_m", "support_slip_m", "min_cop_margin_m"):
        assert a[key] == b[key]


def test_qp_failure_falls_back_to_holding_targets(sim, monkeypatch):
    """A failing QP never sends garbage: the last good targets are held and the failures counted."""
    from nao_kick.controller import QPFailure

    sim.reset(KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.5, 0.0, 0.0)))
    sim.apply(sim.baseline())
    held = sim.baseline().copy()

    def fail(*_a, **_k):
        raise QPFailure("daqp", "forced for the test")

    monkeypatch.setattr(sim.controller, "solve", fail)
    for _ in range(5):
        targets = sim.baseline()
        assert np.all(np.isfinite(targets))
        assert np.array_equal(targets, held)
        sim.apply(targets)
    # After max_consecutive_failures the kick is aborted: no more QPs, the targets stay held.
    assert sim.qp_failures == sim.config.max_consecutive_failures and sim.aborted
    assert "forced" in sim.result()["last_error"]
