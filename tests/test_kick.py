"""End-to-end kicks in MuJoCo: planner + balanced QP, measured by MuJoCo alone."""

from __future__ import annotations

import numpy as np
import pytest

from eval.cases import BALL_CASES, THESIS_CASES
from nao_kick.planner import KickRequest
from nao_kick_env.runner import KickSimulation, run_kick


@pytest.fixture(scope="module")
def sim():
    return KickSimulation()


@pytest.mark.parametrize("foot,target,velocity", THESIS_CASES)
def test_thesis_cases_execute_balanced(sim, foot, target, velocity):
    res, _ = run_kick(KickRequest(foot_target=target, velocity=velocity, foot=foot), sim=sim)
    print(foot, target, velocity, {k: res[k] for k in ("foot_tracking_max_m", "support_slip_m", "min_cop_margin_m")})
    assert not res["fell"]
    assert res["qp_failures"] == 0
    # The swinging foot lags the plan: its servos follow the commanded motion, not the measured angle, their
    # torque falls with speed (DC motors), and the balance task outweighs the foot's; the lateral swing
    # towards the support foot lags the most.
    assert res["foot_tracking_max_m"] < 0.022
    assert res["support_slip_m"] < 0.002
    # CoP inside the support polygon at every tick, to within 0.1 mm: the lateral swing (0.3 m/s towards
    # the support foot) takes it to the support sole's inner edge, outside the margin the QP keeps.
    assert res["min_cop_margin_m"] > -1e-4


@pytest.mark.parametrize("foot,ball,velocity", BALL_CASES)
def test_fast_and_angled_kicks_do_not_fall(sim, foot, ball, velocity):
    res, _ = run_kick(KickRequest(ball=ball, velocity=velocity, foot=foot), sim=sim)
    print(foot, ball, velocity, res["ball_speed_mps"], res["direction_error_deg"])
    assert not res["fell"] and res["qp_failures"] == 0
    assert res["ball_touched"]


@pytest.mark.parametrize("foot,ball,velocity", BALL_CASES[:4])
def test_forward_and_inward_kicks_hit_the_requested_ball_velocity(sim, foot, ball, velocity):
    """Through the calibrated impact model the ball leaves at the requested speed (the benchmark's 20 %)."""
    res, _ = run_kick(KickRequest(ball=ball, velocity=velocity, foot=foot), sim=sim)
    assert res["direction_error_deg"] < 5.0
    assert res["ball_speed_mps"] == pytest.approx(np.linalg.norm(velocity), rel=0.2)


@pytest.mark.parametrize("foot,ball,velocity", BALL_CASES[4:])
def test_outward_corner_kicks_hit_the_requested_ball_velocity(sim, foot, ball, velocity):
    """The outward corner of the task range (ball 12 cm outside the sole, 45 deg outward, no room for the
    strike window): with the servos of the swinging leg on the commanded motion the foot meets the ball
    at the planned speed."""
    res, _ = run_kick(KickRequest(ball=ball, velocity=velocity, foot=foot), sim=sim)
    assert res["direction_error_deg"] < 10.0
    assert res["ball_speed_mps"] == pytest.approx(np.linalg.norm(velocity), rel=0.2)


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
    sim.apply(held)

    def fail(*_a, **_k):
        raise QPFailure("daqp", "forced for the test")

    monkeypatch.setattr(sim.engine.controller, "solve", fail)
    for _ in range(5):
        targets = sim.baseline()
        assert np.all(np.isfinite(targets))
        assert np.array_equal(targets, held)
        sim.apply(targets)
    # After max_consecutive_failures the kick is aborted: no more QPs, the targets stay held.
    assert sim.engine.qp_failures == sim.config.max_consecutive_failures and sim.engine.aborted
    assert "forced" in sim.result()["last_error"]


