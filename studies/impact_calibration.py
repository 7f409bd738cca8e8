"""Calibrate the scale of the planner's impact model on the environment's task distribution.

Usage::

    python -m studies.impact_calibration [--gain G] [--episodes 120] [--seed 99]

Kicks the environment's task distribution on the nominal model with ``ball_speed_gain = G`` (default: the
configured one) and prints, per speed bin and overall, the median ratios of the foot's measured speed at the
first contact to the planned one (requested / G), of the ball's speed to the foot's, and of the ball's
speed to the requested one. The gain is a fixed point: ``G * median(ball / requested)`` is the next
estimate. ``G`` scales the gain table over the kick's direction and speed (``PlannerConfig.gain_factors``,
:mod:`nao_kick.planner.impact`), which ``studies.impact_tables`` calibrates over the whole workspace.
Episodes are the validation resets (the benchmark's seed 99 by default, ``eval.episodes.episode_seed``),
never the benchmark's held-out seed 0.
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from eval.episodes import episode_seed
from nao_kick_env.config import EnvConfig
from nao_kick_env.env import NaoKickEnv


def kicks(
    episodes: int,
    seed: int,
    gain: float | None = None,
    impact_substeps: int | None = None,
    timestep: float | None = None,
) -> list[dict]:
    """The kick metrics (``sim.result()``) of each nominal validation episode that touched the ball.

    Args:
        episodes: Episodes (the benchmark's reset seeds of ``seed``).
        seed: Benchmark seed.
        gain: ``ball_speed_gain`` to kick with (default: the configured one).
        impact_substeps: ``RunnerConfig.impact_substeps`` (default: the configured one).
        timestep: MuJoCo timestep [s] (default: the scene's).

    """
    base = EnvConfig()
    planner, runner = base.runner.planner, base.runner
    if gain is not None:
        planner = replace(planner, ball_speed_gain=gain)
    if impact_substeps is not None:
        runner = replace(runner, impact_substeps=impact_substeps)
    env = NaoKickEnv(replace(base, randomize=False, runner=replace(runner, planner=planner)))
    if timestep is not None:
        env.sim.set_timestep(timestep)
    out = []
    zero = np.zeros(env.action_space.shape)
    for i in range(episodes):
        env.reset(seed=episode_seed(seed, i))
        done = False
        while not done:
            _, _, terminated, truncated, info = env.step(zero)
            done = terminated or truncated
        m = info["metrics"]
        if m["ball_touched"] and m["impact_velocity"] is not None:
            out.append(m)
    return out


def measure(episodes: int, seed: int, gain: float | None = None) -> list[tuple[float, float, float]]:
    """``(requested speed, foot speed at contact, ball speed)`` [m/s] per episode that touched the ball."""
    return [
        (m["requested_speed_mps"], float(np.linalg.norm(np.asarray(m["impact_velocity"])[:2])), m["ball_speed_mps"])
        for m in kicks(episodes, seed, gain)
    ]


def main() -> None:
    """Print the table and the next estimate of the gain."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=120)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--gain", type=float, default=None, help="ball_speed_gain to kick with (default: configured)")
    args = ap.parse_args()
    gain = EnvConfig().runner.planner.ball_speed_gain if args.gain is None else args.gain
    rows = np.array(measure(args.episodes, args.seed, gain))
    req, foot, ball = rows.T
    planned = req / gain
    print("| requested speed [m/s] | kicks | foot / planned | ball / foot | ball / requested |")
    print("| --- | --- | --- | --- | --- |")
    for lo, hi in ((0.0, 0.55), (0.55, 0.8), (0.8, 10.0)):
        s = (req >= lo) & (req < hi)
        if s.any():
            print(
                f"| {lo:.2f}-{min(hi, 1.0):.2f} | {s.sum()} | {np.median(foot[s] / planned[s]):.3f} | "
                f"{np.median(ball[s] / foot[s]):.3f} | {np.median(ball[s] / req[s]):.3f} |"
            )
    ratio = float(np.median(ball / req))
    spread = np.percentile(ball / req, [10, 90])
    print(
        f"| all | {len(req)} | {np.median(foot / planned):.3f} | {np.median(ball / foot):.3f} | {ratio:.3f} "
        f"(10-90 %: {spread[0]:.3f}-{spread[1]:.3f}) |"
    )
    print(f"\nkicked with ball_speed_gain = {gain:.3f}; next estimate {gain * ratio:.3f}")


if __name__ == "__main__":
    main()
