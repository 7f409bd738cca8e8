"""``nao-kick kick --export-motion``: the exported servo targets, their files, and their open-loop replay."""

from __future__ import annotations

import json

import numpy as np
import pytest

from nao_kick.planner import KickRequest
from nao_kick.robot import COUPLED_JOINTS, JOINT_NAMES, load_robot
from nao_kick_cli.cli import EXIT_INVALID, main
from nao_kick_env.motion import MOTOR_JOINTS, KickMotion, read_motion, replay
from nao_kick_env.runner import KickSimulation, run_kick

KICK = ["kick", "--ball", "0.2", "-0.055", "0.05", "--velocity", "1.0", "0", "0", "--foot", "right"]
REQUEST = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(1.0, 0.0, 0.0), foot="right")


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The kick exported to JSON and CSV, read back: ``(json dict, (names, times, angles) of each file)``."""
    tmp = tmp_path_factory.mktemp("motion")
    files = {suffix: tmp / f"kick{suffix}" for suffix in (".json", ".csv")}
    for path in files.values():
        assert main([*KICK, "--export-motion", str(path)]) == 0
    return json.loads(files[".json"].read_text()), {s: read_motion(p) for s, p in files.items()}


def test_names_shapes_times_and_limits(exported):
    d, read = exported
    assert d["names"] == list(MOTOR_JOINTS) and len(MOTOR_JOINTS) == 23 and COUPLED_JOINTS[1] not in MOTOR_JOINTS
    assert d["isAbsolute"] is True and d["dt"] == 0.01 and d["source"] == "model_based"
    assert d["request"]["ball"] == [0.2, -0.055, 0.05] and d["request"]["kick_foot"] == "right"
    ticks = d["ticks"]
    assert len(d["angleLists"]) == len(d["timeLists"]) == 23
    assert all(len(a) == ticks for a in d["angleLists"]) and all(len(t) == ticks for t in d["timeLists"])
    robot = load_robot()
    names = list(robot.joint_names)
    lo = {n: robot.q_lower[names.index(n)] for n in MOTOR_JOINTS}
    hi = {n: robot.q_upper[names.index(n)] for n in MOTOR_JOINTS}
    for suffix, (file_names, times, angles) in read.items():
        assert file_names == list(MOTOR_JOINTS), suffix
        assert angles.shape == (ticks, 23) and times.shape == (ticks,), suffix
        assert times[0] > 0 and np.all(np.diff(times) > 0), suffix
        np.testing.assert_allclose(np.diff(times), 0.01, atol=1e-9)
        np.testing.assert_allclose(times, 0.01 * np.arange(1, ticks + 1), atol=1e-9)
        for j, n in enumerate(MOTOR_JOINTS):
            assert np.all(angles[:, j] >= lo[n] - 1e-9) and np.all(angles[:, j] <= hi[n] + 1e-9), (suffix, n)


def test_json_and_csv_agree(exported):
    _, read = exported
    (nj, tj, aj), (nc, tc, ac) = read[".json"], read[".csv"]
    assert nj == nc
    np.testing.assert_array_equal(tj, tc)
    np.testing.assert_array_equal(aj, ac)  # both written at full precision


def test_targets_are_the_runners_and_replay_reproduces_the_kick(exported):
    """The exported targets are the runner's, clamped to the joint ranges as MuJoCo clamps them, bit for bit,
    and replaying them open loop repeats the kick exactly.

    Exactly, not nearly: the files hold the floats at full precision, the slaved ``RHipYawPitch`` has no
    servo (its target never reaches MuJoCo), the reset before the replay settles and plans like the one
    before the closed-loop kick, and MuJoCo is deterministic; so the servos get the same controls from the
    same state at every tick, and the ball leaves the foot with the same velocity to the last bit.
    """
    _, read = exported
    _, _, angles = read[".json"]
    result, sim = run_kick(REQUEST)
    sent = np.array(sim.sent_targets)
    assert sent.shape == (len(angles), 24)
    cols = [list(sim.robot.joint_names).index(n) for n in MOTOR_JOINTS]
    ranges = np.array([sim.model.actuator_ctrlrange[sim.model.actuator(n).id] for n in MOTOR_JOINTS])
    received = np.clip(sent[:, cols], ranges[:, 0], ranges[:, 1])
    np.testing.assert_array_equal(angles[0], received[0])
    np.testing.assert_array_equal(angles[-1], received[-1])
    np.testing.assert_array_equal(angles, received)
    motion = KickMotion(angles, 0.01)
    assert tuple(sim.robot.joint_names) == JOINT_NAMES
    again = replay(KickSimulation(), REQUEST, motion.targets(sim.robot.joint_names))
    assert result["ball_speed_mps"] > 0.8 and not result["fell"]
    assert again["ball_velocity"] == result["ball_velocity"]
    assert again["fell"] is False and again["foot_tracking_rmse_m"] == result["foot_tracking_rmse_m"]


def test_unknown_suffix_is_an_invalid_argument(tmp_path, capsys):
    path = tmp_path / "kick.txt"
    assert main([*KICK, "--export-motion", str(path)]) == EXIT_INVALID
    assert ".json or .csv" in capsys.readouterr().err
    assert not path.exists()
    assert main([*KICK, "--policy", str(tmp_path / "no_run")]) == EXIT_INVALID


@pytest.mark.parametrize(
    ("ball", "deg", "speed", "walk_up"),
    [((0.24, 0.07), 33.0, 0.7, False), ((0.203, 0.039), -70.57, 0.468, True)],
    ids=["step", "walk-up"],
)
def test_a_kick_after_a_step_is_exported_with_its_step_and_replays_exactly(tmp_path, capsys, ball, deg, speed, walk_up):
    """A kick that needs a step (or a walk-up: two) is exported from the standing stance on: the steps' targets,
    then the kick's, as the runner sent them; replayed open loop on the nominal model they repeat the kick's ball
    velocity to the last bit. A replay that leaves the steps out is refused."""
    path = tmp_path / "kick.json"
    velocity = [f"{speed * np.cos(np.radians(deg)):.4f}", f"{speed * np.sin(np.radians(deg)):.4f}", "0"]
    where = [str(ball[0]), str(ball[1]), "0.05"]
    argv = ["kick", "--ball", *where, "--velocity", *velocity, "--export-motion", str(path), "--json"]
    capsys.readouterr()
    assert main(argv) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["step"] is not None and ("walk_steps" in result["step"]) == walk_up
    d = json.loads(path.read_text())
    step_ticks, angles = d["step_ticks"], np.array(d["angleLists"]).T
    assert step_ticks == result["step"]["ticks"] > 0 and d["ticks"] == len(angles) > step_ticks
    request = KickRequest(ball=(*ball, 0.05), velocity=[float(v) for v in velocity])
    motion = KickMotion(angles, d["dt"], step_ticks=step_ticks)
    again = replay(KickSimulation(), request, motion.targets(), motion.step_ticks)
    assert again["ball_velocity"] == result["ball_velocity"] and again["fell"] is False
    with pytest.raises(ValueError, match="needs a step"):
        replay(KickSimulation(), request, motion.targets()[step_ticks:])


@pytest.mark.slow
def test_policy_export_is_the_residual_kicks_targets(tmp_path, capsys, exported):
    """With ``--policy`` the file holds the targets after the residual, as sent: they differ from the engine's,
    and replayed open loop on the nominal model (the run's runner config is the default) they repeat the
    residual kick's ball velocity exactly."""
    path = tmp_path / "residual.json"
    capsys.readouterr()
    assert main([*KICK, "--policy", "policies/trained/residual_ppo", "--export-motion", str(path), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    d = json.loads(path.read_text())
    assert d["source"] == "residual:policies/trained/residual_ppo" and d["names"] == list(MOTOR_JOINTS)
    angles = np.array(d["angleLists"]).T
    base = exported[1][".json"][2]
    assert angles.shape[1] == 23 and not np.array_equal(angles[: len(base)], base[: len(angles)])
    again = replay(KickSimulation(), REQUEST, KickMotion(angles, d["dt"]).targets())
    assert again["ball_velocity"] == result["ball_velocity"]
