"""The kick at fixed actuation latencies: where the controller fails and where the residual helps or hurts.

Usage::

    python -m studies.latency_sweep --latencies 0,10,16,18,20,22,24 --episodes 20 [--seed 99]
    python -m studies.latency_sweep --policy policies/trained/residual_ppo --latencies 16,18,20
    python -m studies.latency_sweep --velocity-lead 0.5 --latencies 20
    python -m studies.latency_sweep --measured-blend 1 --latencies 20

Every episode has only the latency of the default mismatch switched on, at the given value [ms] instead of a
draw from its range (``studies.mismatch_sources``'s ``latency`` source otherwise); the episodes are the reset
seeds of the benchmark's ``--seed`` (99: validation), kicked from the standing stance (no step first). Prints
per latency: the model-based kick's success, speed error [%], median ball/requested speed, direction error
[deg], falls and the episodes with a failed QP; with ``--policy`` the same for the residual policy on the same
episodes and the paired speed-error difference residual - model-based with its 95 % bootstrap interval.
``--velocity-lead`` and ``--measured-blend`` set those ``ControllerConfig`` fields for both (default: the
configuration's own).
"""

from __future__ import annotations

import argparse
from dataclasses import replace

import numpy as np

from eval.episodes import env_config, episode_seed, run_episode
from eval.stats import paired
from nao_kick_env.env import NaoKickEnv
from policies.residual import ZeroPolicy, load_policy
from studies.mismatch_sources import evaluate, source_config


def run(latency_ms: float, episodes: int, seed: int, policy_dir: str | None, controller: dict) -> list[dict]:
    """Episodes at one fixed latency: the model-based kick, or the residual policy of ``policy_dir``.

    ``controller``: ``ControllerConfig`` fields to override.
    """
    cfg = env_config("randomized", policy_dir, steps=False)
    lat = latency_ms / 1000.0
    ctrl = replace(cfg.runner.controller, **controller)
    cfg = replace(cfg, randomization=replace(source_config("latency"), latency=(lat, lat)),
                  runner=replace(cfg.runner, controller=ctrl))  # fmt: skip
    env = NaoKickEnv(cfg)
    policy = ZeroPolicy(env.action_space.shape[0]) if policy_dir is None else load_policy(policy_dir)
    return [run_episode(env, policy, episode_seed(seed, i)) for i in range(episodes)]


def row(eps: list[dict]) -> str:
    """Table cells of one controller's episodes."""
    r = evaluate(eps)
    return (
        f"{r['kicked']} / {r['kicked'] + r['refused']} | {r['success']:.2f} | {r['speed_err_pct']:.1f} | "
        f"{r['ratio_median']:.3f} | "
        f"{r['direction_err_deg']:.2f} | {r['falls']} | {r['controller_failures']}"
    )


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--latencies", default="0,10,16,18,20,22,24", help="comma-separated latencies [ms]")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed (99: the validation episodes)")
    ap.add_argument("--policy", default=None, help="run directory of a residual policy to compare")
    ap.add_argument("--velocity-lead", type=float, default=None, help="ControllerConfig.velocity_lead")
    ap.add_argument("--measured-blend", type=float, default=None, help="ControllerConfig.measured_blend")
    args = ap.parse_args()
    fields = {"velocity_lead": args.velocity_lead, "measured_blend": args.measured_blend}
    controller = {k: v for k, v in fields.items() if v is not None}
    head = (
        "kicked / requests | success | speed error [%] | ball/requested (median) | direction [deg] | falls | QP failed"
    )
    print(f"| latency [ms] | controller | {head} |\n|" + " --- |" * 9)
    for text in args.latencies.split(","):
        lat = float(text)
        base = run(lat, args.episodes, args.seed, None, controller)
        print(f"| {lat:g} | model-based | {row(base)} |", flush=True)
        if args.policy:
            res = run(lat, args.episodes, args.seed, args.policy, controller)
            d = paired(base, res, np.random.default_rng(0))["speed_error_pct"]
            print(f"| {lat:g} | residual | {row(res)} | speed error {d['mean']:+.1f} "
                  f"[{d['ci95'][0]:+.1f}, {d['ci95'][1]:+.1f}] |", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()
