"""The impact model: the gain table's lookup and validation, its calibration, and kicks across the body."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest

from nao_kick.outcome import requested_direction_deg
from nao_kick.planner import InfeasibleRequest, InvalidRequest, KickRequest, PlannerConfig, StepKick, plan_kick
from nao_kick.planner.impact import aim, direction_offset_deg, impact_gain
from nao_kick.planner.phases import prepare
from nao_kick.validate import config_from_dict

ROOT = Path(__file__).resolve().parents[1]
#: The calibration kicks (``benchmarks/coverage.py --samples 3000 --seed 1 --kick``, flat gain 1.26).
CALIBRATION = ROOT / "tests" / "golden" / "impact_calibration_kicks.json"
TABLE = PlannerConfig(
    ball_speed_gain=1.2,
    gain_angle_knots_deg=(-60.0, 0.0),
    gain_speed_knots_mps=(0.3, 1.0),
    gain_factors=((0.8, 0.9), (1.0, 1.1)),
    direction_offsets_deg=(0.0,) * 12,
)


def _velocity(angle_deg: float, speed: float, vz: float = 0.0) -> np.ndarray:
    a = np.radians(angle_deg)
    return np.array([speed * np.cos(a), speed * np.sin(a), vz])


@pytest.mark.parametrize(
    "side,angle,speed,expected",
    [
        (-1.0, 60.0, 0.3, 1.2 * 0.8),  # right foot, 60 deg to the left: outward -60, a knot
        (1.0, 0.0, 1.0, 1.2 * 1.1),  # straight, a knot
        (-1.0, 30.0, 0.65, 1.2 * 0.95),  # outward -30, midway in both: mean of the four corners
        (1.0, -30.0, 0.65, 1.2 * 0.95),  # the left foot mirrored
        (1.0, -80.0, 0.3, 1.2 * 0.8),  # beyond the angle knots: the end row
        (1.0, 40.0, 2.0, 1.2 * 1.1),  # beyond both: the end cell
        (-1.0, 15.0, 1.0, 1.2 * (0.9 + 0.75 * 0.2)),  # outward -15: 3/4 of the way to 0 at 1.0 m/s
    ],
)
def test_gain_is_the_table_interpolated_bilinearly(side, angle, speed, expected):
    assert impact_gain(TABLE, _velocity(angle, speed), side) == pytest.approx(expected, abs=1e-12)


def test_gain_ignores_the_vertical_velocity():
    assert impact_gain(TABLE, _velocity(20.0, 0.5, 0.2), -1.0) == impact_gain(TABLE, _velocity(20.0, 0.5), -1.0)


def test_the_plan_strikes_at_the_request_over_the_gain():
    """A right-foot kick across the body (45 deg left) at 0.8 m/s: the foot at impact is v / gain(-45, 0.8)."""
    v = _velocity(45.0, 0.8)
    plan = plan_kick(KickRequest(ball=[0.19, -0.03, 0.05], velocity=v, foot="right"), TABLE)
    f60, f0 = 0.8 + (0.5 / 0.7) * 0.1, 1.0 + (0.5 / 0.7) * 0.1  # the two rows at 0.8 m/s
    gain = 1.2 * (f60 + 0.25 * (f0 - f60))
    assert plan.impact_gain == pytest.approx(gain, abs=1e-12)
    np.testing.assert_allclose(plan.impact_velocity, v / gain, atol=1e-6)
    np.testing.assert_allclose(plan.kick_velocity, v, atol=1e-12)


def test_a_plan_without_strike_window_takes_the_no_window_factor():
    """Only the last of the window scales (none) applies ``gain_factor_no_window``."""
    from nao_kick.planner.phases import prepare

    cfg = dataclasses.replace(TABLE, gain_factor_no_window=0.9)
    request = KickRequest(ball=[0.19, -0.03, 0.05], velocity=_velocity(10.0, 0.5), foot="right")
    with_window = impact_gain(cfg, request.velocity, -1.0)
    assert prepare(request, cfg, 1.0).gain == pytest.approx(with_window, abs=1e-12)
    assert prepare(request, cfg, 0.5).gain == pytest.approx(with_window, abs=1e-12)
    assert prepare(request, cfg, 0.0).gain == pytest.approx(0.9 * with_window, abs=1e-12)
    np.testing.assert_allclose(prepare(request, cfg, 0.0).vel, np.asarray(request.velocity) / (0.9 * with_window))


def test_a_foot_too_fast_without_window_is_planned_without_the_factor():
    """Where the faster foot of ``gain_factor_no_window`` is beyond the limits, the kick is planned without a
    window at the table's gain (the ball then leaves slower than asked, rather than the request refused). At the
    full lateral acceleration and with the feet 10 mm apart (where this request has no room for the faster foot):
    within this slow request's own lateral bound no plan of it is feasible."""
    from nao_kick.planner import InfeasibleRequest
    from nao_kick.planner.kick import search_phases
    from nao_kick.planner.phases import prepare

    cfg = PlannerConfig(lateral_accel_min=PlannerConfig().a_max[1], foot_margin=0.010)
    request = KickRequest(ball=[0.1759, 0.0249, 0.05], velocity=_velocity(51.68, 0.4676), foot="right")
    with pytest.raises(InfeasibleRequest):
        search_phases(prepare(request, cfg, 0.0, True), [0])
    plan = plan_kick(request, cfg)
    assert plan.window_steps == (0, 0)
    assert plan.impact_gain == pytest.approx(impact_gain(cfg, request.velocity, -1.0), abs=1e-12)


