"""The push study's geometry: signed distances to a hull and the capture point of a robot at rest."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from studies.push_capture import capture_point, outside, sole_corners

SQUARE = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


@pytest.mark.parametrize(
    ("point", "distance"),
    [((0.5, 0.5), -0.5), ((0.9, 0.5), -0.1), ((1.25, 0.5), 0.25), ((0.5, -0.3), 0.3), ((1.0, 0.2), 0.0)],
)
def test_outside_is_the_signed_distance_beside_an_edge(point, distance):
    assert outside(np.array(point), SQUARE) == pytest.approx(distance, abs=1e-12)


def test_a_standing_robots_capture_point_is_its_com_and_lies_between_its_soles():
    from nao_kick_env.runner import KickSimulation

    sim = KickSimulation()
    mujoco.mj_resetDataKeyframe(sim.model, sim.data, sim.model.key("stand").id)
    mujoco.mj_forward(sim.model, sim.data)
    root = sim.model.body("torso").id
    np.testing.assert_allclose(capture_point(sim), sim.data.subtree_com[root][:2], atol=1e-12)
    # A moving CoM: xi = c + v / omega, omega = sqrt(g / z), with MuJoCo's CoM velocity.
    sim.data.qvel[0] = 0.2  # the floating base sliding forward at 0.2 m/s: the whole robot moves with it
    mujoco.mj_forward(sim.model, sim.data)
    c = sim.data.subtree_com[root]
    assert capture_point(sim)[0] == pytest.approx(c[0] + 0.2 / np.sqrt(9.81 / c[2]), rel=1e-9)
    cfg = sim.config.controller
    sim.data.qvel[:] = 0.0
    mujoco.mj_forward(sim.model, sim.data)
    feet = np.vstack([sole_corners(sim, side, cfg) for side in ("left", "right")])
    assert outside(capture_point(sim), feet) < -0.02  # standing: well inside both soles' hull
    sole = sole_corners(sim, "left", cfg)
    assert np.ptp(sole[:, 0]) == pytest.approx(cfg.sole_x[1] - cfg.sole_x[0], abs=2e-3)
    assert np.ptp(sole[:, 1]) == pytest.approx(cfg.sole_y_inner + cfg.sole_y_outer, abs=2e-3)
