"""How the kicks after a step bear the model mismatch: falls of the model-based kick with steps, by kind of kick.

Usage::

    python -m studies.step_robustness [--episodes 200] [--seed 99] [--condition randomized] [--lower 0.01]

Runs the model-based kick (zero residual) on the benchmark's episodes of ``--seed`` (99: the validation
episodes) in one benchmark condition, with ``StepConfig.enabled`` on (a step of the support foot first where
the stance cannot make the kick), and prints the requests refused and, for the kicks from the standing stance
and the kicks after a step apart, the kicked episodes and their falls with the Wilson 95 % interval: whether
the kicks after a step bear the mismatch as those from the stance do (docs/results.md, *Coverage of the
workspace*).
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from eval.episodes import CONDITIONS, env_config, episode_seed, run_episode, with_steps
from eval.stats import wilson
from nao_kick_env.env import NaoKickEnv


def run(episodes: int, seed: int, condition: str, lower: float | None = None) -> Counter:
    """Counts of ``refused`` and of ``(kind, fell)`` over the episodes, kind ``"stance"`` or ``"step"``.

    ``lower``: ``StepConfig.lower`` [m] instead of the default.
    """
    env = NaoKickEnv(with_steps(env_config(condition, None), **({} if lower is None else {"lower": lower})))
    counts: Counter = Counter()
    for i in range(episodes):
        e = run_episode(env, lambda obs: np.zeros(env.action_space.shape), episode_seed(seed, i))
        if e["refused"]:
            counts["refused"] += 1
        else:
            counts[("step" if e["stepped"] else "stance", bool(e["fell"]))] += 1
    env.close()
    return counts


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--condition", choices=CONDITIONS, default="randomized")
    ap.add_argument("--lower", type=float, default=None, help="StepConfig.lower [m] instead of the default")
    args = ap.parse_args(argv)
    c = run(args.episodes, args.seed, args.condition, args.lower)
    print(f"{args.episodes} requests, seed {args.seed}, {args.condition}; refused: {c['refused']}\n")
    print("| kick | kicked | fell [95 % CI] |")
    print("| --- | --- | --- |")
    for kind, label in (("stance", "from the standing stance"), ("step", "after a step")):
        fell, kicked = c[(kind, True)], c[(kind, True)] + c[(kind, False)]
        lo, hi = wilson(fell, kicked)
        print(f"| {label} | {kicked} | {fell} [{100 * lo:.1f}, {100 * hi:.1f} %] |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