@pytest.mark.parametrize(
    "fields,match",
    [
        ({"gain_angle_knots_deg": (0.0, -30.0, 10.0, 30.0)}, "gain_angle_knots_deg: .* strictly increasing"),
        ({"gain_angle_knots_deg": (-95.0, -30.0, 0.0, 30.0)}, "gain_angle_knots_deg: .* within"),
        ({"gain_speed_knots_mps": (-0.1, 1.0)}, "gain_speed_knots_mps: .* within"),
        ({"gain_speed_knots_mps": ()}, "gain_speed_knots_mps: needs at least one knot"),
        ({"gain_angle_knots_deg": (-60.0, float("nan"), 0.0, 30.0)}, "gain_angle_knots_deg: must be finite"),
        ({"gain_factors": ((1.0, 1.0),) * 3}, "gain_factors: must be 6 rows"),
        (
            {"gain_factors": ((1.0, 1.0),) * 3 + ((1.0,),) + ((1.0, 1.0),) * 2},
            r"gain_factors\[3\]: must have 2 elements",
        ),
        ({"gain_factors": ((1.0, 1.0),) * 3 + ((1.0, 0.0),) + ((1.0, 1.0),) * 2}, r"gain_factors\[3\]: must be > 0"),
        (
            {"gain_factors": ((1.0, 1.0),) * 3 + ((1.0, float("inf")),) + ((1.0, 1.0),) * 2},
            r"gain_factors\[3\]: must be finite",
        ),
        ({"ball_speed_gain": 0.0}, "ball_speed_gain:"),
        ({"gain_factor_no_window": 0.0}, "gain_factor_no_window:"),
    ],
)
def test_bad_tables_are_refused(fields, match):
    with pytest.raises(InvalidRequest, match=f"PlannerConfig.{match}"):
        PlannerConfig(**fields)


def test_configs_without_the_table_load_with_the_calibrated_one():
    """A run directory's planner config that sets only ``ball_speed_gain`` loads with the calibrated table."""
    assert config_from_dict(PlannerConfig, {"ball_speed_gain": 1.26}) == PlannerConfig()
    data = json.loads(json.dumps(dataclasses.asdict(PlannerConfig())))  # lists of lists, as in config.json
    assert config_from_dict(PlannerConfig, data) == PlannerConfig()


