"""Kick to a point: the ball's rolling model against MuJoCo, its input errors, the roll to rest, ``--to``."""

from __future__ import annotations

import json
import math

import mujoco
import numpy as np
import pytest

from nao_kick.planner import InvalidRequest, KickRequest
from nao_kick.rolling import TURF, RollingModel, launch_velocity, rest_point
from nao_kick_cli.cli import main
from nao_kick_env.roll import roll_to_rest
from nao_kick_env.runner import run_kick
from nao_kick_env.sim import load_scene


def _mujoco_rest(velocity: tuple[float, float], start=(1.0, 1.5)) -> np.ndarray:
    """Launch the scene's ball without spin at ``velocity`` [m/s], away from the robot; where MuJoCo stops it."""
    model, data = load_scene()
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    ball = model.joint("ball")
    a, dv = ball.qposadr[0], ball.dofadr[0]
    data.qpos[a : a + 3] = (*start, 0.05)
    data.qvel[dv : dv + 6] = (*velocity, 0.0, 0.0, 0.0, 0.0)
    for _ in range(int(10.0 / model.opt.timestep)):
        mujoco.mj_step(model, data)
        if np.linalg.norm(data.qvel[dv : dv + 3]) < 1e-3:
            break
    else:
        raise AssertionError("the ball did not stop within 10 s")
    return data.qpos[a : a + 2] - np.array(start)


@pytest.mark.parametrize(("speed", "angle_deg"), [(0.6, 0.0), (1.0, 30.0), (1.5, -45.0), (2.0, 10.0)])
def test_rest_point_of_a_launch_matches_mujoco(speed, angle_deg):
    """A ball launched without spin in the scene stops where the model says, within 3 % of the distance."""
    v = speed * np.array([math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))])
    got = _mujoco_rest(tuple(v))
    want = rest_point((0.0, 0.0), v)
    distance = float(np.linalg.norm(want))
    print(f"v0 {speed} m/s: MuJoCo {np.linalg.norm(got):.4f} m, model {distance:.4f} m")
    assert np.linalg.norm(got - want) <= 0.03 * distance
    # The kicked ball slides first: rolling from the launch on (v^2 = 2 a d) would overshoot by ~75 %.
    rolling_only = RollingModel(TURF.rolling_deceleration, TURF.sliding_deceleration, rolling_speed_ratio=1.0)
    assert rolling_only.rest_distance(speed) > 1.6 * np.linalg.norm(got)


def test_model_coefficients_are_the_scenes_ball_physics():
    # A solid sphere (I = 2/5 m r^2) starts rolling at 5/7 of its launch speed; rolling friction 0.0025 m.
    assert TURF.rolling_speed_ratio == pytest.approx(5 / 7)
    assert TURF.rolling_deceleration == pytest.approx(9.81 * 0.0025 / (0.05 * 1.4))
    assert TURF.sliding_deceleration == pytest.approx(0.4 * 9.81)


def test_constant_deceleration_model_is_v_squared_over_2a():
    model = RollingModel(rolling_deceleration=0.35, sliding_deceleration=4.0, rolling_speed_ratio=1.0)
    assert model.rest_distance(1.4) == pytest.approx(1.4**2 / 0.7)
    assert model.launch_speed(2.8) == pytest.approx(1.4)


def test_launch_velocity_points_at_the_target_and_rests_there():
    ball = np.array([0.2, -0.05, 0.05])
    for target in ((1.2, -0.05), (1.0, 1.0), (0.2, 2.0), (3.0, -0.4)):
        v = launch_velocity(ball, target)
        assert v[2] == 0.0
        delta = np.asarray(target) - ball[:2]
        assert v[0] * delta[1] - v[1] * delta[0] == pytest.approx(0.0, abs=1e-12) and v[:2] @ delta > 0
        assert rest_point(ball, v) == pytest.approx(np.asarray(target), abs=1e-12)
    assert rest_point(ball, (0.0, 0.0, 0.0)) == pytest.approx(ball[:2])


