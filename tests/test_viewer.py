"""``nao-kick view`` without a display, the drawn foot paths, the real-time playback loop (a stand-in viewer)."""

from __future__ import annotations

import contextlib

import mujoco
import numpy as np
import pytest

from nao_kick.planner import KickRequest
from nao_kick_cli import viewer
from nao_kick_cli.cli import main

BALL = ["--ball", "0.2", "-0.055", "0.05", "--velocity", "1", "0", "0"]


def test_view_without_display_exits_2_and_points_to_a_video(monkeypatch, capsys):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    assert main(["view", *BALL, "--foot", "right"]) == 2
    err = capsys.readouterr().err
    assert "no display" in err and "DISPLAY" in err
    assert "nao-kick kick --ball 0.2 -0.055 0.05 --velocity 1 0 0 --foot right --video kick.mp4" in err


def test_view_rejects_a_missing_policy(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("DISPLAY", ":99")  # never opened: the policy is checked first
    assert main(["view", *BALL, "--policy", str(tmp_path)]) == 2
    assert "no model.zip" in capsys.readouterr().err


class StandInViewer:
    """What ``play`` uses of ``mujoco.viewer.Handle``, without a window."""

    def __init__(self, model: mujoco.MjModel, ticks: int) -> None:
        self.user_scn = mujoco.MjvScene(model, maxgeom=1000)
        self.opt = mujoco.MjvOption()
        self.syncs = 0
        self._ticks = ticks

    def lock(self):
        return contextlib.nullcontext()

    def is_running(self) -> bool:
        return self.syncs <= self._ticks

    def sync(self) -> None:
        self.syncs += 1


def test_play_draws_the_planned_and_achieved_paths_in_real_time():
    sim, step = viewer.prepare(KickRequest(ball=[0.2, -0.055, 0.05], velocity=[1.0, 0.0, 0.0]), None)
    n = sim.plan_length
    handle = StandInViewer(sim.model, ticks=30)
    import time

    t0 = time.perf_counter()
    viewer.play(handle, sim, step)
    assert time.perf_counter() - t0 >= 30 * sim.dt - 1e-3  # no faster than real time
    assert sim.phase_tick == 30 and handle.opt.flags[mujoco.mjtVisFlag.mjVIS_TRANSPARENT]
    geoms = [handle.user_scn.geoms[i] for i in range(handle.user_scn.ngeom)]
    lines = [g for g in geoms if g.type == mujoco.mjtGeom.mjGEOM_LINE]
    spheres = [g for g in geoms if g.type == mujoco.mjtGeom.mjGEOM_SPHERE]
    assert len(lines) == n - 1 and len(spheres) == len(range(0, n, 5)) + 1 + 30
    planned = sim.to_world(sim.plan.position)
    impact = [g for g in spheres if np.allclose(g.rgba, viewer.IMPACT_RGBA)]
    assert len(impact) == 1 and np.allclose(impact[0].pos, planned[sim.plan.impact_index], atol=1e-6)
    achieved = [g for g in spheres if np.allclose(g.rgba, viewer.ACHIEVED_RGBA)]
    assert np.allclose(achieved[-1].pos, sim.sole_position(sim.plan.kick_foot), atol=1e-6)


@pytest.mark.slow
def test_play_runs_the_residual_kick_to_its_end():
    request = KickRequest(ball=[0.2, -0.055, 0.05], velocity=[1.0, 0.0, 0.0])
    sim, step = viewer.prepare(request, "policies/trained/residual_ppo")
    handle = StandInViewer(sim.model, ticks=10_000)
    viewer.play(handle, sim, step, realtime=False, linger=False)
    result = sim.result()
    assert sim.done and not result["fell"] and result["ball_touched"]
