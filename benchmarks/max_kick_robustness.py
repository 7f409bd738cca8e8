"""Falls of the strongest kicks under the model mismatch: each direction's kick at 90 % of its strength.

Usage::

    python benchmarks/max_kick_robustness.py --strength out/max_kick [--episodes 100] [--directions 0 45 ...]

Reads ``max_kick.json`` of ``benchmarks/max_kick.py`` (the strongest requested ball speed per kicking foot and
direction kicked as asked on the nominal model, and the ball place it was kicked at) and kicks, per foot and
direction, the request at 90 % of that speed at the same place in ``--episodes`` episodes of the benchmark's
``randomized`` condition (a model mismatch drawn per episode; a step of the support foot first where the stance
needs one, as in ``max_kick.py``), the model-based kick alone. Prints per foot and direction the kicked
episodes, the falls with their Wilson 95 % interval and the successes, then all together; a request the planner
refuses under an episode's measured stance is counted as refused, not as a fall.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from eval.episodes import env_config, episode_seed, with_steps
from eval.stats import wilson
from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import KickRequest, PlannerError
from nao_kick_env.env import NaoKickEnv

#: Share of each direction's strength that is kicked under the mismatch.
SHARE = 0.9


def make_env() -> NaoKickEnv:
    """The ``randomized`` benchmark environment with steps enabled (``max_kick.py``'s planner)."""
    return NaoKickEnv(with_steps(env_config("randomized", None)))


def kick(env: NaoKickEnv, request: KickRequest, seed: int) -> dict:
    """One zero-residual episode of ``request``: ``refused``, ``fell``, ``success``."""
    try:
        env.reset(seed=seed, options={"request": request})
    except (ValueError, PlannerError):  # infeasible from this episode's settled stance, or its plan failed its check
        return {"refused": True, "fell": False, "success": False}
    zero = np.zeros(env.action_space.shape)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(zero)
        done = terminated or truncated
    outcome = env.sim.metrics.outcome(env.sim)
    return {"refused": False, "fell": bool(env.sim.fell), "success": bool(outcome is not None and outcome.success())}


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strength", type=Path, required=True, help="directory with max_kick.py's max_kick.json")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed of the episodes' reset seeds")
    ap.add_argument("--directions", type=float, nargs="+", default=None, help="a subset of the directions [deg]")
    args = ap.parse_args(argv)
    rows = json.loads((args.strength / "max_kick.json").read_text())
    if args.directions is not None:
        rows = [r for r in rows if r["direction_deg"] in args.directions]
    env = make_env()
    t0 = time.perf_counter()
    total = {"kicked": 0, "fell": 0, "refused": 0}
    print("| foot | direction [deg] | requested [m/s] | kicked | refused | fell [95 % CI] | successful |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for row in rows:
        strength = (row.get("kicked") or {}).get("speed_mps")
        if strength is None:
            print(f"| {row['foot']} | {row['direction_deg']:+.0f} | - | no strength on the nominal model | | | |")
            continue
        speed, (x, y) = SHARE * strength, row["kicked"]["place"]
        a = np.radians(row["direction_deg"])
        request = KickRequest(ball=[x, y, BALL_RADIUS], velocity=[speed * np.cos(a), speed * np.sin(a), 0.0],
                              foot=row["foot"])  # fmt: skip
        runs = [kick(env, request, episode_seed(args.seed, i)) for i in range(args.episodes)]
        kicked = [r for r in runs if not r["refused"]]
        fell = sum(r["fell"] for r in kicked)
        lo, hi = wilson(fell, len(kicked))
        print(f"| {row['foot']} | {row['direction_deg']:+.0f} | {speed:.2f} | {len(kicked)} | "
              f"{len(runs) - len(kicked)} | {fell} [{100 * lo:.1f}, {100 * hi:.1f} %] | "
              f"{sum(r['success'] for r in kicked)} |", flush=True)  # fmt: skip
        total["kicked"] += len(kicked)
        total["fell"] += fell
        total["refused"] += len(runs) - len(kicked)
    lo, hi = wilson(total["fell"], total["kicked"])
    print(f"\nall: kicked {total['kicked']}, refused {total['refused']}, fell {total['fell']} "
          f"[{100 * lo:.1f}, {100 * hi:.1f} %]; {time.perf_counter() - t0:.0f} s")  # fmt: skip
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
