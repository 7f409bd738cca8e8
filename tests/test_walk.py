"""The walk-up before a kick: both feet step by one displacement, at every sample apart, and the kick after it."""

from __future__ import annotations

import numpy as np
import pytest
from test_planner import ANKLE, MARGIN, R_MAX, outline_points
from test_step import kick_request, moved_hip

from nao_kick.planner import (
    InfeasibleRequest,
    InvalidRequest,
    PlannerConfig,
    StepConfig,
    StepKick,
    plan_step,
    plan_step_kick,
    verify,
)
from nao_kick.planner.step import check
from nao_kick.planner.walk import displacements

CFG = PlannerConfig()
ONE_STEP = PlannerConfig(step=StepConfig(walk_up=False))
SOLES = {"left": np.array([0.0, 0.05, 0.0]), "right": np.array([0.0, -0.05, 0.0])}
#: A ball 20 cm ahead, 4 cm left, to be kicked 70.6 deg to the right: neither the stance nor one step can.
WALK = (0.203, 0.039, -70.57, 0.468)
#: A ball 17 cm ahead, 8 cm right, to be kicked 70.4 deg to the left: a walk-up in two pairs of steps.
WALK_FAR = (0.172, -0.083, 70.42, 0.624)
#: A ball 22 cm ahead, 10 cm left, to be kicked 88.8 deg to the right: no walk-up of two pairs of steps can.
WALK_FARTHER = (0.219, 0.099, -88.81, 0.570)
TWO_PAIRS = PlannerConfig(step=StepConfig(walk_pairs=2))


def _outline_gap(a: np.ndarray, side_a: float, b: np.ndarray, side_b: float) -> float:
    """Smallest distance [m] between two feet's outline points at sole points ``a`` and ``b`` (plan view)."""
    pa, pb = outline_points(side_a) + a[:2], outline_points(side_b) + b[:2]
    return float(np.min(np.linalg.norm(pa[:, None, :] - pb[None, :, :], axis=2)))


@pytest.mark.parametrize(
    ("request_", "pairs"), [(WALK, 1), (WALK_FAR, 2), (WALK_FARTHER, 3)], ids=["one-pair", "two-pairs", "three-pairs"]
)
def test_a_walk_up_moves_both_feet_by_one_displacement(request_, pairs):
    """A kick that the stance and every step of the support foot refuse: both feet step, in turn, by the same
    displacement (in equal shares for two pairs of steps), each around the other foot where it stands, the CoM
    lowered once; the kick starts from the standing stance so moved, with the hip that stance puts over the
    support foot, and every sample of every step keeps the feet's outlines apart (checked on the outlines'
    points)."""
    request = kick_request(*request_)
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step_kick(request, ONE_STEP)
    assert "walk-up" not in str(exc.value)
    found = plan_step_kick(request, CFG)
    assert isinstance(found, StepKick) and len(found.walk) == 2 * pairs - 1 and found.steps == 2 * pairs
    steps, kick = (found.step, *found.walk), found.kick
    move = kick.start_position - SOLES[kick.kick_foot]
    assert np.linalg.norm(move) > 0.01 and move[2] == 0.0
    np.testing.assert_allclose(kick.support_position, SOLES[kick.support_foot] + move, atol=1e-12)
    hip = moved_hip(kick.kick_foot, kick.support_position, 0.02, 0.055)
    np.testing.assert_allclose(kick.hip_position, hip, atol=1e-12)
    side = 1.0 if kick.kick_foot == "left" else -1.0
    np.testing.assert_allclose(found.offset, [move[0], -side * move[1]], atol=1e-12)
    soles = dict(SOLES)
    lowered = CFG.com_height - CFG.step.lower
    for i, step in enumerate(steps):
        assert step.swing_foot != steps[i - 1].swing_foot or i == 0
        other = "right" if step.swing_foot == "left" else "left"
        np.testing.assert_allclose(step.start_position, soles[step.swing_foot], atol=1e-12)
        np.testing.assert_allclose(step.support_position, soles[other], atol=1e-12)
        np.testing.assert_allclose(step.target_position - step.start_position, move / pairs, atol=1e-12)
        soles[step.swing_foot] = step.target_position
        np.testing.assert_allclose(step.com_position[step.lift_index :, 2], lowered, atol=1e-12)
        # the CoM holds over the standing foot for walk_dwell_time before lift-off, the foot at rest
        ns, nd = round(CFG.shift_time / 0.01), round(CFG.step.walk_dwell_time / 0.01)
        assert nd > 0 and step.lift_index == ns + nd and step.support[ns] == "double"
        assert np.all(step.com_position[ns : step.lift_index + 1] == step.com_position[ns])
        assert np.all(step.position[: step.lift_index + 1] == step.start_position)
        if i:
            np.testing.assert_allclose(step.com_position[0], steps[i - 1].com_position[-1], atol=1e-12)
        assert check(step) == []
        s_move = 1.0 if step.swing_foot == "left" else -1.0
        gaps = [_outline_gap(p, s_move, step.support_position, -s_move) for p in step.position[step.lift_index :: 3]]
        assert min(gaps) >= MARGIN - 2e-3, min(gaps)  # the outline points are 1 mm apart
    np.testing.assert_allclose(kick.com_position[0], steps[-1].com_position[-1], atol=1e-9)
    json = found.to_json_dict()
    assert [s["swing_foot"] for s in json["walk_steps"]] == [s.swing_foot for s in found.walk]


