"""How well the ball's impact is resolved in time: the ball / foot speed ratio over the validation kicks.

Usage::

    python -m studies.impact_resolution --episodes 50 --seed 99

Runs the pure model-based kick (nominal model) on the benchmark's episodes of ``--seed`` (99: validation) with the
scene's 2 ms timestep and the impact subdivided into 1 (off), 4 and 8 substeps (``RunnerConfig.impact_substeps``),
and with the whole simulation at 0.5 ms and at 0.25 ms (the reference: the subdivided step). Prints per
variant: the ball / foot speed ratio at the first contact (mean, sd), the ball / requested speed (median,
sd), the mean speed error, and the wall time per episode. Kicks whose foot met the ball below half its
planned speed (grazes at the outward corner) are left out of the ratios.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from studies.impact_calibration import kicks  # the same nominal validation kicks


def run_variant(substeps: int, timestep: float, episodes: int, seed: int) -> dict:
    """The kick figures of one resolution variant (``timestep`` [s], the scene's 2 ms or finer)."""
    ball_foot, ball_req = [], []
    t0 = time.perf_counter()
    for m in kicks(episodes, seed, impact_substeps=substeps, timestep=timestep):
        planned = np.array(m["planned_impact_velocity"])
        foot = float(np.array(m["impact_velocity"]) @ planned / np.linalg.norm(planned))
        if foot < 0.5 * np.linalg.norm(planned):
            continue
        ball_foot.append(m["ball_speed_mps"] / foot)
        ball_req.append(m["ball_speed_mps"] / m["requested_speed_mps"])
    wall = (time.perf_counter() - t0) / episodes
    bf, br = np.array(ball_foot), np.array(ball_req)
    return {
        "kicks": len(bf), "ball_foot_mean": bf.mean(), "ball_foot_sd": bf.std(), "ball_req_median": np.median(br),
        "ball_req_sd": br.std(), "speed_error_pct": 100 * np.mean(np.abs(br - 1)), "wall_s": wall,
    }  # fmt: skip


def main() -> None:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=50)
    ap.add_argument("--seed", type=int, default=99, help="benchmark seed (99: the validation episodes)")
    args = ap.parse_args()
    variants = [("2 ms, no subdivision", 1, 0.002), ("2 ms, 4 impact substeps", 4, 0.002),
                ("2 ms, 8 impact substeps (default)", 8, 0.002), ("0.5 ms throughout", 1, 0.0005),
                ("0.25 ms throughout", 1, 0.00025)]  # fmt: skip
    print(
        "| simulation | kicks | ball/foot mean | ball/foot sd | ball/requested median | ball/requested sd "
        "| speed error [%] | wall per episode [s] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, k, dt in variants:
        r = run_variant(k, dt, args.episodes, args.seed)
        print(
            f"| {name} | {r['kicks']} | {r['ball_foot_mean']:.3f} | {r['ball_foot_sd']:.3f} | "
            f"{r['ball_req_median']:.3f} | {r['ball_req_sd']:.3f} | {r['speed_error_pct']:.1f} | {r['wall_s']:.2f} |"
        )


if __name__ == "__main__":
    main()
