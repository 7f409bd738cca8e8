"""ActiveTicksOnly: the agent's decisions only, with the same episode as the plain environment."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import nao_kick_env  # noqa: F401  (registers the environments)
from nao_kick_env.config import EnvConfig
from nao_kick_env.env import REWARD_TERMS, TIMING_METRICS
from nao_kick_env.wrappers import ActiveTicksOnly

CFG = EnvConfig(kick_leg_only=True, residual_from_lift_off=True, residual_stop_after_impact_s=0.05,
                action_smoothing=0.5, randomize=True, randomize_probability=1.0)  # fmt: skip


def _raw_episode(env, action, seed):
    obs, _ = env.reset(seed=seed)
    ret, ticks, active, done = 0.0, 0, 0, False
    while not done:
        active += env.unwrapped.residual_active
        obs, r, te, tr, info = env.step(action)
        ret += r
        ticks += 1
        done = te or tr
    return obs, ret, ticks, active, info


@pytest.mark.parametrize("level", [0.0, 0.4])
def test_wrapped_episode_is_the_plain_episode(level):
    """Same seed, same action at every tick: the same kick, bit for bit; one step per active tick."""
    raw = gym.make("NaoKickRandomized-v0", config=CFG)
    wrapped = ActiveTicksOnly(gym.make("NaoKickRandomized-v0", config=CFG))
    action = np.full(raw.action_space.shape, level, np.float32)
    obs_raw, ret_raw, ticks_raw, active, info_raw = _raw_episode(raw, action, seed=3)

    obs, info = wrapped.reset(seed=3)
    sim = wrapped.unwrapped.sim
    assert sim.phase_tick == sim.plan.lift_index and wrapped.unwrapped.residual_active  # the first decision
    assert info["phase_tick"] == sim.phase_tick and info["skipped_ticks"] > 0
    ret, ticks, decisions, done = 0.0, info["skipped_ticks"], 0, False
    while not done:
        obs, r, te, tr, info = wrapped.step(action)
        assert r == sum(info[f"reward_{name}"] for name in REWARD_TERMS)
        ret += r
        ticks += info["ticks"]
        decisions += 1
        done = te or tr
    assert decisions == active and 20 <= decisions < ticks_raw / 4
    assert ticks == ticks_raw
    assert np.array_equal(obs, obs_raw)
    untimed = [{k: v for k, v in i["metrics"].items() if k not in TIMING_METRICS} for i in (info, info_raw)]
    assert untimed[0] == untimed[1]
    assert ret == pytest.approx(ret_raw, rel=0, abs=1e-9)
    raw.close()
    wrapped.close()
