"""Open-loop replay: what the kick loses when its servo targets are played back without the controller.

Usage::

    python -m studies.open_loop_replay --episodes 40 --seed 99

An exported kick motion (``nao-kick kick --export-motion``) is a fixed list of servo targets: played on a
robot, nothing closes the loop. This study measures what that costs. For each episode ``i`` (reset seed
``eval.episodes.episode_seed(seed, i)`` of ``NaoKickRandomized-v0``, the benchmark's model-based randomized
episode: its kick request and its model mismatch; kicked from the standing stance, as an exported motion
holds no step):

- closed loop, nominal: the model-based kick of the request on the nominal model; its targets are recorded
  (:attr:`~nao_kick_env.runner.KickSimulation.sent_targets`, what ``--export-motion`` writes);
- open loop, nominal: those targets replayed tick by tick on the nominal model (``nao_kick_env.motion.replay``);
- closed loop, randomized: the model-based kick under the episode's mismatch (``eval.episodes.run_episode``);
- open loop, randomized: the nominal targets replayed under the same mismatch (same latency, ball offset,
  masses, friction and servos; the settling before the kick is the engine's, as for the closed loop).

Prints per row: falls, success (Wilson 95 % intervals), mean direction error [deg], mean speed error [%]
(bootstrap 95 % intervals), the median ball/requested speed, and the paired differences open - closed
loop under the mismatch (``eval.stats.paired``); and how many nominal replays repeat the closed-loop ball
velocity bit for bit.
"""

from __future__ import annotations

import argparse

import numpy as np

from eval.episodes import env_config, episode_seed, run_episode
from eval.stats import paired, summarize
from nao_kick_env.env import NaoKickEnv
from nao_kick_env.motion import replay
from nao_kick_env.runner import KickSimulation, run_kick
from policies.residual import ZeroPolicy

ROWS = (
    ("nominal", "closed loop"),
    ("nominal", "open loop"),
    ("randomized", "closed loop"),
    ("randomized", "open loop"),
)


def figures(sim: KickSimulation, result: dict, seed: int) -> dict:
    """One kick's figures in the fields of ``eval.episodes.run_episode`` that ``eval.stats`` reads."""
    outcome = sim.metrics.outcome(sim)
    return {
        "seed": seed,
        "fell": outcome.fell,
        "ball_touched": bool(result["ball_touched"]),
        "success": bool(outcome.success()),
        "direction_error_deg": np.nan if outcome.direction_error_deg is None else outcome.direction_error_deg,
        "speed_error_pct": np.nan if outcome.speed_error is None else 100 * outcome.speed_error,
        "ball_speed_mps": result["ball_speed_mps"],
        "requested_speed_mps": outcome.requested_speed,
        "foot_tracking_rmse_m": result["foot_tracking_rmse_m"],
        "controller_failure": bool(result["qp_failures"] > 0 or result["aborted"]),
        "ball_velocity": result["ball_velocity"],
    }


def episode(env: NaoKickEnv, nominal: KickSimulation, seed: int) -> dict[tuple[str, str], dict]:
    """The four kicks of one episode (see the module docstring), by ``(model, loop)``."""
    out = {("randomized", "closed loop"): run_episode(env, ZeroPolicy(env.action_space.shape[0]), seed)}
    request = env.request
    result, _ = run_kick(request, sim=nominal)
    out["nominal", "closed loop"] = figures(nominal, result, seed)
    targets = np.array(nominal.sent_targets)
    out["nominal", "open loop"] = figures(nominal, replay(nominal, request, targets), seed)
    sim = env.sim  # still holds the episode's mismatch
    out["randomized", "open loop"] = figures(sim, replay(sim, request, targets), seed)
    return out


def ci(cell: dict, scale: float = 1.0, digits: int = 2) -> str:
    """``mean [lo, hi]`` of a summary cell."""
    lo, hi = cell["ci95"]
    return f"{scale * cell['mean']:.{digits}f} [{scale * lo:.{digits}f}, {scale * hi:.{digits}f}]"


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=40)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed (99: the validation episodes)")
    args = ap.parse_args()
    env = NaoKickEnv(env_config("randomized", None, steps=False))
    nominal = KickSimulation(env.config.runner)
    eps: dict[tuple[str, str], list[dict]] = {row: [] for row in ROWS}
    for i in range(args.episodes):
        for row, figs in episode(env, nominal, episode_seed(args.seed, i)).items():
            eps[row].append(figs)
    env.close()
    rng = np.random.default_rng(0)
    print("| model | targets | falls | success | direction error [deg] | speed error [%] | ball/requested speed "
          "(median) |\n| --- | --- | --- | --- | --- | --- | --- |")  # fmt: skip
    for model, loop in ROWS:
        e = eps[model, loop]
        s = summarize(e, rng)
        ratio = np.median([x["ball_speed_mps"] / x["requested_speed_mps"] for x in e])
        print(f"| {model} | {loop} | {ci(s['fall_rate'])} | {ci(s['success_rate'])} | "
              f"{ci(s['direction_error_deg_mean'], digits=1)} | {ci(s['speed_error_pct_mean'], digits=1)} | "
              f"{ratio:.3f} |")  # fmt: skip
    d = paired(eps["randomized", "closed loop"], eps["randomized", "open loop"], rng)
    print(f"\nrandomized, open - closed loop over {d['episodes']} paired episodes (95 % bootstrap):")
    for field, name in (("fell", "falls"), ("success", "success"), ("direction_error_deg", "direction error [deg]"),
                        ("speed_error_pct", "speed error [%]")):  # fmt: skip
        print(f"  {name}: {ci(d[field])}")
    same = sum(o["ball_velocity"] == c["ball_velocity"] and o["fell"] == c["fell"]
               for o, c in zip(eps["nominal", "open loop"], eps["nominal", "closed loop"], strict=True))  # fmt: skip
    print(f"nominal replays with the closed loop's ball velocity bit for bit: {same} / {args.episodes}")


if __name__ == "__main__":
    main()
