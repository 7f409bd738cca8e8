"""Why the kicks after a step are planned with the pelvis over the support foot: falls per hip model.

Usage::

    python -m studies.step_hip_shift [--samples 300] [--seed 1] [--shifts 0 0.03 0.055]

First prints where the kicking hip stands in MuJoCo at a kick's lift-off and impact. Then draws ``--samples``
requests uniformly over the workspace (``benchmarks/coverage.py``'s draws), plans each with
``StepConfig.hip_shift_y`` set to every value of ``--shifts`` (how far towards the support foot the planner puts
the hips in single support, beyond the standing stance's; measured in MuJoCo at lift-off: 5.9 cm), kicks the
requests that take a step in MuJoCo (model-based kick, nominal model) and prints per value the requests planned,
the step kicks kicked, their falls (with the Wilson 95 % interval) and their direction error p95. A hip model
that puts the hip too far from the support foot lets the planner ask the kicking foot for places the leg cannot
reach; the controller then leans the robot towards the foot reference and it tips over.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from eval.stats import wilson
from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import KickRequest, PlannerConfig, PlannerError, StepKick, plan_step_kick
from nao_kick_env.config import RunnerConfig
from nao_kick_env.runner import KickSimulation, run_kick

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from coverage import request_of, uniform_cases  # noqa: E402  (beside the benchmark, not a package)


def run(samples: int, seed: int, shift: float) -> dict:
    """Plan and kick the draws with ``hip_shift_y = shift``; the counts and the step kicks' errors."""
    base = PlannerConfig()
    cfg = dataclasses.replace(base, step=dataclasses.replace(base.step, enabled=True, hip_shift_y=shift))
    sim = KickSimulation(RunnerConfig(planner=cfg))
    planned = fell = 0
    errors = []
    for case in uniform_cases(samples, np.random.default_rng(seed)):
        request = request_of(case)
        try:
            found = plan_step_kick(request, cfg)
        except PlannerError:
            continue
        planned += 1
        if not isinstance(found, StepKick):
            continue
        result, _ = run_kick(request, sim=sim)
        fell += bool(result["fell"])
        errors.append(90.0 if result["direction_error_deg"] is None else result["direction_error_deg"])
    kicked = len(errors)
    return {"shift": shift, "planned": planned, "kicked": kicked, "fell": fell, "ci": wilson(fell, kicked),
            "p95": float(np.percentile(errors, 95)) if errors else float("nan")}  # fmt: skip


def measured_hip() -> list[str]:
    """Where the kicking hip joint centre stands relative to the support sole in MuJoCo, at lift-off and impact.

    The forward kicks of the standing stance with either foot (ball 20 cm ahead of the foot, 1 m/s).
    """
    sim = KickSimulation()
    lines = []
    for foot, y in (("right", -0.055), ("left", 0.055)):
        plan = sim.reset(KickRequest(ball=(0.2, y, BALL_RADIUS), velocity=(1.0, 0.0, 0.0), foot=foot))
        joint = sim.model.joint(("L" if foot == "left" else "R") + "HipPitch").id
        seen = {}
        while not sim.done:
            sim.apply(sim.baseline())
            if sim.phase_tick in (plan.lift_index, plan.impact_index):
                hip = sim.to_kick(sim.data.xanchor[joint].copy()) - sim.to_kick(sim.sole_position(plan.support_foot))
                seen[sim.phase_tick] = abs(hip[1])
        lift, impact = (100 * seen[k] for k in (plan.lift_index, plan.impact_index))
        lines.append(f"{foot} foot: kicking hip {lift:.1f} cm from the support sole laterally at lift-off, "
                     f"{impact:.1f} cm at the impact (standing stance: 10 cm)")  # fmt: skip
    return lines


def main(argv: list[str] | None = None) -> int:
    """Print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=300)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--shifts", type=float, nargs="+", default=[0.0, 0.03, 0.055])
    args = ap.parse_args(argv)
    print("\n".join(measured_hip()))
    print(f"\n{args.samples} uniform workspace draws, seed {args.seed}; the kicks after a step, nominal model\n")
    print("| hip_shift_y [m] | planned | kicked after a step | fell [95 % CI] | direction error p95 [deg] |")
    print("| --- | --- | --- | --- | --- |")
    for shift in args.shifts:
        r = run(args.samples, args.seed, shift)
        lo, hi = r["ci"]
        print(f"| {shift:.3f} | {r['planned']} | {r['kicked']} | {r['fell']} [{100 * lo:.1f}, {100 * hi:.1f} %] | "
              f"{r['p95']:.1f} |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
