"""Wrappers of the kick environment for training.

:class:`ActiveTicksOnly` hands the agent only the ticks where its action acts. In a kick episode of about
190 ticks the residual reaches the servos on about 30 (from lift-off to shortly after the impact, see
``EnvConfig.residual_from_lift_off`` and ``residual_stop_after_impact_s``). On the others the environment
replaces the action by zero; to PPO those would still be actions taken, with advantages, so their log
probabilities would add noise (and most of the batch) to the policy gradient without any effect on the
outcome. The wrapper steps through them itself with a zero action and adds their rewards to the agent's
next step, so the episode's return is unchanged. The deployed policy is the same: on the plain environment
its output on those ticks is ignored.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from nao_kick_env.env import REWARD_TERMS


def _add_terms(sums: dict[str, float], info: dict) -> None:
    """Add one tick's scaled reward terms (its ``info``'s ``reward_<term>``) to ``sums`` in place."""
    for name in REWARD_TERMS:
        sums[name] += info[f"reward_{name}"]


class ActiveTicksOnly(gym.Wrapper):
    """Step through the ticks where the residual is inactive with a zero action.

    One wrapper step is one agent decision (a tick whose action reaches the servos) followed by every
    inactive tick after it; its reward is the sum over those ticks, its ``info`` that of the last tick with
    the ``reward_<term>`` entries summed alike and ``ticks`` (the ticks it covered). The inactive ticks
    after :meth:`reset` (the weight shift before lift-off) are simulated in ``reset``; their rewards are
    added to the first step's. If the episode ends within ``reset``'s ticks (it never does for a kick
    that lifts off), the first step returns that end without simulating.

    Args:
        env: A :class:`~nao_kick_env.env.NaoKickEnv` (possibly wrapped, e.g. by ``TimeLimit`` or the
            environment checker).

    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self._carry: dict[str, float] | None = None
        self._ended: tuple[np.ndarray, bool, bool, dict] | None = None

    def _zero(self) -> np.ndarray:
        return np.zeros(self.action_space.shape, self.action_space.dtype)

    def _skip(self, obs, sums: dict[str, float], ticks: int) -> tuple[np.ndarray, bool, bool, dict, int]:
        """Step with zero actions while the residual is inactive and the episode runs on."""
        terminated = truncated = False
        info: dict[str, Any] = {}
        while not self.env.unwrapped.residual_active:
            obs, _, terminated, truncated, info = self.env.step(self._zero())
            ticks += 1
            _add_terms(sums, info)
            if terminated or truncated:
                break
        return obs, terminated, truncated, info, ticks

    def reset(self, **kwargs) -> tuple[np.ndarray, dict]:
        """Reset and simulate the inactive ticks before the first decision."""
        obs, info = self.env.reset(**kwargs)
        sums = dict.fromkeys(REWARD_TERMS, 0.0)
        obs, terminated, truncated, last, ticks = self._skip(obs, sums, 0)
        self._carry = sums
        self._ended = (obs, terminated, truncated, last) if terminated or truncated else None
        # The state's entries (phase, tick, ...) are those of the last tick simulated, not of the reset.
        state = {k: v for k, v in last.items() if not k.startswith("reward_") and k != "metrics"}
        return obs, {**info, **state, "skipped_ticks": ticks}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict]:
        """One decision and the inactive ticks after it."""
        sums = self._carry if self._carry is not None else dict.fromkeys(REWARD_TERMS, 0.0)
        self._carry = None
        if self._ended is not None:
            obs, terminated, truncated, info = self._ended
            self._ended = None
            ticks = 0
        else:
            obs, _, terminated, truncated, info = self.env.step(action)
            _add_terms(sums, info)
            ticks = 1
            if not (terminated or truncated):
                obs, terminated, truncated, last, ticks = self._skip(obs, sums, ticks)
                info = last or info
        info = {**info, **{f"reward_{name}": sums[name] for name in REWARD_TERMS}, "ticks": ticks}
        reward = 0.0
        for name in REWARD_TERMS:
            reward += sums[name]
        return obs, float(reward), terminated, truncated, info


__all__ = ["ActiveTicksOnly"]
