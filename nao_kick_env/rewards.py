"""The environment's reward: named terms, each scaled by :class:`~nao_kick_env.config.RewardScales`.

``reward = sum over terms of scale x term``; every scaled term is reported in ``info["reward_<term>"]``.
The terms are pure functions of what was measured:

- ``direction`` (once, when the ball leaves the foot): ``-min(direction error [deg], 90) / 10``;
- ``speed`` (once, then): ``-min(|v_ball - v_req| / v_req, 1)``; a ball never kicked counts as 90 deg and
  100 % at the episode's end;
- ``tracking`` (per tick in single support): ``-|p_sole - p_plan| / 0.01 m``;
- ``balance`` (per tick): ``clip(CoP margin / 0.02 m, -1, 1)``, the signed distance of the measured CoP to
  the edge of the supporting soles' outline hull (-1 when nothing carries the robot);
- ``fall`` (once): ``-1``;
- ``residual`` (per tick): ``-mean(action^2)``.
"""

from __future__ import annotations

import numpy as np

from nao_kick.outcome import KickOutcome, capped_errors
from nao_kick_env.config import RewardScales

#: Names of the reward terms (``info["reward_<term>"]``), the fields of :class:`RewardScales`.
REWARD_TERMS = ("direction", "speed", "tracking", "balance", "fall", "residual")
#: Tracking error of one "unit" of the tracking term [m].
TRACKING_UNIT_M = 0.01
#: CoP margin at which the balance term saturates [m].
BALANCE_UNIT_M = 0.02


def ball_terms(outcome: KickOutcome) -> tuple[float, float]:
    """Unscaled ``(direction, speed)`` terms of a kick's outcome (a ball never kicked: ``(-9, -1)``)."""
    direction, speed = capped_errors(outcome)
    return -direction / 10.0, -speed


def tick_terms(tracking_error: float | None, cop_margin: float | None, fell: bool, action: np.ndarray) -> dict:
    """Unscaled terms of one tick (``direction`` and ``speed`` 0: they come once, from :func:`ball_terms`).

    Args:
        tracking_error: Kick sole distance to the plan [m] in single support, else ``None``.
        cop_margin: CoP margin in the support polygon [m], ``None`` when nothing carries the robot.
        fell: Whether the robot has fallen.
        action: The action applied ``(n,)`` (after clipping, the residual window and smoothing).

    """
    terms = {name: 0.0 for name in REWARD_TERMS}
    if tracking_error is not None:
        terms["tracking"] = -tracking_error / TRACKING_UNIT_M
    terms["balance"] = -1.0 if cop_margin is None else min(max(cop_margin / BALANCE_UNIT_M, -1.0), 1.0)
    terms["fall"] = -1.0 if fell else 0.0
    terms["residual"] = -float(action @ action) / action.size if action.size else 0.0
    return terms


def scale(terms: dict[str, float], scales: RewardScales) -> tuple[float, dict[str, float]]:
    """``(reward, {"reward_<term>": scaled term})``: the sum of the scaled terms and each of them."""
    reward, scaled = 0.0, {}
    for name in REWARD_TERMS:
        value = getattr(scales, name) * terms[name]
        scaled[f"reward_{name}"] = value
        reward += value
    return reward, scaled