def test_the_default_table_is_the_calibration():
    """Fitting the stored calibration kicks (MuJoCo, seed 1) on the default knots gives the default tables."""
    from studies.impact_tables import fit, kicks

    fitted = fit(kicks([CALIBRATION]), PlannerConfig())
    assert fitted["gain_factors"] == PlannerConfig().gain_factors
    assert fitted["gain_factor_no_window"] == PlannerConfig().gain_factor_no_window
    assert fitted["direction_offsets_deg"] == PlannerConfig().direction_offsets_deg


def test_a_fit_holds_the_columns_it_is_told_to():
    """Fitting a faster column with the first two held: those are the configuration's (here not the calibration),
    and a knot no stored kick reaches (1.5 m/s: every kick is at most 1.0) takes the table's scale."""
    from studies.impact_tables import fit, kicks

    cfg = dataclasses.replace(
        PlannerConfig(), gain_speed_knots_mps=(0.3, 1.0, 1.5), gain_factors=((0.5, 0.6, 2.0),) * 6
    )
    fitted = fit(kicks([CALIBRATION]), cfg, held=2)
    assert fitted["gain_factors"] == ((0.5, 0.6, 1.0),) * 6
    assert fit(kicks([CALIBRATION]), cfg)["gain_factors"][3][:2] == PlannerConfig().gain_factors[3]


@pytest.mark.parametrize(
    "ball,angle,speed,window",
    [
        ((0.184, -0.036), 44.5, 0.84, True),  # across the body: the leg lags its plan
        ((0.216, -0.077), -20.4, 0.58, False),  # outward, no room for a strike window
    ],
)
def test_kicks_that_left_slow_leave_at_the_requested_speed(ball, angle, speed, window):
    """Right-foot kicks that leave slow with one gain for every kick (MuJoCo): 44.5 deg across the body, and
    one planned from the stance without a strike window. With the calibrated model the first leaves within 4 %
    of the request (7 % slow with one gain); the second at less than half its error with one gain (14 % slow →
    6 %: ``gain_factor_no_window`` is the median over all of the workspace's kicks without a window). Planned with
    the feet 10 mm apart, where the second has no room for a window (with 5 mm it has)."""
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import KickSimulation, run_kick

    request = KickRequest(ball=[*ball, 0.05], velocity=_velocity(angle, speed), foot="right")
    base = PlannerConfig(foot_margin=0.010)
    flat = dataclasses.replace(base, gain_factors=((1.0, 1.0),) * 6, gain_factor_no_window=1.0)
    ratio = {}
    for name, planner in (("one gain", flat), ("calibrated", base)):
        result, sim = run_kick(request, sim=KickSimulation(RunnerConfig(planner=planner)))
        assert (sim.plan.window_steps[0] > 0) == window
        outcome = sim.metrics.outcome(sim)
        assert outcome.touched and not outcome.fell
        ratio[name] = outcome.ball_speed / speed
    assert ratio["one gain"] < 0.95
    if window:
        assert abs(ratio["calibrated"] - 1.0) <= 0.04
    else:  # the no-window factor is the median over the workspace's kicks without one, most after a walk-up
        assert abs(ratio["calibrated"] - 1.0) <= 0.5 * abs(ratio["one gain"] - 1.0)


DIRECTED = PlannerConfig(direction_angle_knots_deg=(-60.0, 0.0, 60.0), direction_offsets_deg=(3.0, 1.0, -2.0))


@pytest.mark.parametrize(
    "side,angle,expected",
    [
        (1.0, 0.0, 1.0),  # straight: the middle knot
        (1.0, -30.0, 2.0),  # left foot 30 deg to the right: outward -30, midway
        (-1.0, 30.0, 2.0),  # the right foot mirrored
        (-1.0, -45.0, 1.0 - 0.75 * 3.0),  # right foot 45 deg to the right: outward +45
        (1.0, -80.0, 3.0),  # beyond the end knots: constant
        (1.0, 90.0, -2.0),
    ],
)
def test_direction_offset_is_the_table_interpolated(side, angle, expected):
    assert direction_offset_deg(DIRECTED, _velocity(angle, 0.6), side) == pytest.approx(expected, abs=1e-12)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_aim_turns_the_request_towards_the_inner_side(side):
    """Straight ahead with a 1 deg offset: the left foot aims 1 deg to the right, the right foot 1 deg to the left;
    the speed and the vertical part stay."""
    v = _velocity(0.0, 0.7, 0.05)
    aimed = aim(DIRECTED, v, side)
    assert np.degrees(np.arctan2(aimed[1], aimed[0])) == pytest.approx(-side * 1.0, abs=1e-12)
    assert np.hypot(*aimed[:2]) == pytest.approx(0.7, abs=1e-12) and aimed[2] == 0.05
    np.testing.assert_array_equal(aim(PlannerConfig(direction_offsets_deg=(0.0,) * 12), v, side), v)