def _contact_speed_ratio(sim: KickSimulation, speed: float, offset: float) -> tuple[float, float]:
    """(foot speed at the first contact / planned impact speed, ball speed / requested) with the physical
    ball ``offset`` [m] farther along the kick than the planned one (0, 0 when the ball is missed)."""
    req = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(speed, 0.0, 0.0), foot="right")
    sim.ball_offset = np.array([offset, 0.0, 0.0])
    sim.reset(req)
    while not sim.done:
        sim.apply(sim.baseline())
    res = sim.result()
    if res["impact_velocity"] is None:
        return 0.0, 0.0
    foot = np.linalg.norm(res["impact_velocity"][:2]) / np.linalg.norm(sim.plan.target_velocity)
    return float(foot), res["ball_speed_mps"] / speed


@pytest.mark.slow
def test_strike_window_makes_the_kick_robust_to_the_ball_position(sim):
    """A ball 1 cm closer or farther than perceived is still met at the planned foot speed (MuJoCo's
    measured sole velocity at the first contact), and leaves within the benchmark's 20 %. Without the
    window the same kicks meet it accelerating or braking (a 0.4 m/s kick even misses the farther ball)."""
    from dataclasses import replace

    from nao_kick_env.config import RunnerConfig

    for speed in (0.4, 0.8):
        for offset in (-0.01, 0.0, 0.01):
            foot, ball = _contact_speed_ratio(sim, speed, offset)
            assert foot == pytest.approx(1.0, abs=0.1) and ball == pytest.approx(1.0, abs=0.2), (speed, offset)
    cfg = RunnerConfig()
    bare = KickSimulation(replace(cfg, planner=replace(cfg.planner, strike_window=0.0, follow_through=0.0)))
    worst = min(_contact_speed_ratio(bare, speed, offset)[0] for speed in (0.4, 0.8) for offset in (0.0, 0.01))
    assert worst < 0.6


@pytest.mark.parametrize("blend", [None, 1.0])
def test_no_ringing_at_two_ticks_of_latency(blend):
    """At 20 ms of actuation latency (two whole ticks) the kick runs without a QP failure.

    On the measured state alone (``measured_blend`` 1) servo targets close a loop through the servo
    stiffness that a latency of whole ticks makes neutral; with ideal position servos the light links rang
    with a period of three ticks until the one-tick velocity bound was infeasible. The DC motors' back-EMF
    damps it: neither the blended (default) nor the measured-state targets fail.
    """
    from dataclasses import replace

    from nao_kick_env.config import RunnerConfig

    cfg = RunnerConfig()
    if blend is not None:
        cfg = replace(cfg, controller=replace(cfg.controller, measured_blend=blend, measured_blend_support=blend))
    sim = KickSimulation(cfg)
    sim.latency = 0.020  # two whole ticks
    res, _ = run_kick(KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.6, 0.0, 0.0), foot="right"), sim=sim)
    assert res["qp_failures"] == 0
    assert not res["fell"] and res["ball_touched"]


def test_the_feet_keep_the_planned_margin_in_mujoco(monkeypatch):
    """A kick across the body planned to pass the support foot at the outlines' margin (``foot_margin``):
    MuJoCo's collision shapes of the feet (box and toe cylinder each) stay that far apart, less 1 mm of
    tracking, at every timestep of the kick."""
    import mujoco

    request = KickRequest(ball=[0.2221, -0.0123, 0.05], velocity=[0.3797, 0.0986, 0.0], foot="right")
    sim = KickSimulation()  # not the module's: a test before may leave its ball offset
    m, d, margin = sim.model, sim.data, sim.engine.planner_config.foot_margin
    geoms = {g: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g) for g in ("l_foot", "l_toe", "r_foot", "r_toe")}
    closest = [np.inf]
    on_timestep = sim.metrics.on_timestep

    def measured(s):
        on_timestep(s)
        for kick in ("r_foot", "r_toe"):
            for support in ("l_foot", "l_toe"):
                gap = mujoco.mj_geomDistance(m, d, geoms[kick], geoms[support], 0.05, None)
                closest[0] = min(closest[0], gap)

    monkeypatch.setattr(sim.metrics, "on_timestep", measured)
    res, _ = run_kick(request, sim=sim)
    assert margin - 1e-9 <= sim.plan.min_foot_gap_m <= margin + 1e-3  # the plan passes at the margin
    assert not res["fell"] and res["ball_touched"]
    assert closest[0] >= margin - 1e-3, closest[0]
