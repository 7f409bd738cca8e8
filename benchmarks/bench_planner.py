"""Benchmark the kick planner: median / p95 planning time incl. the minimum-time search.

Usage: python benchmarks/bench_planner.py [--n 300] [--solver daqp|proxqp|osqp|all] [--seed 0]
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from nao_kick.planner import KickRequest, PlannerConfig, PlannerError, plan_kick


def random_requests(n: int, seed: int) -> list[KickRequest]:
    """Random reachable requests: ball in front of either foot, +-45 deg, 0.1..1.1 m/s."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        foot = "left" if rng.random() < 0.5 else "right"
        s = 1.0 if foot == "left" else -1.0
        ang = np.radians(rng.uniform(-45, 45))
        d = np.array([np.cos(ang), np.sin(ang), 0.0])
        lateral = 0.02 if abs(d[1]) > 0.1 else 0.0
        imp = np.array([rng.uniform(0.03, 0.07), s * (0.05 + lateral), 0.02])
        ball = imp + np.array([0.071, s * 0.005, 0.0]) + 0.093 * d
        ball[2] = 0.05
        out.append(KickRequest(ball=ball, velocity=rng.uniform(0.1, 1.1) * d, foot=foot))
    return out


def run(solver: str, reqs: list[KickRequest]) -> None:
    cfg = PlannerConfig(solver=solver)
    times, ok, solves = [], 0, []
    for r in reqs[:5]:  # warm caches
        try:
            plan_kick(r, cfg)
        except PlannerError:
            pass
    for r in reqs:
        t0 = time.perf_counter()
        try:
            p = plan_kick(r, cfg)
            ok += 1
            solves.append(p.qp_solves)
        except PlannerError:
            pass
        times.append((time.perf_counter() - t0) * 1e3)
    t = np.array(times)
    print(
        f"solver={solver:7s} n={len(reqs)} feasible={ok / len(reqs):.3f} "
        f"median={np.median(t):.3f} ms p95={np.percentile(t, 95):.3f} ms max={t.max():.2f} ms "
        f"QPs/plan median={np.median(solves) if solves else float('nan'):.0f}"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--solver", default="daqp", choices=["daqp", "proxqp", "osqp", "all"])
    args = ap.parse_args()
    reqs = random_requests(args.n, args.seed)
    for s in ["daqp", "proxqp", "osqp"] if args.solver == "all" else [args.solver]:
        run(s, reqs if s != "osqp" else reqs[: max(20, args.n // 5)])


if __name__ == "__main__":
    main()
