"""Post-hoc split of a benchmark's paired episodes by whether the model-based kick's QP failed.

Usage::

    python -m studies.qp_failure_subgroups eval/results [--condition randomized]

Reads ``DIR/episodes.json`` (written by ``eval.benchmark``) and prints, for the episodes in which the
model-based kick had a controller failure and for the rest: the number of episodes, success and falls of
both controllers, and the paired speed and direction error differences residual - model-based with the
benchmark's 95 % bootstrap intervals (episodes where both balls were kicked). The split is chosen after
looking, so these are explanations, not tests.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from eval.stats import paired


def main() -> None:
    """Print the split."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("results", type=Path, help="benchmark output directory (with episodes.json)")
    ap.add_argument("--condition", default="randomized", choices=("nominal", "randomized"))
    args = ap.parse_args()
    eps = [e for e in json.loads((args.results / "episodes.json").read_text()) if e["condition"] == args.condition]
    base = {e["seed"]: e for e in eps if e["controller"] == "model_based"}
    res = {e["seed"]: e for e in eps if e["controller"] == "residual"}
    if not res:
        raise SystemExit(f"{args.results}: no residual episodes (run the benchmark with --policy)")
    print(
        f"| {args.condition}: model-based QP | episodes | success mb / res | falls mb / res | "
        "speed error diff [%] | direction error diff [deg] |\n| --- | --- | --- | --- | --- | --- |"
    )
    for failed in (False, True):
        seeds = [s for s in res if s in base and base[s]["controller_failure"] == failed]
        b, r = [base[s] for s in seeds], [res[s] for s in seeds]
        if not seeds:
            print(f"| {'failed' if failed else 'solved'} | 0 | - | - | - | - |")
            continue
        d = paired(b, r, np.random.default_rng(0))
        cells = [f"{d[k]['mean']:+.2f} [{d[k]['ci95'][0]:+.2f}, {d[k]['ci95'][1]:+.2f}]"
                 for k in ("speed_error_pct", "direction_error_deg")]  # fmt: skip
        print(f"| {'failed' if failed else 'solved'} | {len(seeds)} | "
              f"{np.mean([e['success'] for e in b]):.3f} / {np.mean([e['success'] for e in r]):.3f} | "
              f"{sum(e['fell'] for e in b)} / {sum(e['fell'] for e in r)} | {cells[0]} | {cells[1]} |")  # fmt: skip


if __name__ == "__main__":
    main()
