"""Benchmark the kick planner: median / p95 planning time incl. the minimum-time search.

Usage::

    python benchmarks/bench_planner.py [--n 300] [--solver daqp|proxqp|osqp|all] [--seed 0]
    python benchmarks/bench_planner.py --workspace --n 300 --seed 0 [--digest]

The first times :func:`~nao_kick.planner.plan_kick` on requests in front of a given foot within +-45 deg.
``--workspace`` times what the product plans: :func:`~nao_kick.planner.plan_step_kick` (the stance, else a
step of the support foot, else a walk-up; foot ``auto``) on requests drawn uniformly over the coverage
workspace (``benchmarks/coverage.py``), refusals included, and prints the times by what the plan does
first. ``--digest`` also prints a SHA-256 of every plan's JSON (its timings and its count of QP solves left
out) and every refusal's message: two versions of the planner that print the same digest planned the same
kicks to the last bit.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from nao_kick.planner import (
    InfeasibleRequest,
    KickRequest,
    PlannerConfig,
    PlannerError,
    StepKick,
    plan_kick,
    plan_step_kick,
)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from coverage import request_of, uniform_cases  # noqa: E402  (beside this script, not a package)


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


def _untimed(d: object) -> object:
    """A plan's JSON without what says how it was found: its timings (``*time_ms``) and ``qp_solves``."""
    if isinstance(d, dict):
        return {k: _untimed(v) for k, v in d.items() if "time_ms" not in k and k != "qp_solves"}
    if isinstance(d, list):
        return [_untimed(v) for v in d]
    return d


def _kind(plan: object) -> str:
    """What a plan does before its kick: nothing, a step of the support foot or a walk-up."""
    if not isinstance(plan, StepKick):
        return "the standing stance"
    return f"a walk-up of {plan.steps} steps" if plan.walk else "a step of the support foot"


def run_workspace(n: int, seed: int, digest: bool) -> None:
    """Time :func:`plan_step_kick` on ``n`` uniform workspace requests; print the times by what each plan does."""
    reqs = [request_of(case) for case in uniform_cases(n, np.random.default_rng(seed))]
    cfg = PlannerConfig()
    times: dict[str, list[float]] = defaultdict(list)
    sha = hashlib.sha256()
    for r in reqs:
        t0 = time.perf_counter()
        try:
            plan = plan_step_kick(r, cfg)
            kind, text = _kind(plan), json.dumps(_untimed(plan.to_json_dict()), sort_keys=True, default=repr)
        except InfeasibleRequest as exc:
            kind, text = "refused", f"refused {exc.limit}: {exc}"
        times[kind].append((time.perf_counter() - t0) * 1e3)
        sha.update(text.encode() + b"\n")
    every = np.concatenate([np.asarray(t) for t in times.values()])
    print(f"workspace n={n} seed={seed}: median {np.median(every):.2f} ms, p90 {np.percentile(every, 90):.1f} ms, "
          f"mean {every.mean():.2f} ms, total {every.sum() / 1e3:.2f} s")  # fmt: skip
    for kind, t in sorted(times.items(), key=lambda kv: -len(kv[1])):
        print(f"  {kind:28s} {len(t):5d}  median {np.median(t):7.2f} ms  p90 {np.percentile(t, 90):7.1f} ms")
    if digest:
        print(f"digest {sha.hexdigest()}")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--n", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--solver", default="daqp", choices=["daqp", "proxqp", "osqp", "all"])
    ap.add_argument("--workspace", action="store_true", help="plan_step_kick over uniform workspace draws")
    ap.add_argument("--digest", action="store_true", help="with --workspace: a SHA-256 of every plan and refusal")
    args = ap.parse_args()
    if args.workspace:
        run_workspace(args.n, args.seed, args.digest)
        return
    reqs = random_requests(args.n, args.seed)
    for s in ["daqp", "proxqp", "osqp"] if args.solver == "all" else [args.solver]:
        run(s, reqs if s != "osqp" else reqs[: max(20, args.n // 5)])


if __name__ == "__main__":
    main()