def test_the_plan_strikes_along_the_aimed_direction_and_keeps_the_request():
    """A right-foot kick 45 deg across the body: outward -45, offset 2.5 deg, the foot strikes along 47.5 deg; the
    plan's requested velocity (which the outcome is measured against) is the request's."""
    v = _velocity(45.0, 0.8)
    plan = plan_kick(KickRequest(ball=[0.19, -0.03, 0.05], velocity=v, foot="right"), DIRECTED)
    heading = np.degrees(np.arctan2(plan.impact_velocity[1], plan.impact_velocity[0]))
    assert heading == pytest.approx(47.5, abs=1e-5)
    assert np.degrees(np.arctan2(plan.kick_direction[1], plan.kick_direction[0])) == pytest.approx(47.5, abs=1e-9)
    np.testing.assert_allclose(plan.kick_velocity, v, atol=1e-12)
    assert requested_direction_deg(plan.kick_velocity) == pytest.approx(45.0, abs=1e-9)


def test_the_direction_limit_is_the_requests():
    """A 90 deg request whose aim turns past 90 deg is not refused for its direction; 90.5 deg is."""
    cfg = PlannerConfig(direction_angle_knots_deg=(0.0,), direction_offsets_deg=(-3.0,))  # the aim turns outward
    request = KickRequest(ball=[0.2, 0.1, 0.05], velocity=_velocity(90.0, 0.5), foot="left")
    try:
        prepare(request, cfg)
    except InfeasibleRequest as exc:
        assert exc.limit != "max_kick_angle_deg"
    with pytest.raises(InfeasibleRequest) as refused:
        prepare(dataclasses.replace(request, velocity=_velocity(90.5, 0.5)), cfg)
    assert refused.value.limit == "max_kick_angle_deg"


@pytest.mark.parametrize(
    "fields,match",
    [
        ({"direction_offsets_deg": (1.0, 2.0)}, "direction_offsets_deg"),
        ({"direction_offsets_deg": (20.0,) + (0.0,) * 11}, "direction_offsets_deg: .* within"),
        ({"direction_angle_knots_deg": (0.0, -10.0), "direction_offsets_deg": (0.0, 0.0)}, "strictly increasing"),
    ],
)
def test_bad_direction_tables_are_refused(fields, match):
    with pytest.raises(InvalidRequest, match=match):
        PlannerConfig(**fields)


def test_a_kick_across_the_body_leaves_along_the_request_with_the_offsets():
    """A right-foot toe kick 27 deg across the body at 0.74 m/s (MuJoCo): aimed along the request it leaves about
    4 deg more outward; with the default offsets within 1.5 deg of the request."""
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import KickSimulation, run_kick

    request = KickRequest(ball=[0.2098, -0.0559, 0.05], velocity=_velocity(26.89, 0.741), foot="right")
    along = dataclasses.replace(PlannerConfig(), direction_offsets_deg=(0.0,) * 12)
    error = {}
    for name, planner in (("along the request", along), ("offsets", PlannerConfig())):
        _, sim = run_kick(request, sim=KickSimulation(RunnerConfig(planner=planner)))
        outcome = sim.metrics.outcome(sim)
        assert outcome.touched and not outcome.fell and not isinstance(sim.plan, StepKick)
        error[name] = outcome.ball_direction_deg - 26.89
    assert error["along the request"] < -3.0
    assert abs(error["offsets"]) < 1.5
