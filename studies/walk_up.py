"""Walk-ups before a kick: falls by the kick's hip model (nominal) and by the steps' dwell (randomized model).

Usage::

    python -m studies.walk_up --part hips [--requests 300] [--seed 5]
    python -m studies.walk_up --part dwell [--requests 120] [--seed 300]

``--part hips`` draws ``--requests`` requests uniformly over the workspace (``TaskConfig``'s ranges), plans each
(``plan_step_kick``) with ``StepConfig.walk_hip_shift_y`` 0 (the standing stance's hips) and 0.055 m (the
default), and kicks every walk-up in MuJoCo on the nominal model: how many walk up, fall, and succeed.
``--part dwell`` resets the benchmark's randomized environment (model-based kick) on reset seeds ``--seed`` on,
with ``StepConfig.walk_dwell_time`` 0 and 0.6 s (the default), and counts the falls during the steps, by kind
(one step of the support foot, a walk-up of two or of four steps). docs/results.md, *Walk-up*.
"""

from __future__ import annotations

import argparse
import dataclasses
from collections import Counter

import numpy as np

from eval.episodes import env_config, with_steps
from eval.stats import wilson
from nao_kick.planner import PlannerConfig, PlannerError, StepKick, plan_step_kick
from nao_kick_env.config import RunnerConfig, TaskConfig
from nao_kick_env.runner import KickSimulation, run_kick
from nao_kick_env.tasks import sample_request

HIP_SHIFTS = (0.0, 0.055)
DWELLS = (0.0, 0.6)


def hips(requests: int, seed: int) -> dict[float, Counter]:
    """Per kick hip model [m]: counts of the walk-ups planned and of their nominal kicks' falls and successes."""
    base = PlannerConfig()
    task = TaskConfig()
    rng = np.random.default_rng(seed)
    draws = [sample_request(rng, task, base) for _ in range(requests)]
    out = {}
    for shift in HIP_SHIFTS:
        cfg = dataclasses.replace(base, step=dataclasses.replace(base.step, walk_hip_shift_y=shift))
        sim, counts = KickSimulation(RunnerConfig(planner=cfg)), Counter()
        for request in draws:
            try:
                found = plan_step_kick(request, cfg)
            except PlannerError:
                continue
            if not (isinstance(found, StepKick) and found.walk):
                continue
            counts["walk_up"] += 1
            try:
                result, sim = run_kick(request, sim=sim)
            except PlannerError:  # the stance measured after settling refuses it
                counts["refused_in_simulation"] += 1
                continue
            counts["fell"] += bool(result["fell"])
            counts["success"] += bool(sim.metrics.outcome(sim).success())
        out[shift] = counts
    return out


def dwell(requests: int, seed: int) -> dict[float, Counter]:
    """Per dwell [s]: counts of ``(kind, fell during the steps)`` over the randomized resets."""
    from nao_kick_env.env import NaoKickEnv

    out = {}
    for d in DWELLS:
        env, counts = NaoKickEnv(with_steps(env_config("randomized", None), walk_dwell_time=d)), Counter()
        for s in range(seed, seed + requests):
            try:
                env.reset(seed=s)
            except PlannerError:  # refused: counted apart
                counts[("refused", False)] += 1
                continue
            record = env.unwrapped.sim.step_record
            if record is None:
                continue
            walk = record.get("walk_steps", [])
            kind = f"walk-up of {1 + len(walk)} steps" if walk else "one step"
            counts[(kind, bool(record["fell"]))] += 1
        env.close()
        out[d] = counts
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the table of the part asked for."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--part", choices=("hips", "dwell"), required=True)
    ap.add_argument("--requests", type=int, default=None, help="requests (hips: 300) or resets (dwell: 120)")
    ap.add_argument("--seed", type=int, default=None, help="draws (hips: 5) or first reset seed (dwell: 300)")
    args = ap.parse_args(argv)
    if args.part == "hips":
        n, seed = args.requests or 300, 5 if args.seed is None else args.seed
        print(f"{n} uniform workspace requests, seed {seed}, nominal model\n")
        print("| walk_hip_shift_y [m] | walk-ups planned | kicked | fell [95 % CI] | successful |")
        print("| --- | --- | --- | --- | --- |")
        for shift, c in hips(n, seed).items():
            kicked = c["walk_up"] - c["refused_in_simulation"]
            lo, hi = wilson(c["fell"], kicked)
            print(f"| {shift:.3f} | {c['walk_up']} | {kicked} | {c['fell']} [{100 * lo:.1f}, {100 * hi:.1f} %] | "
                  f"{c['success']} |")  # fmt: skip
        return 0
    n, seed = args.requests or 120, 300 if args.seed is None else args.seed
    print(f"{n} randomized resets, seeds {seed}-{seed + n - 1}, model-based kick\n")
    print("| walk_dwell_time [s] | kind | stepped | fell during the steps [95 % CI] |")
    print("| --- | --- | --- | --- |")
    for d, c in dwell(n, seed).items():
        print(f"| {d:.1f} | refused | {c[('refused', False)]} | |")
        for kind in sorted({k for k, _ in c} - {"refused"}):
            fell, total = c[(kind, True)], c[(kind, True)] + c[(kind, False)]
            lo, hi = wilson(fell, total)
            print(f"| {d:.1f} | {kind} | {total} | {fell} [{100 * lo:.1f}, {100 * hi:.1f} %] |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
