"""The step before a kick: the step's constraints at every sample, the stance it leaves, and the kick after it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from test_planner import ANKLE, MARGIN, R_MAX, THIGH, TIBIA, assert_joint_rates_within_no_load, outline_points

from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import (
    InfeasibleRequest,
    InvalidRequest,
    KickPlan,
    KickRequest,
    PlannerConfig,
    StepConfig,
    StepKick,
    plan_kick,
    plan_stance_kick,
    plan_step,
    plan_step_kick,
    stance_hips,
)
from nao_kick.planner.step import check

CFG = PlannerConfig(step=StepConfig(enabled=True))
ONE_STEP = PlannerConfig(step=StepConfig(enabled=True, walk_up=False))
NO_STEP = PlannerConfig(step=StepConfig(enabled=False))
SOLES = {"left": np.array([0.0, 0.05, 0.0]), "right": np.array([0.0, -0.05, 0.0])}
HIPS = {"left": np.array([0.0, 0.05, 0.232]), "right": np.array([0.0, -0.05, 0.232])}  # standing stance
DT, K_LIFT = 0.01, 8


def moved_hip(foot: str, support_sole: np.ndarray, drop: float, shift: float) -> np.ndarray:
    """The moving leg's hip: the standing stance's, carried by the support sole's displacement, lowered and
    moved ``shift`` towards the support foot (recomputed here from the stance's numbers)."""
    other = "right" if foot == "left" else "left"
    towards = -1.0 if foot == "left" else 1.0
    d = support_sole - SOLES[other]
    return HIPS[foot] + np.array([d[0], d[1] + towards * shift, -drop])


def kick_request(x: float, y: float, deg: float, speed: float, foot: str = "auto") -> KickRequest:
    a = np.radians(deg)
    return KickRequest(ball=[x, y, BALL_RADIUS], velocity=[speed * np.cos(a), speed * np.sin(a), 0.0], foot=foot)


def test_stance_hips_carry_the_standing_hips_with_the_support_sole():
    """In the standing stance the hips are the configured ones; a stepped support sole carries both hips
    with it, ``drop`` lowers them and ``shift`` moves them towards the support foot."""
    for foot, other in (("left", "right"), ("right", "left")):
        moving, support = stance_hips(CFG, foot, SOLES[other])
        np.testing.assert_allclose(moving, HIPS[foot], atol=1e-12)
        np.testing.assert_allclose(support, HIPS[other], atol=1e-12)
        sole = SOLES[other] + np.array([0.04, -0.03, 0.0])
        moving, support = stance_hips(CFG, foot, sole, 0.02, 0.055)
        np.testing.assert_allclose(moving, moved_hip(foot, sole, 0.02, 0.055), atol=1e-12)
        np.testing.assert_allclose(support - moving, HIPS[other] - HIPS[foot], atol=1e-12)


@pytest.mark.parametrize("foot", ["left", "right"])
@pytest.mark.parametrize(("dx", "out"), [(0.06, 0.0), (0.0, 0.04), (-0.04, 0.0), (0.04, 0.02)])
def test_step_meets_every_constraint_at_every_sample(foot, dx, out):
    """Recomputed from the sampled arrays apart from the planner: the double integrator, rest at both ends,
    floor and clearance, the vertical windows, the step's acceleration bound, the feet's outlines (points 1 mm
    apart) at least the margin apart, the ball's disc not entered, the reach from the hip the stance puts
    over the standing foot, the motors' speeds, and the CoM height from lift-off on."""
    side = 1.0 if foot == "left" else -1.0
    standing = "right" if foot == "left" else "left"
    start, support = SOLES[foot], SOLES[standing]
    target = start + np.array([dx, side * out, 0.0])
    ball = np.array([0.22, 0.0, BALL_RADIUS])
    plan = plan_step(CFG, foot, start, target, support, np.array([0.0, 0.0, 0.26]), ball)
    x, v, a = plan.position, plan.velocity, plan.acceleration
    xr, vr = x.copy(), v.copy()
    for k in range(len(x) - 1):
        xr[k + 1] = xr[k] + vr[k] * DT + 0.5 * a[k] * DT**2
        vr[k + 1] = vr[k] + a[k] * DT
    np.testing.assert_allclose(xr, x, atol=1e-9)
    np.testing.assert_allclose(vr, v, atol=1e-9)
    il, it = plan.lift_index, plan.touchdown_index
    np.testing.assert_allclose(x[: il + 1], np.broadcast_to(start, (il + 1, 3)), atol=1e-6)
    np.testing.assert_allclose(x[it:], np.broadcast_to(target, (len(x) - it, 3)), atol=1e-6)
    np.testing.assert_allclose(v[: il + 1], 0.0, atol=1e-6)
    np.testing.assert_allclose(v[it:], 0.0, atol=1e-6)
    assert x[:, 2].min() >= -1e-6 and x[il + K_LIFT : it - K_LIFT + 1, 2].min() >= 0.005 - 1e-6
    np.testing.assert_allclose(a[il : il + K_LIFT, :2], 0.0, atol=1e-6)
    np.testing.assert_allclose(a[it - K_LIFT : it, :2], 0.0, atol=1e-6)
    assert np.abs(a).max() <= 4.0 + 1e-6  # the step's acceleration bound
    moving, standing_pts = outline_points(side), outline_points(-side)
    for k in range(len(x)):
        gap = np.linalg.norm((moving + x[k, :2])[:, None] - (standing_pts + support[:2])[None], axis=2).min()
        assert gap >= MARGIN - 1e-6, (k, gap)
        assert np.linalg.norm(moving + x[k, :2] - ball[:2], axis=1).min() >= BALL_RADIUS - 1e-4, k
    hip = moved_hip(foot, support, 0.02, 0.055)
    np.testing.assert_allclose(plan.hip_position, hip, atol=1e-12)
    assert np.linalg.norm(x + [0.0, 0.0, ANKLE] - hip, axis=1).max() <= R_MAX + 1e-6
    assert np.linalg.norm(x + [0.0, 0.0, ANKLE] - hip, axis=1).max() < THIGH + TIBIA
    assert_joint_rates_within_no_load(plan)
    assert np.ptp(plan.com_position[il:, 2]) < 1e-12
    assert plan.com_position[-1, 2] == pytest.approx(0.26 - 0.02)
    np.testing.assert_allclose(plan.com_position[-1, :2], 0.5 * (target - start)[:2], atol=1e-12)
    assert check(plan) == []


def test_check_finds_a_broken_step():
    """A step moved into the standing foot, or not ending at its target, fails the check."""
    plan = plan_step(CFG, "left", SOLES["left"], SOLES["left"] + [0.04, 0.0, 0.0], SOLES["right"], [0.0, 0.0, 0.26])
    inside = dataclasses.replace(plan, position=plan.position - [0.0, 0.08, 0.0])
    assert any("outlines" in m for m in check(inside))
    elsewhere = dataclasses.replace(plan, target_position=plan.target_position + [0.01, 0.0, 0.0])
    assert any("target" in m for m in check(elsewhere))


def test_step_refuses_by_name():
    """A target on the standing foot, out of reach, or on the ball is refused naming the limit."""
    start, support, com = SOLES["left"], SOLES["right"], [0.0, 0.0, 0.26]
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step(CFG, "left", start, support + [0.0, 0.03, 0.0], support, com)
    assert exc.value.limit == "support_foot_clearance"
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step(CFG, "left", start, start + [0.15, 0.0, 0.0], support, com)
    assert exc.value.limit == "reach"
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step(CFG, "left", start, start + [0.04, 0.0, 0.0], support, com, np.array([0.06, 0.05, BALL_RADIUS]))
    assert exc.value.limit == "ball_under_step"


def test_a_kick_the_stance_can_make_takes_no_step():
    """A request the stance can make (within the preferred joint speeds) is planned as without steps, to the
    sample."""
    request = kick_request(0.2, -0.055, 0.0, 0.8)
    got, ref = plan_step_kick(request, CFG), plan_stance_kick(request, CFG)
    assert isinstance(got, KickPlan)
    np.testing.assert_array_equal(got.position, ref.position)


def test_step_kicks_cover_much_of_what_the_stance_refuses():
    """Over 60 uniform workspace draws, a step makes at least a third of the requests feasible that the stance
    refuses; every step-kick's kick starts from the stance the step leaves, with the hip that stance puts over
    the support foot and the CoM where the step leaves it, and both plans meet their constraints."""
    rng = np.random.default_rng(7)
    refused = stepped = 0
    for _ in range(60):
        x, y = rng.uniform(0.17, 0.26), rng.uniform(-0.1, 0.1)
        request = kick_request(x, y, rng.uniform(-90, 90), rng.uniform(0.3, 1))
        try:
            plan_kick(request)
            continue
        except InfeasibleRequest:
            refused += 1
        try:
            found = plan_step_kick(request, ONE_STEP)
        except InfeasibleRequest as exc:
            assert "no step of the support foot" in str(exc) and "walk-up" not in str(exc)
            continue
        assert isinstance(found, StepKick) and found.walk == () and found.steps == 1
        stepped += 1
        step, kick = found.step, found.kick
        assert step.swing_foot == kick.support_foot
        np.testing.assert_allclose(kick.support_position, step.target_position, atol=1e-12)
        np.testing.assert_allclose(kick.start_position, SOLES[kick.kick_foot], atol=1e-12)
        np.testing.assert_allclose(kick.hip_position, moved_hip(kick.kick_foot, step.target_position, 0.02, 0.055))
        np.testing.assert_allclose(kick.com_position[0], step.com_position[-1], atol=1e-9)
        side = 1.0 if kick.kick_foot == "left" else -1.0
        out = side * (SOLES[step.swing_foot][1] - step.target_position[1])
        np.testing.assert_allclose(found.offset, [step.target_position[0], out], atol=1e-12)
        assert check(step) == []
    assert refused >= 30 and stepped >= refused / 3, (refused, stepped)


def test_step_kicks_are_on_by_default():
    """With ``step.enabled`` (the default) a kick the stance cannot make steps first; without it the stance's
    refusal stands, as it does for ``plan_kick`` (the standing stance alone)."""
    request = kick_request(0.24, 0.07, 33.0, 0.7)
    with pytest.raises(InfeasibleRequest):
        plan_kick(request)
    with pytest.raises(InfeasibleRequest):
        plan_step_kick(request, NO_STEP)
    assert isinstance(plan_step_kick(request), StepKick)


@pytest.mark.parametrize(
    ("field", "value", "error"),
    [
        ("grid", 0.0, InvalidRequest),
        ("forward_range", (0.1, -0.1), InvalidRequest),
        ("enabled", 1, TypeError),
        ("lower", 0.2, InvalidRequest),
        ("a_max", (4.0, -1.0, 4.0), InvalidRequest),
        ("dwell_time", -0.1, InvalidRequest),
        ("walk_up", "yes", TypeError),
        ("walk_outward_range", (0.0, 0.3), InvalidRequest),
        ("walk_pairs", 0, InvalidRequest),
        ("walk_dwell_time", -0.1, InvalidRequest),
    ],
)
def test_step_config_is_validated(field, value, error):
    with pytest.raises(error, match=f"StepConfig.{field}"):
        StepConfig(**{field: value})


def test_a_kick_after_a_step_dwells_over_its_support_foot():
    """The kick after a step lifts off ``step.dwell_time`` after its weight shift ends, its CoM reference at rest
    over the support foot (the configured CoM offset from the sole point) and its foot at rest all that time;
    the stance's kick lifts off as its shift ends. A negative dwell is refused by name."""
    ns, nd = round(CFG.shift_time / DT), round(CFG.step.dwell_time / DT)
    kick = plan_step_kick(kick_request(0.24, 0.07, 33.0, 0.7), CFG).kick
    assert nd > 0 and kick.lift_index == ns + nd
    held = slice(ns, kick.lift_index + 1)
    offset = CFG.com_offset_left if kick.support_foot == "left" else CFG.com_offset_right
    np.testing.assert_allclose(kick.com_position[held, :2], np.tile(kick.support_position[:2] + offset, (nd + 1, 1)))
    assert np.all(kick.com_velocity[held] == 0.0) and np.all(kick.com_acceleration[held] == 0.0)
    assert np.all(kick.position[: kick.lift_index + 1] == kick.start_position)
    assert plan_kick(kick_request(0.2, -0.055, 0.0, 1.0)).lift_index == ns
    with pytest.raises(InvalidRequest, match="PlannerConfig.dwell_time"):
        PlannerConfig(dwell_time=-0.1)


def test_a_kick_after_a_step_in_mujoco():
    """A ball the stance cannot reach (24 cm ahead, 7 cm left, 33 deg to the left at 0.7 m/s): in MuJoCo the
    support foot steps, lands within 5 mm of its target without a fall, and the kick planned from the stance
    measured then sends the ball as asked (within 5 deg and 10 %) without a fall or a QP failure."""
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import run_kick

    result, sim = run_kick(kick_request(0.24, 0.07, 33.0, 0.7), RunnerConfig(planner=CFG))
    step = result["step"]
    assert step is not None and not step["fell"] and step["replanned"], step
    assert step["landing_error_m"] < 0.005
    assert not result["fell"] and result["qp_failures"] == 0
    assert result["direction_error_deg"] < 5.0
    assert abs(result["ball_speed_mps"] / 0.7 - 1.0) < 0.10
    support = sim.to_kick(sim.sole_position(step["swing_foot"]))
    assert np.hypot(*(support - step["target_position"])[:2]) < 0.006


def test_cli_plan_reports_the_step(capsys):
    """``nao-kick plan --json``: ``step`` is null for a kick the stance can make; for one it cannot
    (refused with ``--no-step``), the step (which foot, where it lands, why the stance alone refused) and the
    kick from the stance it leaves."""
    import json

    from nao_kick_cli.cli import main

    assert main(["plan", "--ball", "0.2", "-0.055", "0.05", "--velocity", "0.8", "0", "0", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["step"] is None
    velocity = [f"{0.7 * np.cos(np.radians(33)):.4f}", f"{0.7 * np.sin(np.radians(33)):.4f}", "0"]
    assert main(["plan", "--ball", "0.24", "0.07", "0.05", "--velocity", *velocity, "--no-step", "--json"]) == 3
    assert json.loads(capsys.readouterr().out)["feasible"] is False
    assert main(["plan", "--ball", "0.24", "0.07", "0.05", "--velocity", *velocity, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    step = out["step"]
    assert step["swing_foot"] != out["kick_foot"] and "[" in step["direct_refusal"]
    np.testing.assert_allclose(out["support_position"], step["target_position"], atol=1e-12)
    moved = np.subtract(step["target_position"], step["start_position"])
    side = 1.0 if out["kick_foot"] == "left" else -1.0
    np.testing.assert_allclose([moved[0], -side * moved[1]], step["offset_m"], atol=1e-12)