def test_a_third_pair_only_where_two_cannot():
    """A walk-up in three pairs of steps comes after every search in fewer has failed: the requests that one or two
    pairs make are planned to the last bit as with two pairs at most, and the one that needs three is refused
    with two."""
    for request_ in (WALK, WALK_FAR):
        request = kick_request(*request_)
        a, b = plan_step_kick(request, CFG), plan_step_kick(request, TWO_PAIRS)
        assert len(a.walk) == len(b.walk) and a.kick.foot_choice == b.kick.foot_choice
        for x, y in zip((a.step, *a.walk, a.kick), (b.step, *b.walk, b.kick), strict=True):
            assert np.array_equal(x.position, y.position) and np.array_equal(x.com_position, y.com_position)
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step_kick(kick_request(*WALK_FARTHER), TWO_PAIRS)
    assert "walk-up" in str(exc.value)
    found = plan_step_kick(kick_request(*WALK_FARTHER), CFG)
    assert "in more than 2 pairs" in found.kick.foot_choice


def test_walk_pairs_first_is_at_most_walk_pairs():
    with pytest.raises(InvalidRequest, match="walk_pairs_first"):
        StepConfig(walk_pairs=2, walk_pairs_first=3)
    with pytest.raises(InvalidRequest, match="walk_pairs_first"):
        StepConfig(walk_pairs_first=0)


def test_a_request_no_walk_up_can_make_names_it():
    """A side kick far beyond the legs' reach: refused, the message naming the stance's limit, the steps of the
    support foot and the walk-ups tried."""
    with pytest.raises(InfeasibleRequest) as exc:
        plan_step_kick(kick_request(0.26, -0.10, 90.0, 1.0), CFG)
    assert exc.value.limit in ("reach", "support_foot_clearance") and "walk-up" in str(exc.value)


def test_walk_up_displacements_are_the_grid_shortest_first():
    """Every displacement of the configured ranges on the grid, (0, 0) left out, in order of length."""
    moves = displacements(CFG)
    sc = CFG.step
    assert len(moves) == 9 * 13 - 1
    lengths = np.hypot(moves[:, 0], moves[:, 1])
    assert np.all(np.diff(lengths) >= -1e-12) and lengths[0] > 0
    assert moves[:, 0].min() == pytest.approx(sc.forward_range[0]) and moves[:, 0].max() == pytest.approx(0.10)
    assert moves[:, 1].min() == pytest.approx(-0.12) and moves[:, 1].max() == pytest.approx(0.12)


