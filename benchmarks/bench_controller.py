"""Per-tick whole-body QP time (build + solve, incl. Pinocchio terms) over whole simulated kicks.

Usage: python benchmarks/bench_controller.py [--kicks N] [--solvers daqp proxqp osqp]

Prints, per solver, the median / p99 / max of the controller's per-tick time over every tick of N kicks
(thesis cases + 1 m/s and 45 deg kicks), the split between building and solving, and the kicks' outcomes.
The fastest forward kick without a fall is a study: ``python -m studies.max_forward_kick``.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from nao_kick.controller import ControllerConfig
from nao_kick.planner import KickRequest
from nao_kick_env.config import RunnerConfig
from nao_kick_env.runner import KickSimulation, run_kick

S = 0.5**0.5
REQUESTS = [
    KickRequest(foot_target=(0.08, -0.06, 0.04), velocity=(0.3, 0, 0), foot="right"),
    KickRequest(foot_target=(0.0, -0.06, 0.04), velocity=(0, 0.3, 0), foot="right"),
    KickRequest(foot_target=(0.02, 0.02, 0.0), velocity=(0.1, 0.1, 0), foot="left"),
    KickRequest(ball=(0.2, -0.055, 0.05), velocity=(1.0, 0, 0)),
    KickRequest(ball=(0.2, 0.055, 0.05), velocity=(1.0, 0, 0)),
    KickRequest(ball=(0.2, -0.02, 0.05), velocity=(S, S, 0)),
    KickRequest(ball=(0.2, 0.12, 0.05), velocity=(0.5 * S, 0.5 * S, 0)),
]


def time_solver(solver: str, kicks: int) -> dict:
    sim = KickSimulation(RunnerConfig(controller=ControllerConfig(solver=solver)))
    total, build, solve = [], [], []
    orig_build, orig_solve = sim.engine.controller.builder.build, sim.engine.controller.solve

    def timed_build(*a, **k):
        t = time.perf_counter()
        out = orig_build(*a, **k)
        build.append(time.perf_counter() - t)
        return out

    def timed_solve(*a, **k):
        t = time.perf_counter()
        out = orig_solve(*a, **k)
        solve.append(time.perf_counter() - t)
        return out

    sim.engine.controller.builder.build = timed_build
    sim.engine.controller.solve = timed_solve
    falls = failures = 0
    for i in range(kicks):
        res, _ = run_kick(REQUESTS[i % len(REQUESTS)], sim=sim)
        total += [t * 1e3 for t in sim.engine.qp_times]
        falls += res["fell"]
        failures += res["qp_failures"]
    t = np.array(total)
    return {
        "solver": solver,
        "ticks": len(t),
        "median_ms": float(np.median(t)),
        "p99_ms": float(np.percentile(t, 99)),
        "max_ms": float(t.max()),
        "build_median_ms": float(np.median(build) * 1e3),
        "solve_median_ms": float(np.median(solve) * 1e3),
        "falls": falls,
        "qp_failures": failures,
    }


def main() -> None:
    warnings.filterwarnings("ignore", module="qpsolvers")  # osqp's dense-to-sparse conversion notice
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--kicks", type=int, default=7)
    ap.add_argument("--solvers", nargs="+", default=["daqp", "proxqp", "osqp"])
    args = ap.parse_args()
    for solver in args.solvers:
        r = time_solver(solver, args.kicks)
        print(
            f"{r['solver']:>8}: {r['ticks']} ticks, per-tick build+solve median {r['median_ms']:.3f} ms, "
            f"p99 {r['p99_ms']:.3f} ms, max {r['max_ms']:.3f} ms (build {r['build_median_ms']:.3f} ms, "
            f"solve {r['solve_median_ms']:.3f} ms); falls {r['falls']}, QP failures {r['qp_failures']}"
        )


if __name__ == "__main__":
    main()
