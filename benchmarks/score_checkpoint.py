"""Score one checkpoint of a training run against the model-based kick on validation episodes.

Usage::

    .venv/bin/python benchmarks/score_checkpoint.py RUN_DIR STEPS --condition randomized --episodes 60 [--seed 99]

``STEPS`` names ``RUN_DIR/checkpoints/ckpt_<STEPS>_steps.zip`` (and its ``ckpt_vecnormalize_...pkl``), or
``final`` for ``model.zip``. Both controllers kick the same episodes (reset seeds of ``eval.benchmark``'s
``--seed``; 99 = the validation episodes used to compare runs, never the test seed 0) in the environment
the run's config builds. Prints the means of both and the paired differences residual - model-based of the
speed and direction errors with normal 95 % half-widths.
"""

from __future__ import annotations

import argparse
import json
import pickle
from pathlib import Path

import numpy as np
from stable_baselines3 import PPO

from eval.benchmark import env_config, episode_seed, run_episode
from nao_kick_env.env import NaoKickEnv
from policies.residual import ResidualPolicy, ZeroPolicy


def main() -> None:
    """Print the scores."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path)
    ap.add_argument("steps")
    ap.add_argument("--condition", choices=("nominal", "randomized"), default="randomized")
    ap.add_argument("--episodes", type=int, default=60)
    ap.add_argument("--seed", type=int, default=99)
    args = ap.parse_args()
    if args.steps == "final":
        model, stats = args.run / "model.zip", args.run / "vecnormalize.pkl"
    else:
        ck = args.run / "checkpoints"
        model, stats = ck / f"ckpt_{args.steps}_steps.zip", ck / f"ckpt_vecnormalize_{args.steps}_steps.pkl"
    with stats.open("rb") as fh:
        vn = pickle.load(fh)
    residual = ResidualPolicy(PPO.load(str(model), device="cpu"), vn.obs_rms.mean, vn.obs_rms.var, vn.clip_obs,
                              vn.epsilon)  # fmt: skip
    env = NaoKickEnv(env_config(args.condition, str(args.run)))
    zero = ZeroPolicy(env.action_space.shape[0])
    pairs = []
    for i in range(args.episodes):
        s = episode_seed(args.seed, i)
        pairs.append((run_episode(env, zero, s), run_episode(env, residual, s)))
    out = {}
    for key in ("success", "fell", "speed_error_pct", "direction_error_deg", "controller_failure"):
        out[key] = [round(float(np.nanmean([float(p[j][key]) for p in pairs])), 3) for j in (0, 1)]
    for key in ("speed_error_pct", "direction_error_deg"):
        d = np.array([p[1][key] - p[0][key] for p in pairs], float)
        d = d[np.isfinite(d)]
        out[f"paired_{key}"] = [round(float(d.mean()), 2), round(float(1.96 * d.std() / np.sqrt(d.size)), 2)]
    print(json.dumps({"run": str(args.run), "steps": args.steps, "condition": args.condition,
                      "episodes": args.episodes, "model_based_vs_residual": out}))  # fmt: skip


if __name__ == "__main__":
    main()
