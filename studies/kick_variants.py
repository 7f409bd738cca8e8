"""What each part of the model-based kick's design buys: the kick with parts of it switched off.

Usage::

    python -m studies.kick_variants [--episodes 100] [--seed 99] [--variants no_window_no_impact,strike_window,...]

Runs the pure model-based kick (zero residual) on the same episodes (reset seeds of the benchmark's ``--seed``,
``eval.episodes.episode_seed``; 99 = validation episodes; from the standing stance, no step first) in both
benchmark conditions (nominal; randomized with the default mismatch) and prints success rate, falls, aborted
kicks, speed and direction error per variant. Each variant adds one part to the one before it:

- ``no_window_no_impact``: no strike window or follow-through, no impact model (the foot strikes at the
  requested speed), the servo damping fully cancelled (``damping_compensation`` 1);
- ``strike_window``: + the strike window and follow-through;
- ``impact_model``: + the impact model, with the gain calibrated for servo targets on the measured state
  (``GAIN_MEASURED_TARGETS``);
- ``servo_damping``: + the servo damping kept (the configured ``damping_compensation``);
- ``shipped``: + the servo targets of the limbs in the air built on the reference (commanded) state (the
  configured ``measured_blend``, ``measured_blend_support`` and ``ball_speed_gain``): the configured kick.

All but ``shipped`` build the servo targets on the measured state alone (``measured_blend`` 1).

Falls count also after an aborted kick (the episode runs on with the targets held).
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from eval.episodes import env_config, episode_seed, run_episode
from nao_kick_env.env import NaoKickEnv
from policies.residual import ZeroPolicy

#: The variants, each with one part more than the one before, and the label the table prints.
VARIANTS = {
    "no_window_no_impact": "no strike window, no impact model",
    "strike_window": "+ strike window and follow-through",
    "impact_model": "+ impact model",
    "servo_damping": "+ servo damping kept",
    "shipped": "servo targets on the reference state (shipped)",
}
#: The impact gain (``ball_speed_gain``, the same for every direction and speed) calibrated for servo targets
#: on the measured state alone (``measured_blend`` 1; ``studies.impact_calibration``).
GAIN_MEASURED_TARGETS = 1.14


def variant_config(name: str, condition: str):
    """The benchmark condition's environment configuration with the kick of variant ``name``."""
    if name not in VARIANTS:
        raise SystemExit(f"--variants: unknown variant {name!r}, expected some of {list(VARIANTS)}")
    parts = list(VARIANTS).index(name)  # the parts added to the first variant
    cfg = env_config(condition, None, steps=False)
    planner, controller = cfg.runner.planner, cfg.runner.controller
    if parts < 4:  # servo targets on the measured state alone
        controller = replace(controller, measured_blend=1.0, measured_blend_support=1.0)
        flat = tuple((1.0,) * len(planner.gain_speed_knots_mps) for _ in planner.gain_angle_knots_deg)
        planner = replace(planner, ball_speed_gain=GAIN_MEASURED_TARGETS, gain_factors=flat, gain_factor_no_window=1.0)
    if parts < 3:  # servo damping fully cancelled
        controller = replace(controller, damping_compensation=1.0)
    if parts < 2:  # no impact model
        planner = replace(planner, ball_speed_gain=1.0)
    if parts < 1:  # no strike window, no follow-through
        planner = replace(planner, strike_window=0.0, follow_through=0.0)
    return replace(cfg, runner=replace(cfg.runner, planner=planner, controller=controller))


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed (99: the validation episodes)")
    ap.add_argument("--variants", default=",".join(VARIANTS), help=f"comma-separated subset of {list(VARIANTS)}")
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
                e["aborted"] = bool(env.sim.engine.aborted)
                eps.append(e)
            print(
                f"| {VARIANTS[name]} | {condition} | {np.mean([e['success'] for e in eps]):.3f} | "
                f"{sum(e['fell'] for e in eps)} | {sum(e['aborted'] for e in eps)} | "
                f"{np.nanmean([e['speed_error_pct'] for e in eps]):.1f} | "
                f"{np.nanmean([e['direction_error_deg'] for e in eps]):.2f} |",
                flush=True,
            )
            env.close()


if __name__ == "__main__":
    main()
