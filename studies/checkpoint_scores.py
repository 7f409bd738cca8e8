"""Score one checkpoint of a training run against the model-based kick on validation episodes.

Usage::

    python -m studies.checkpoint_scores RUN_DIR STEPS --condition randomized --episodes 60 [--seed 99]

``STEPS`` names ``RUN_DIR/checkpoints/ckpt_<STEPS>_steps.zip`` (and its ``ckpt_vecnormalize_...pkl``), or
``final`` for ``model.zip``. Both controllers kick the same episodes (reset seeds of the benchmark's
``--seed``; 99 = the validation episodes used to compare runs, never the test seed 0) in the environment
the run's config builds. Prints the means of both and the paired differences residual - model-based with
the benchmark's 95 % bootstrap intervals (``eval.stats.paired``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from eval.episodes import env_config, episode_seed, run_episode
from eval.stats import paired
from nao_kick_env.env import NaoKickEnv
from policies.residual import ZeroPolicy, load_policy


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
        model, stats = "model.zip", "vecnormalize.pkl"
    else:
        model = f"checkpoints/ckpt_{args.steps}_steps.zip"
        stats = f"checkpoints/ckpt_vecnormalize_{args.steps}_steps.pkl"
    if not (args.run / stats).exists():
        raise SystemExit(f"no observation statistics {args.run / stats}")
    residual = load_policy(args.run, model, stats)
    env = NaoKickEnv(env_config(args.condition, str(args.run)))
    zero = ZeroPolicy(env.action_space.shape[0])
    seeds = [episode_seed(args.seed, i) for i in range(args.episodes)]
    base = [run_episode(env, zero, s) for s in seeds]
    res = [run_episode(env, residual, s) for s in seeds]
    keys = ("success", "fell", "speed_error_pct", "direction_error_deg", "controller_failure")
    means = {key: [round(float(np.nanmean([float(e[key]) for e in eps])), 3) for eps in (base, res)] for key in keys}
    diff = paired(base, res, np.random.default_rng(0))
    print(json.dumps({"run": str(args.run), "steps": args.steps, "condition": args.condition,
                      "episodes": args.episodes, "model_based_vs_residual": means, "paired": diff}))  # fmt: skip


if __name__ == "__main__":
    main()
