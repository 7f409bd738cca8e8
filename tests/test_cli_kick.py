"""``nao-kick kick``: JSON fields, exit codes, plot and video files."""

from __future__ import annotations

import json

import pytest

from nao_kick_cli.cli import main

FIELDS = (
    "fell", "ball_touched", "ball_velocity", "ball_speed_mps", "ball_direction_deg", "requested_direction_deg",
    "direction_error_deg", "impact_velocity", "foot_tracking_rmse_m", "foot_tracking_max_m", "support_slip_m",
    "support_tilt_deg", "min_cop_margin_m", "qp_time_ms", "qp_failures", "sim_time_s", "wall_time_s",
)  # fmt: skip


@pytest.mark.slow
def test_kick_json_plot_video(tmp_path, capsys):
    plot, video = tmp_path / "kick.png", tmp_path / "kick.gif"
    rc = main(["kick", "--ball", "0.2", "-0.055", "0.05", "--velocity", "0.6", "0", "0", "--json",
               "--plot", str(plot), "--video", str(video)])  # fmt: skip
    out = json.loads(capsys.readouterr().out)
    assert rc == 0
    for key in FIELDS:
        assert key in out, key
    assert set(out["qp_time_ms"]) == {"median", "p99", "max"}
    assert out["fell"] is False and out["ball_touched"] is True
    assert out["direction_error_deg"] < 5.0
    assert plot.stat().st_size > 10_000 and video.stat().st_size > 10_000
    assert video.read_bytes()[:6] in (b"GIF89a", b"GIF87a")


def test_kick_exit_codes(capsys):
    assert main(["kick", "--ball", "0.6", "-0.05", "0.05", "--velocity", "1", "0", "0", "--json"]) == 3
    out = json.loads(capsys.readouterr().out)
    assert out["feasible"] is False and out["reason"]
    assert main(["kick", "--ball", "nan", "0", "0.05", "--velocity", "1", "0", "0"]) == 2
    assert main(["kick", "--ball", "0.2", "0", "0.05", "--velocity", "1", "0", "0", "--video", "x.avi"]) == 2


def test_frame_recorder_writes_an_mp4_that_reads_back(tmp_path):
    import imageio.v3 as iio
    import mujoco
    import numpy as np

    from nao_kick.robot import SCENE_PATH
    from nao_kick_env.render import FrameRecorder

    model = mujoco.MjModel.from_xml_path(str(SCENE_PATH))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    rec = FrameRecorder(model, width=320, height=240)
    for _ in range(6):
        mujoco.mj_step(model, data)
        rec.render(data)
    path = rec.save(tmp_path / "kick.mp4")
    rec.close()
    frames = np.stack(list(iio.imiter(path)))
    assert frames.shape == (6, 240, 320, 3)
    assert np.abs(frames.astype(float) - np.stack(rec.frames)).mean() < 10  # lossy, but the same picture
    with pytest.raises(ValueError, match=r"\.mp4"):
        rec.save(tmp_path / "kick.avi")
