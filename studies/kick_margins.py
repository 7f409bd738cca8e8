"""Falls against accuracy: the leg motors' speed margin, the lateral acceleration and a gentle approach.

Usage::

    python -m studies.kick_margins [--requests 300] [--speeds LO HI] [--workers 2] [--only NAME ...]

Plans and kicks (nominal model, model-based kick) the first ``--requests`` of the coverage map's 2000
uniform workspace draws (``benchmarks/coverage.py --samples 2000 --seed 0``; with ``--speeds`` the first of
those whose requested ball speed is in ``[LO, HI)``) once per planner variant of
:data:`VARIANTS`, and prints per variant the requests planned, the kicks that fell (with the Wilson 95 %
interval of their share), the kicked without a fall and the successful (both as shares of the requests),
the direction and speed error p95 over the kicked, the speed error p95 of the kicks planned with and
without a strike window, and the kicks that stood whose ball left more than 10 % off the requested speed.
docs/results.md, *Speed margin of the leg motors* and *Speed error: slow kicks*.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

from eval.stats import wilson
from nao_kick.planner import PlannerConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import coverage  # noqa: E402  (beside the benchmark, not a package)

#: A gentle approach: the kick phase's last steps at half the acceleration bound.
_GENTLE = {"approach_accel_fraction": 0.5}
#: Every kick up to the full no-load speed (no preferred margin).
_FULL = {"joint_speed_fraction": 1.0, "joint_speed_preferred": 1.0}
#: The planner variants, by name: the fields each sets on :class:`PlannerConfig` (all set the joint speeds).
VARIANTS = {
    "joint speeds up to 1.0 x no-load": _FULL,
    "within 0.8 where it can, else 1.0 (the default)": {"joint_speed_fraction": 1.0, "joint_speed_preferred": 0.8},
    "within 0.8": {"joint_speed_fraction": 0.8, "joint_speed_preferred": 0.8},
    "up to 1.0, lateral a_max 4 m/s^2": _FULL | {"a_max": (12.0, 4.0, 8.0), "lateral_accel_min": 4.0},
    "up to 1.0, approach 3 steps at 0.5 a_max": _FULL | {"approach_steps": 3, **_GENTLE},
    "up to 1.0, approach 6 steps at 0.5 a_max": _FULL | {"approach_steps": 6, **_GENTLE},
    "no slow kick's lateral bound": {"lateral_accel_min": 6.0},
    "lateral a_max 4 m/s^2 at every speed": {"a_max": (12.0, 4.0, 8.0), "lateral_accel_min": 4.0},
    "lateral a_max 3 m/s^2 at every speed": {"a_max": (12.0, 3.0, 8.0), "lateral_accel_min": 3.0},
}


def _p95(values: list[float]) -> str:
    return f"{np.percentile(values, 95):.1f}" if values else "-"


def row(name: str, records: list[dict]) -> str:
    """One Markdown row of the table for a variant's records."""
    n = len(records)
    kicked = [r for r in records if r["kicked"]]
    fell = sum(bool(r["fell"]) for r in kicked)
    lo, hi = wilson(fell, len(kicked))
    no_fall = sum(not r["fell"] and not r.get("kick_limit") for r in kicked)
    success = sum(bool(r["success"]) for r in kicked)
    windowed = [r["speed_error_pct"] for r in kicked if r.get("window_steps") and r["window_steps"][0] > 0]
    bare = [r["speed_error_pct"] for r in kicked if r.get("window_steps") and r["window_steps"][0] == 0]
    return (
        f"| {name} | {sum(r['planned'] for r in records)} | {fell} [{100 * lo:.1f}, {100 * hi:.1f} %] | "
        f"{100 * no_fall / n:.1f} % | {100 * success / n:.1f} % | {_p95([r['direction_error_deg'] for r in kicked])} | "
        f"{_p95([r['speed_error_pct'] for r in kicked])} | {_p95(windowed)} ({len(windowed)}) | "
        f"{_p95(bare)} ({len(bare)}) | {sum(r['speed_error_pct'] > 10.0 for r in kicked if not r['fell'])} |"
    )


def main(argv: list[str] | None = None) -> int:
    """Print the table of the variants."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=300, help="the first N of the 2000 draws (default 300)")
    ap.add_argument("--speeds", type=float, nargs=2, metavar=("LO", "HI"), help="only requests of these speeds [m/s]")
    ap.add_argument("--workers", type=int, default=2, help="processes to kick in")
    ap.add_argument("--only", nargs="+", choices=list(VARIANTS), default=None, help="run only these variants")
    args = ap.parse_args(argv)
    cases = coverage.uniform_cases(2000, np.random.default_rng(0))
    if args.speeds is not None:
        cases = [c for c in cases if args.speeds[0] <= c["speed_mps"] < args.speeds[1]]
    cases = cases[: args.requests]
    band = "" if args.speeds is None else f" at {args.speeds[0]}-{args.speeds[1]} m/s"
    print(f"the first {len(cases)} of 2000 uniform workspace draws (seed 0){band}, nominal model\n")
    print(
        "| planner | planned | fell [95 % CI of the kicked] | kicked without a fall | successful | direction p95 "
        "[deg] | speed p95 [%] | with a strike window (kicks) | without (kicks) | off by more than 10 % |"
    )
    print("| --- " * 10 + "|")
    for name in args.only or VARIANTS:
        cfg = replace(PlannerConfig(), **VARIANTS[name])
        records, _ = coverage.run(cases, None, np.random.default_rng(0), cfg, args.workers)
        print(row(name, records), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
