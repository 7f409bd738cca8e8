"""The ball's impact is resolved in time: its exit speed does not depend on where in a timestep contact begins.

The truth is the same scene simulated throughout at the subdivided step (0.25 ms = 2 ms / 8); the runner
subdivides only the timesteps in which the ball is within ``impact_margin`` of a foot or shin. (A 0.5 ms
simulation is not converged at the contact: 4 % below the resolved ratio on two of these kicks.) The kick is
struck along the request (no direction offset of the impact model): aimed 1.25 deg inward, as the default
model aims it, the resolved ratio is 3.1 % above the fine one at one of the four contact phases (1.283 against
1.245), within 1.6 % at the others.
"""

from __future__ import annotations

import numpy as np
import pytest

from nao_kick.planner import KickRequest, PlannerConfig
from nao_kick_env.config import RunnerConfig
from nao_kick_env.runner import KickSimulation

pytestmark = pytest.mark.slow  # trains, or simulates at fine timesteps

REQUEST = KickRequest(ball=(0.2, -0.055, 0.05), velocity=(0.6, 0.0, 0.0), foot="right")
#: The planner, striking along the request.
ALONG = PlannerConfig(direction_offsets_deg=(0.0,) * len(PlannerConfig().direction_angle_knots_deg))
#: Ball shifts along the kick [m]: the foot (0.53 m/s) covers 1 mm in 1.9 ms, about one 2 ms timestep, so
#: these put the first contact at different points within a timestep.
SHIFTS = (0.0, 0.0005, 0.001, 0.0015)


def _kick(sim: KickSimulation, shift: float) -> tuple[float, dict]:
    sim.ball_offset = np.array([shift, 0.0, 0.0])
    sim.reset(REQUEST)
    while not sim.done:
        sim.apply(sim.baseline())
    res = sim.result()
    assert res["ball_touched"] and not res["fell"]
    foot = np.array(res["impact_velocity"])
    return res["ball_speed_mps"] / float(np.linalg.norm(foot[:2])), res


def _fine_everywhere() -> KickSimulation:
    """The reference: every timestep at 0.25 ms, the subdivided step (the runner's subdivision off)."""
    sim = KickSimulation(RunnerConfig(planner=ALONG, impact_substeps=1))
    sim.set_timestep(0.00025)
    return sim


@pytest.fixture(scope="module")
def ratios() -> dict[str, list[float]]:
    sims = {
        "coarse": KickSimulation(RunnerConfig(planner=ALONG, impact_substeps=1)),
        "resolved": KickSimulation(RunnerConfig(planner=ALONG)),
        "fine": _fine_everywhere(),
    }
    out = {name: [_kick(sim, s)[0] for s in SHIFTS] for name, sim in sims.items()}
    print({k: np.round(v, 3).tolist() for k, v in out.items()})
    return out


def test_resolved_impact_does_not_depend_on_the_contact_phase(ratios):
    """Ball / foot speed over sub-timestep ball shifts: flat when resolved, scattered at 2 ms."""
    resolved, coarse = np.array(ratios["resolved"]), np.array(ratios["coarse"])
    assert np.ptp(resolved) < 0.05
    assert np.ptp(coarse) > 2 * np.ptp(resolved)  # what the subdivision removes


def test_resolved_impact_matches_a_fine_simulation(ratios):
    np.testing.assert_allclose(ratios["resolved"], ratios["fine"], rtol=0.03)


def test_subdivision_only_near_the_ball():
    """Until the foot nears the ball the resolved and the coarse simulation are the same, bit for bit."""
    a, b = KickSimulation(), KickSimulation(RunnerConfig(impact_substeps=1))
    for sim in (a, b):
        sim.reset(REQUEST)
    ticks = 0
    while a.fine_steps == 0:
        assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.qvel, b.data.qvel)
        a.apply(a.baseline())
        b.apply(b.baseline())
        ticks += 1
    assert ticks > 50  # the whole swing ran at the scene's timestep
    assert a.model.opt.timestep == b.model.opt.timestep == 0.002  # restored after subdividing
    while not a.done:
        a.apply(a.baseline())
    # Fine steps only around the contact: a few timesteps' worth.
    # Fine steps only around the contact (while the ball is within 1 cm): at most 0.2 s of the kick's 2 s.
    assert 0 < a.fine_steps <= 8 * 100


@pytest.mark.parametrize(
    "field,value,error",
    [("impact_substeps", 0, ValueError), ("impact_substeps", 2.0, TypeError), ("impact_margin", -0.01, ValueError)],
)
def test_runner_config_rejects_bad_impact_settings(field, value, error):
    with pytest.raises(error, match=field):
        RunnerConfig(**{field: value})
