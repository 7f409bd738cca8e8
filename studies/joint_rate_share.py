"""How fast each leg motor turns in MuJoCo's whole-body kick against the planner's leg-alone model.

Usage::

    python -m studies.joint_rate_share [--kicks 60] [--seed 2] [--speeds 0.5 1.6]

Draws ``--kicks`` requests uniformly over the workspace (ball centre x 0.17-0.26 m, y -0.10-0.10 m, direction
-90..90 deg, foot ``auto``; the requested ball speed uniform in ``--speeds``), plans each with every
``PlannerConfig.joint_rate_share`` at 1 (the leg-alone model, :func:`nao_kick.planner.leg.rate_map`) and
AnklePitch's no-load speed in the planner raised to 1.6 times (so that its model does not shape the plans), and
kicks it on the nominal model. Per kick and motor of :data:`~nao_kick.planner.leg.RATE_JOINTS` it takes the
model's peak rate over the plan's swing (lift-off to impact) and MuJoCo's peak over the same ticks (and two
more), and prints per motor the quantiles of measured over model over the kicks whose measured peak stays under
0.85 of the motor's no-load speed (a motor near its no-load speed turns as fast as it can, not as the plan
asks) and whose model peak is above 1 rad/s. docs/results.md, *Strength per direction*.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from nao_kick.planner import InfeasibleRequest, KickRequest, PlannerConfig, plan_step_kick
from nao_kick.planner.leg import RATE_JOINTS, joint_speeds
from nao_kick_env.config import RunnerConfig
from nao_kick_env.runner import run_kick

#: A motor's measured peak above this share of its no-load speed is left out of the quantiles.
SATURATED = 0.85


def leg_alone(cfg: PlannerConfig) -> PlannerConfig:
    """``cfg`` with the leg-alone rate model (every share 1) and AnklePitch's planned speed raised 1.6 times."""
    speeds = cfg.joint_speed_max[:3] + (1.6 * cfg.joint_speed_max[3],)
    return dataclasses.replace(cfg, joint_rate_share=(1.0, 1.0, 1.0, 1.0), joint_speed_max=speeds)


def measure(request: KickRequest, cfg: PlannerConfig) -> dict | None:
    """One kick's peak rates ``model`` and ``meas`` [rad/s], (4,) each, or ``None`` if it is refused."""
    try:
        plan_step_kick(request, cfg)
    except InfeasibleRequest:
        return None
    result, sim = run_kick(request, RunnerConfig(planner=cfg))
    plan = sim.plan  # the kick as planned again from the measured stance
    swing = slice(plan.lift_index, plan.impact_index + 1)
    model = np.abs(joint_speeds(plan.position[swing], plan.velocity[swing], plan.hip_position, plan.config))
    prefix = "L" if plan.kick_foot == "left" else "R"
    names = list(sim.smap.names)
    cols = [names.index(prefix + j) for j in RATE_JOINTS]
    trace = np.array([qd for _, qd, _ in sim.metrics.joint_trace])  # from the plan's tick 0 on
    meas = np.abs(trace[plan.lift_index : plan.impact_index + 3][:, cols])
    no_load = sim.no_load_speeds[cols]
    return {"model": model.max(axis=0), "meas": meas.max(axis=0), "no_load": no_load, "fell": result["fell"]}


def shares(records: list[dict]) -> dict[str, np.ndarray]:
    """Per motor, measured over model peak of the unsaturated kicks (see module docstring)."""
    out = {}
    for j, name in enumerate(RATE_JOINTS):
        out[name] = np.array(
            [r["meas"][j] / r["model"][j] for r in records
             if r["meas"][j] < SATURATED * r["no_load"][j] and r["model"][j] > 1.0]
        )  # fmt: skip
    return out


def main() -> None:
    """Kick the draws and print the table (module docstring)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kicks", type=int, default=60)
    ap.add_argument("--seed", type=int, default=2)
    ap.add_argument("--speeds", type=float, nargs=2, default=(0.5, 1.6), metavar=("LO", "HI"))
    args = ap.parse_args()
    cfg = leg_alone(PlannerConfig())
    rng = np.random.default_rng(args.seed)
    records, refused = [], 0
    for _ in range(args.kicks):
        x, y = rng.uniform(0.17, 0.26), rng.uniform(-0.10, 0.10)
        angle, speed = np.radians(rng.uniform(-90.0, 90.0)), rng.uniform(*args.speeds)
        velocity = [speed * np.cos(angle), speed * np.sin(angle), 0.0]
        rec = measure(KickRequest(ball=[x, y, cfg.ball_radius], velocity=velocity, foot="auto"), cfg)
        refused += rec is None
        records += [rec] if rec is not None else []
    print(f"{len(records)} kicked, {refused} refused, {sum(r['fell'] for r in records)} fell")
    print("| motor | kicks | median | p25 | p75 | p90 |\n| --- | --- | --- | --- | --- | --- |")
    for name, ratio in shares(records).items():
        q = np.percentile(ratio, [50, 25, 75, 90]) if ratio.size else [np.nan] * 4
        print(f"| {name} | {ratio.size} | " + " | ".join(f"{v:.2f}" for v in q) + " |")


if __name__ == "__main__":
    main()
