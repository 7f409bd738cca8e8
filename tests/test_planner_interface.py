"""The planner's interface: malformed and infeasible requests, configuration validation and the CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from test_planner import natural_ball

from nao_kick.planner import InfeasibleRequest, InvalidRequest, KickRequest, PlannerConfig, PlannerError, plan_kick


# ---------------------------------------------------------------------------------- bad input
def _req(**kw):
    base = dict(ball=natural_ball("right", 0.0)[0], velocity=(1.0, 0.0, 0.0), foot="right")
    base.update(kw)
    return KickRequest(**base)


@pytest.mark.parametrize(
    "kw",
    [
        dict(ball=(np.nan, -0.05, 0.05)),
        dict(ball=(0.2, np.inf, 0.05)),
        dict(velocity=(1.0, np.nan, 0.0)),
        dict(ball=(0.2, -0.05)),
        dict(velocity=[[1.0, 0.0, 0.0]]),
        dict(ball="abc"),
        dict(foot="both"),
        dict(foot_target=(0.0, 0.0, 0.0)),  # both ball and foot_target
        dict(ball=None),  # neither
        dict(left_sole=(0.0, 0.05, 0.02)),
    ],
)
def test_invalid_requests(kw):
    with pytest.raises(InvalidRequest) as exc:
        _req(**kw)
    assert isinstance(exc.value, ValueError) and isinstance(exc.value, PlannerError)


def test_zero_velocity_ball_form_invalid():
    with pytest.raises(InvalidRequest, match="horizontal"):
        plan_kick(_req(velocity=(0.0, 0.0, 0.0)))


@pytest.mark.parametrize(
    "kw,limit,text",
    [
        (dict(velocity=(2.4, 0.0, 0.0)), "joint_speed", "no-load speed"),
        (dict(ball=(0.5, -0.055, 0.05)), "reach", "reach"),
        (dict(ball=(0.05, -0.055, 0.05)), "ball_on_kicking_foot", "overlaps the kicking foot"),
        (dict(ball=(-0.3, -0.055, 0.05), velocity=(-1.0, 0, 0)), "max_kick_angle_deg", "deg"),
        (dict(velocity=(0.5, 0.0, 0.3)), "max_vz_fraction", "max_vz_fraction"),
        (dict(ball=(0.2, -0.055, 0.02)), "min_clearance", "clearance"),
        (dict(ball=(0.2, 0.0, 0.05)), "support_foot_clearance", "support"),
    ],
)
def test_infeasible_requests_name_the_limit(kw, limit, text):
    with pytest.raises(InfeasibleRequest) as exc:
        plan_kick(_req(**kw))
    assert exc.value.limit == limit
    assert text in str(exc.value)


def test_lateral_speed_limit_foot_target_form():
    """A lateral foot speed of 0.9 m/s asks HipRoll for more than its motor's 4.53 rad/s no-load speed
    (lever about 0.19 m from the hip)."""
    with pytest.raises(InfeasibleRequest, match="HipRoll") as exc:
        plan_kick(KickRequest(foot_target=(0, -0.06, 0.04), velocity=(0, 0.9, 0), foot="right"))
    assert exc.value.limit == "joint_speed"
    assert exc.value.bound == pytest.approx(4.52589)
    assert exc.value.value > exc.value.bound


def test_unreachable_in_time_raises_min_time_search():
    cfg = PlannerConfig(max_steps=20)
    with pytest.raises(InfeasibleRequest) as exc:
        plan_kick(KickRequest(foot_target=(0.08, -0.06, 0.04), velocity=(0.3, 0, 0), foot="right"), cfg)
    assert exc.value.limit == "min_time_search"


@pytest.mark.parametrize(
    "kw,field",
    [
        (dict(dt=0.0), "dt"),
        (dict(joint_speed_max=(1.0, 1.0)), "joint_speed_max"),
        (dict(joint_speed_fraction=1.5), "joint_speed_fraction"),
        (dict(joint_rate_share=(1.0, 1.0, 1.0, 0.0)), "joint_rate_share"),
        (dict(a_max=(1.0, -1.0, 1.0)), "a_max"),
        (dict(reach_max=float("nan")), "reach_max"),
        (dict(solver="cvx"), "solver"),
        (dict(max_steps=0), "max_steps"),
        (dict(strike_height=0.05), "strike_height"),
    ],
)
def test_config_validation_names_field(kw, field):
    with pytest.raises(InvalidRequest, match=f"PlannerConfig.{field}:"):
        PlannerConfig(**kw)


@pytest.mark.parametrize(("kw", "field"), [(dict(max_steps=1.5), "max_steps"), (dict(dt="0.01"), "dt")])
def test_config_type_errors_name_field(kw, field):
    with pytest.raises(TypeError, match=f"PlannerConfig.{field}:"):
        PlannerConfig(**kw)


# ---------------------------------------------------------------------------------------- CLI
def test_cli_exit_codes(capsys, tmp_path):
    from nao_kick_cli.cli import main

    assert (
        main(
            [
                "plan",
                "--foot-target",
                "0.08",
                "-0.06",
                "0.04",
                "--velocity",
                "0.3",
                "0",
                "0",
                "--foot",
                "right",
                "--json",
            ]
        )
        == 0
    )
    out = json.loads(capsys.readouterr().out)
    for key in (
        "feasible",
        "reason",
        "kick_foot",
        "dt_s",
        "impact_time_s",
        "duration_s",
        "solve_time_ms",
        "impact_position",
        "impact_velocity",
        "min_floor_clearance_m",
        "min_foot_separation_m",
        "max_reach_m",
        "max_acceleration_mps2",
        "trajectory",
    ):
        assert key in out
    assert out["feasible"] is True and out["reason"] is None
    tr = out["trajectory"]
    assert len(tr["t"]) == len(tr["position"]) == len(tr["velocity"]) == len(tr["acceleration"])

    assert main(["plan", "--ball", "0.5", "-0.055", "0.05", "--velocity", "1", "0", "0", "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is False and "reach" in out["reason"]

    assert main(["plan", "--ball", "nan", "0", "0.05", "--velocity", "1", "0", "0"]) == 2
    assert main(["plan", "--velocity", "1", "0", "0"]) == 2
    assert main(["plan", "--ball", "0.2", "0", "--velocity", "1", "0", "0"]) == 2

    png = tmp_path / "plan.png"
    assert main(["plan", "--ball", "0.2", "-0.055", "0.05", "--velocity", "1", "0", "0", "--plot", str(png)]) == 0
    assert png.stat().st_size > 1000


def test_cli_subprocess_and_light_import():
    code = (
        "import sys, nao_kick_cli.cli as c; "
        "assert 'mujoco' not in sys.modules and 'nao_kick.planner' not in sys.modules"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "nao_kick_cli.cli",
            "plan",
            "--ball",
            "0.2",
            "-0.055",
            "0.05",
            "--velocity",
            "5",
            "0",
            "0",
            "--json",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 3
    assert json.loads(r.stdout)["feasible"] is False


@pytest.mark.parametrize(
    "field,value",
    [("strike_window", -0.01), ("follow_through", float("nan")), ("ball_speed_gain", 0.0), ("ball_speed_gain", -1.0)],
)
def test_window_and_impact_model_config_is_validated(field, value):
    with pytest.raises(InvalidRequest, match=f"PlannerConfig.{field}:"):
        PlannerConfig(**{field: value})
