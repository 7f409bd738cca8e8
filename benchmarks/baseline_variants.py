"""What each part of the model-based kick's design buys: the kick with parts of it switched off.

Usage::

    .venv/bin/python benchmarks/baseline_variants.py [--episodes 100] [--seed 99] [--variants session3,window,...]

Runs the pure model-based kick (zero residual) on the same episodes (reset seeds of ``eval.benchmark``'s
``--seed``; 99 = validation episodes) in both benchmark conditions (nominal; randomized with the default
mismatch) and prints success rate, falls, aborted kicks, speed and direction error per variant:

- ``session3``: no strike window or follow-through, no impact model (the foot strikes at the requested
  speed), the servo damping fully cancelled (the kick before these three were added);
- ``window``: ``session3`` + the strike window and follow-through;
- ``window_gain``: + the calibrated impact model (``ball_speed_gain`` 1.14, calibrated for this servo target);
- ``damping``: + the servo damping kept (``damping_compensation`` 0.75): the kick shipped until session 6;
- ``default``: + the servo targets of the limbs in the air built on the commanded motion
  (``measured_blend`` 0.3, ``measured_blend_support`` 0.6; ``ball_speed_gain`` recalibrated to 1.26): the
  shipped kick.

All but ``default`` build the servo targets on the measured state alone (``measured_blend`` 1).

Falls count also after an aborted kick (the episode runs on with the targets held).
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from eval.benchmark import env_config, episode_seed, run_episode
from nao_kick_env.env import NaoKickEnv
from policies.residual import ZeroPolicy

VARIANTS = ("session3", "window", "window_gain", "damping", "default")
#: The impact gain calibrated for the servo targets on the measured state alone (before session 7).
GAIN_MEASURED_TARGETS = 1.14


def variant_config(name: str, condition: str):
    """The benchmark condition's environment configuration with the kick of variant ``name``."""
    if name not in VARIANTS:
        raise SystemExit(f"--variants: unknown variant {name!r}")
    cfg = env_config(condition, None)
    planner, controller = cfg.runner.planner, cfg.runner.controller
    if name != "default":
        controller = replace(controller, measured_blend=1.0, measured_blend_support=1.0)
        planner = replace(planner, ball_speed_gain=GAIN_MEASURED_TARGETS)
    if name in ("session3", "window", "window_gain"):
        controller = replace(controller, damping_compensation=1.0)
    if name in ("session3", "window"):
        planner = replace(planner, ball_speed_gain=1.0)
    if name == "session3":
        planner = replace(planner, strike_window=0.0, follow_through=0.0)
    return replace(cfg, runner=replace(cfg.runner, planner=planner, controller=controller))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    args = ap.parse_args()
    print("| variant | condition | success | falls | aborted | speed error [%] | direction error [deg] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name in args.variants.split(","):
        for condition in ("nominal", "randomized"):
            env = NaoKickEnv(variant_config(name, condition))
            policy = ZeroPolicy(env.action_space.shape[0])
            eps = []
            for i in range(args.episodes):
                e = run_episode(env, policy, episode_seed(args.seed, i))
                e["aborted"] = bool(env.sim.aborted)
                eps.append(e)
            print(
                f"| {name} | {condition} | {np.mean([e['success'] for e in eps]):.3f} | "
                f"{sum(e['fell'] for e in eps)} | {sum(e['aborted'] for e in eps)} | "
                f"{np.nanmean([e['speed_error_pct'] for e in eps]):.1f} | "
                f"{np.nanmean([e['direction_error_deg'] for e in eps]):.2f} |",
                flush=True,
            )
            env.close()


if __name__ == "__main__":
    main()
