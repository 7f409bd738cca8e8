"""Which part of the model mismatch costs the model-based kick what: one mismatch source at a time.

Usage::

    python -m studies.mismatch_sources --episodes 80 --seed 99 [--sources none,all,ball]
    python -m studies.mismatch_sources --policy policies/trained/residual_ppo --sources all,all_but_ball

Runs the pure model-based kick (zero residual) on the same episodes (reset seeds of the benchmark's ``--seed``,
``eval.episodes.episode_seed``; kicked from the standing stance, no step first) with only one source of
``RandomizationConfig`` switched on, and prints per source: success rate, falls, speed error [%], direction
error [deg], the ball/requested speed ratio (mean and spread) and the episodes with a controller failure.
``noise`` (sensor noise) reaches only the policy's observation, so it leaves the model-based kick unchanged.

With ``--policy`` the residual policy kicks the same episodes too (in the environment its run config builds,
with the source's mismatch) and the paired differences residual - model-based are printed with 95 %
bootstrap intervals (``eval.stats.paired``).
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from eval.episodes import env_config, episode_seed, run_episode
from eval.stats import paired
from nao_kick_env.config import EnvConfig, RandomizationConfig
from nao_kick_env.env import NaoKickEnv
from policies.residual import ZeroPolicy

_OFF = dict(mass=0.0, com=0.0, friction=0.0, stall_torque=0.0, no_load_speed=0.0, gear_efficiency=(0.5, 0.5),
            servo_gains=0.0, rotor_inertia=(1.0, 1.0), joint_friction=(1.0, 1.0), latency=(0.0, 0.0),
            joint_angle_noise=0.0, joint_velocity_noise=0.0, gyro_noise=0.0, imu_noise=0.0,
            ball_position=0.0)  # fmt: skip
_GROUPS = {
    "none": (), "mass_com": ("mass", "com"), "friction": ("friction",),
    "servo": ("stall_torque", "no_load_speed", "gear_efficiency", "servo_gains", "rotor_inertia", "joint_friction"),
    "latency": ("latency",),
    "noise": ("joint_angle_noise", "joint_velocity_noise", "gyro_noise", "imu_noise"),
    "ball": ("ball_position",), "all": tuple(_OFF), "all_but_ball": tuple(k for k in _OFF if k != "ball_position"),
}  # fmt: skip


def source_config(name: str) -> RandomizationConfig:
    """The default mismatch with only the fields of source ``name`` on."""
    full = dataclasses.asdict(RandomizationConfig())
    on = {k: tuple(full[k]) if isinstance(full[k], list) else full[k] for k in _GROUPS[name]}
    return RandomizationConfig(**{**_OFF, **on})


def run_source(name: str, episodes: int, seed: int, policy_dir: str | None = None) -> list[dict]:
    """Episodes with one mismatch source on: the model-based kick, or the residual policy of ``policy_dir``."""
    from dataclasses import replace

    if policy_dir is None:
        env = NaoKickEnv(EnvConfig(randomize=True, randomization=source_config(name)))
        policy = ZeroPolicy(env.action_space.shape[0])
    else:
        from policies.residual import load_policy

        env = NaoKickEnv(replace(env_config("randomized", policy_dir, steps=False), randomization=source_config(name)))
        policy = load_policy(policy_dir)
    return [run_episode(env, policy, episode_seed(seed, i)) for i in range(episodes)]


def evaluate(eps: list[dict]) -> dict:
    """Figures of one controller's kicked episodes (a request the planner refused is counted apart)."""
    refused = sum(bool(e.get("refused")) for e in eps)
    eps = [e for e in eps if not e.get("refused")]
    ratio = np.array([e["ball_speed_mps"] / e["requested_speed_mps"] if e["ball_touched"] else np.nan for e in eps])
    return {
        "success": float(np.mean([e["success"] for e in eps])),
        "falls": int(sum(e["fell"] for e in eps)),
        "speed_err_pct": float(np.nanmean([e["speed_error_pct"] for e in eps])),
        "direction_err_deg": float(np.nanmean([e["direction_error_deg"] for e in eps])),
        "ratio_mean": float(np.nanmean(ratio)),
        "ratio_median": float(np.nanmedian(ratio)),
        "ratio_sd": float(np.nanstd(ratio)),
        "controller_failures": int(sum(e["controller_failure"] for e in eps)),
        "refused": refused,
        "kicked": len(eps),
    }


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=80)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed (99: the validation episodes)")
    ap.add_argument("--sources", default=",".join(_GROUPS), help=f"comma-separated subset of {list(_GROUPS)}")
    ap.add_argument("--policy", default=None, help="run directory of a residual policy to compare")
    args = ap.parse_args()
    print("| source | success | falls | speed error [%] | direction error [deg] | ball/requested speed | "
          "controller failures |\n| --- | --- | --- | --- | --- | --- | --- |")  # fmt: skip
    for name in args.sources.split(","):
        if name not in _GROUPS:
            raise SystemExit(f"--sources: unknown source {name!r}, expected some of {list(_GROUPS)}")
        base = run_source(name, args.episodes, args.seed)
        r = evaluate(base)
        print(f"| {name} | {r['success']:.3f} | {r['falls']} | {r['speed_err_pct']:.1f} | "
              f"{r['direction_err_deg']:.2f} | {r['ratio_mean']:.2f} ± {r['ratio_sd']:.2f} | "
              f"{r['controller_failures']} |", flush=True)  # fmt: skip
        if args.policy:
            diff = paired(base, run_source(name, args.episodes, args.seed, args.policy), np.random.default_rng(0))
            keys = ("success", "fell", "speed_error_pct", "direction_error_deg")
            text = ", ".join(f"{k} {diff[k]['mean']:+.3g} [{diff[k]['ci95'][0]:+.3g}, {diff[k]['ci95'][1]:+.3g}]"
                             for k in keys)  # fmt: skip
            print(f"|   residual - model-based: {text} |", flush=True)


if __name__ == "__main__":
    main()
