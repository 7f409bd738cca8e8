"""Where the randomized benchmark's errors come from, per episode: the draw against the error.

Usage::

    python -m studies.mismatch_attribution [--results eval/results] [--seed 0]

Reads ``DIR/episodes.json`` of an ``eval.benchmark`` run (``--seed`` must be that run's seed), resets the
randomized environment with every episode's seed to recover its draw (no episode is re-run: the draw is made
at reset; each recovered request is checked against the recorded one), and prints for both controllers:

- the signed direction error [deg] regressed on the ball offset across the kick (mirrored for the right
  foot: + is outward), the latency and the requested direction: slope, and the share of the variance the
  ball offset alone explains;
- speed and direction error per latency band, with the paired difference residual - model-based and its
  95 % bootstrap interval.

The ball offset is not observable to either controller (the planner and the actor see the perceived ball),
so the part of the error it explains is out of reach of any residual policy.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from eval.episodes import env_config, episode_seed
from eval.stats import paired
from nao_kick.outcome import angle_difference_deg
from nao_kick_env.env import NaoKickEnv

BANDS_MS = ((0, 4), (6, 10), (12, 16), (18, 20))


def signed_direction(e: dict) -> float:
    """Ball direction minus requested direction [deg], wrapped to (-180, 180]."""
    return angle_difference_deg(e["ball_direction_deg"], e["requested_direction_deg"])


def draws(episodes: list[dict]) -> dict[int, dict]:
    """Each randomized episode's latency [ms] and ball offset [mm] (kick frame; y mirrored for the right foot)."""
    env = NaoKickEnv(env_config("randomized", None))
    out = {}
    for e in episodes:
        _, info = env.reset(seed=e["seed"])
        v = np.asarray(info["request"]["velocity"])
        if not np.isclose(float(np.linalg.norm(v[:2])), e["requested_speed_mps"], rtol=1e-9, atol=0):
            raise RuntimeError(f"episode {e['seed']}: the recovered request is not the recorded one (other --seed?)")
        mirror = 1.0 if info["request"]["foot"] == "left" else -1.0
        r = info["randomization"]
        off = np.asarray(r["ball_offset_m"]) * 1000.0
        out[e["seed"]] = {"latency_ms": r["latency_s"] * 1000.0, "ball_x_mm": off[0], "ball_y_out_mm": mirror * off[1],
                          "mirror": mirror}  # fmt: skip
    env.close()
    return out


def main() -> None:
    """Print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="eval/results", help="an eval.benchmark output directory")
    ap.add_argument("--seed", type=int, default=0, help="that benchmark run's --seed (its reset seeds are checked)")
    args = ap.parse_args()
    episodes = json.loads((Path(args.results) / "episodes.json").read_text())
    by = {c: {e["seed"]: e for e in episodes if e["condition"] == "randomized" and e["controller"] == c}
          for c in ("model_based", "residual")}  # fmt: skip
    seeds = sorted(by["model_based"])
    if seeds != [episode_seed(args.seed, i) for i in range(len(seeds))]:
        raise SystemExit(f"{args.results}: its episodes are not those of benchmark --seed {args.seed}")
    has_residual = sorted(by["residual"]) == seeds
    d = draws([by["model_based"][s] for s in seeds])
    lat = np.array([d[s]["latency_ms"] for s in seeds])
    by_out = np.array([d[s]["ball_y_out_mm"] for s in seeds])
    bx = np.array([d[s]["ball_x_mm"] for s in seeds])
    mirror = np.array([d[s]["mirror"] for s in seeds])
    print(f"{len(seeds)} randomized episodes of {args.results}\n")
    print("Signed direction error (outward +) against the draw (least squares):\n")
    print(
        "| controller | deg per mm ball offset across | deg per mm along | deg per ms latency | "
        "variance explained by the ball offset alone | by all three + requested direction |"
    )
    print("| --- | --- | --- | --- | --- | --- |")
    controllers = ("model_based", "residual") if has_residual else ("model_based",)
    for c in controllers:
        y = np.array([mirror[i] * signed_direction(by[c][s]) for i, s in enumerate(seeds)])
        req = np.array([mirror[i] * by[c][s]["requested_direction_deg"] for i, s in enumerate(seeds)])
        x_full = np.c_[np.ones_like(y), by_out, bx, lat, req]
        coef, *_ = np.linalg.lstsq(x_full, y, rcond=None)
        r2_full = 1 - np.sum((y - x_full @ coef) ** 2) / np.sum((y - y.mean()) ** 2)
        x_ball = np.c_[np.ones_like(y), by_out]
        cb, *_ = np.linalg.lstsq(x_ball, y, rcond=None)
        r2_ball = 1 - np.sum((y - x_ball @ cb) ** 2) / np.sum((y - y.mean()) ** 2)
        print(f"| {c} | {coef[1]:+.3f} | {coef[2]:+.3f} | {coef[3]:+.3f} | {r2_ball:.2f} | {r2_full:.2f} |")
    print("\nErrors per latency band (mean; residual - model-based paired, 95 % bootstrap interval):\n")
    print(
        "| latency [ms] | episodes | speed error model-based [%] | residual | difference | "
        "direction model-based [deg] | residual | difference |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    rng = np.random.default_rng(0)
    for lo, hi in BANDS_MS:
        m = (lat >= lo - 1e-9) & (lat <= hi + 1e-9)
        band = [s for s, keep in zip(seeds, m, strict=True) if keep]
        sa = np.array([by["model_based"][s]["speed_error_pct"] for s in band])
        da = np.array([by["model_based"][s]["direction_error_deg"] for s in band])
        row = f"| {lo}-{hi} | {len(band)} | {np.nanmean(sa):.2f} |"
        if has_residual:
            res = [by["residual"][s] for s in band]
            d = paired([by["model_based"][s] for s in band], res, rng)
            cell = {k: f"{d[k]['mean']:+.2f} [{d[k]['ci95'][0]:+.2f}, {d[k]['ci95'][1]:+.2f}]"
                    for k in ("speed_error_pct", "direction_error_deg")}  # fmt: skip
            row += (
                f" {np.nanmean([e['speed_error_pct'] for e in res]):.2f} | {cell['speed_error_pct']} |"
                f" {np.nanmean(da):.2f} | {np.nanmean([e['direction_error_deg'] for e in res]):.2f} |"
                f" {cell['direction_error_deg']} |"
            )
        else:
            row += f" - | - | {np.nanmean(da):.2f} | - | - |"
        print(row)


if __name__ == "__main__":
    main()