def test_a_step_lowers_the_com_by_what_it_is_told():
    """``plan_step(lower=0)`` keeps the CoM at its start height; a negative ``lower`` or ``dwell`` is refused by
    name."""
    com = np.array([0.0, 0.0, 0.2])
    step = plan_step(CFG, "left", SOLES["left"], SOLES["left"] + [0.02, 0.0, 0.0], SOLES["right"], com, lower=0.0)
    np.testing.assert_allclose(step.com_position[:, 2], 0.2, atol=1e-12)
    with pytest.raises(InvalidRequest, match="lower"):
        plan_step(CFG, "left", SOLES["left"], SOLES["left"] + [0.02, 0.0, 0.0], SOLES["right"], com, lower=-0.01)
    with pytest.raises(InvalidRequest, match="dwell"):
        plan_step(CFG, "left", SOLES["left"], SOLES["left"] + [0.02, 0.0, 0.0], SOLES["right"], com, dwell=-0.1)


@pytest.mark.parametrize(("request_", "steps"), [(WALK, 2), (WALK_FAR, 4)], ids=["two-steps", "four-steps"])
def test_a_walk_up_kick_in_mujoco(request_, steps):
    """In MuJoCo the feet step, each landing within 6 mm of its target, without a fall (each foot still within
    6 mm of where it stepped last when the kick is over); the kick planned from the stance measured then sends
    the ball as asked (within 5 deg and 12 %) without a fall or a QP failure."""
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import run_kick

    result, sim = run_kick(kick_request(*request_), RunnerConfig(planner=CFG))
    step = result["step"]
    assert step is not None and len(step["walk_steps"]) == steps - 1 and not step["fell"], step
    assert step["landing_error_m"] < 0.006
    last = {s["swing_foot"]: s for s in (step, *step["walk_steps"])}  # where each foot stepped last
    for s in last.values():
        landed = sim.to_kick(sim.sole_position(s["swing_foot"]))
        assert np.hypot(*(landed - s["target_position"])[:2]) < 0.006
    assert not result["fell"] and result["qp_failures"] == 0
    assert result["direction_error_deg"] < 5.0
    assert abs(result["ball_speed_mps"] / request_[3] - 1.0) < 0.12


def test_every_walk_up_over_the_workspace_moves_the_stance_and_keeps_the_feet_apart():
    """Over 40 uniform workspace draws (foot auto): every walk-up's steps alternate feet, each from where its
    foot stands around the other foot where it stands, together moving both feet by the same displacement, and
    meet their constraints at every sample; the kick after them stays within the leg's reach of its hip at
    every sample (recomputed) and passes the planner's verification. At least five draws walk up."""
    rng = np.random.default_rng(11)
    walked = 0
    for _ in range(40):
        x, y = rng.uniform(0.17, 0.26), rng.uniform(-0.10, 0.10)
        try:
            found = plan_step_kick(kick_request(x, y, rng.uniform(-90, 90), rng.uniform(0.3, 1.0)), CFG)
        except InfeasibleRequest:
            continue
        if not (isinstance(found, StepKick) and found.walk):
            continue
        walked += 1
        steps = (found.step, *found.walk)
        assert all(a.swing_foot != b.swing_foot for a, b in zip(steps, steps[1:], strict=False))
        soles = dict(SOLES)
        for step in steps:
            other = "right" if step.swing_foot == "left" else "left"
            np.testing.assert_allclose(step.start_position, soles[step.swing_foot], atol=1e-12)
            np.testing.assert_allclose(step.support_position, soles[other], atol=1e-12)
            assert check(step) == []
            soles[step.swing_foot] = step.target_position
        np.testing.assert_allclose(soles["left"] - SOLES["left"], soles["right"] - SOLES["right"], atol=1e-12)
        kick = found.kick
        np.testing.assert_allclose(kick.start_position, soles[kick.kick_foot], atol=1e-12)
        reach = np.linalg.norm(kick.position + np.array([0.0, 0.0, ANKLE]) - kick.hip_position, axis=1)
        assert reach.max() <= R_MAX + 1e-6
        verify(kick)
    assert walked >= 5, walked