@pytest.mark.parametrize(
    ("ball", "target"),
    [
        ((0.2, 0.0, 0.05), (0.2, 0.0)),  # at the ball
        ((0.2, 0.0, 0.05), (0.2005, 0.0)),  # closer than 1 mm
        ((0.2, 0.0, 0.05), (-1.0, 0.5)),  # behind it
        ((0.2, 0.0, 0.05), (float("nan"), 1.0)),
        ((0.2, 0.0, float("inf")), (1.0, 0.0)),
        ((0.2, 0.0, 0.05), (1.0, 0.0, 0.0)),  # wrong shape
        ((0.2,), (1.0, 0.0)),
        ((0.2, 0.0, 0.05), "far"),
    ],
)
def test_bad_targets_raise_invalid_request(ball, target):
    with pytest.raises(InvalidRequest):
        launch_velocity(ball, target)


def test_bad_model_and_speeds_raise_invalid_request():
    for kwargs in (
        {"rolling_deceleration": 0.0, "sliding_deceleration": 4.0},
        {"rolling_deceleration": float("nan"), "sliding_deceleration": 4.0},
        {"rolling_deceleration": 0.35, "sliding_deceleration": -1.0},
        {"rolling_deceleration": 0.35, "sliding_deceleration": 4.0, "rolling_speed_ratio": 1.5},
        {"rolling_deceleration": 0.35, "sliding_deceleration": 4.0, "rolling_speed_ratio": 0.0},
    ):
        with pytest.raises(InvalidRequest):
            RollingModel(**kwargs)
    with pytest.raises(InvalidRequest):
        TURF.rest_distance(-1.0)
    with pytest.raises(InvalidRequest):
        TURF.launch_speed(float("inf"))
    with pytest.raises(InvalidRequest):
        rest_point((0.2, 0.0), (1.0, float("nan")))


def test_kicked_ball_rolls_to_rest_near_the_target_and_a_fast_one_leaves_the_field():
    ball, target = np.array([0.2, -0.05, 0.05]), np.array([1.0, 0.0])
    _, sim = run_kick(KickRequest(ball=ball, velocity=launch_velocity(ball, target)))
    with pytest.raises(ValueError, match="not over"):
        sim.phase_tick = 0
        roll_to_rest(sim)
    sim.phase_tick = sim.episode_ticks
    rest = roll_to_rest(sim)
    assert rest.status == "rest"
    assert np.linalg.norm(sim.ball_velocity()) < 0.005
    assert np.linalg.norm(rest.point - target) <= 0.10 * np.linalg.norm(target - ball[:2])
    # MuJoCo rolls a ball launched at 3 m/s towards the field's side line (y = 3.7 m) over it.
    dv = sim.model.joint("ball").dofadr[0]
    sim.data.qvel[dv : dv + 3] = (0.0, 3.0, 0.0)
    out = roll_to_rest(sim)
    assert out.status == "left_field"
    assert out.point_world[1] == pytest.approx(3.7, abs=0.01)


def test_cli_plan_and_kick_to_a_point(capsys):
    assert main(["plan", "--ball", "0.2", "-0.05", "0.05", "--to", "0.9", "0.15", "--json"]) == 0
    plan = json.loads(capsys.readouterr().out)
    assert plan["target_point"] == [0.9, 0.15]
    assert plan["predicted_rest_point"] == pytest.approx([0.9, 0.15])
    assert plan["target_distance_m"] == pytest.approx(math.hypot(0.7, 0.2))
    assert main(["kick", "--ball", "0.2", "-0.05", "0.05", "--to", "1.0", "-0.05", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["rest_status"] == "rest" and out["fell"] is False
    err = math.dist(out["simulated_rest_point"], [1.0, -0.05])
    assert out["rest_error_m"] == pytest.approx(err)
    assert out["rest_error_relative"] == pytest.approx(err / 0.8)
    assert out["rest_error_relative"] < 0.10
    assert out["predicted_rest_point"] == pytest.approx([1.0, -0.05])
    assert len(out["exit_predicted_rest_point"]) == 2


def test_cli_to_needs_the_ball_and_excludes_velocity(capsys):
    assert main(["plan", "--foot-target", "0", "0", "0", "--to", "1", "0", "--json"]) == 2
    assert "--to needs --ball" in json.loads(capsys.readouterr().out)["reason"]
    assert main(["kick", "--ball", "0.2", "0", "0.05", "--to", "-1", "0", "--json"]) == 2
    assert "behind the ball" in json.loads(capsys.readouterr().out)["reason"]
    assert main(["plan", "--ball", "0.2", "0", "0.05", "--to", "1", "0", "--velocity", "1", "0", "0"]) == 2
    assert main(["plan", "--ball", "0.2", "0", "0.05"]) == 2  # neither
