"""The strongest kick per direction and foot: the fastest requested ball speed planned and kicked as asked.

Usage::

    python benchmarks/max_kick.py [--plan-only] [--directions -90 -75 ... 90] [--out DIR]

For each kicking foot and direction (default -90 to +90 deg in 15 deg steps) the ball is put at each of a few
places in front of the feet (centre x 0.18 and 0.22 m, y -0.14 to +0.14 m every 2 cm) and the requested ball
speed raised from 0.3 m/s in 0.1 m/s steps while the planner (``plan_step_kick``: a step of the support foot
first where the stance needs one) still plans it at some place; the limit that refuses the next step up at the
place of the fastest planned kick is reported as the binding one (``joint_speed`` with the joint, ``reach``,
...). Unless ``--plan-only``, the planned speeds are then kicked in MuJoCo from the fastest down (model-based
kick, nominal model, at the place whose plan takes the fewest steps before the kick, the first in order of
those) until one is kicked without a fall and within the success bounds (``nao_kick.outcome``: 10 deg, 20 %):
that speed is the direction's strength, the ball's measured speed beside it. Writes ``DIR/max_kick.json`` and
``DIR/max_kick.png`` (both curves against the direction) with ``--out``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import (
    InfeasibleRequest,
    KickPlan,
    KickRequest,
    PlannerConfig,
    PlannerError,
    StepConfig,
    StepKick,
    plan_step_kick,
)

#: Ball centre places tried per direction [m] (kick frame).
PLACES = [(x, y) for x in (0.18, 0.22) for y in np.round(np.arange(-0.14, 0.141, 0.02), 3)]
#: The planner with steps: the support foot steps first where the stance cannot make the kick.
CONFIG = PlannerConfig(step=StepConfig(enabled=True))
#: Requested ball speeds tried [m/s].
SPEEDS = np.round(np.arange(0.3, 2.51, 0.1), 2)


def request(foot: str, direction_deg: float, speed: float, place: tuple[float, float]) -> KickRequest:
    """The ball-form request at ``place`` along ``direction_deg`` at ``speed``."""
    a = np.radians(direction_deg)
    velocity = [speed * np.cos(a), speed * np.sin(a), 0.0]
    return KickRequest(ball=[place[0], place[1], BALL_RADIUS], velocity=velocity, foot=foot)


def steps_before(plan: KickPlan | StepKick) -> int:
    """How many steps a plan takes before its kick: 0 from the stance, else :attr:`StepKick.steps`."""
    return plan.steps if isinstance(plan, StepKick) else 0


def planned_speeds(foot: str, direction_deg: float) -> tuple[list[tuple[float, tuple]], str | None]:
    """The speeds planned, each with the place that plans it in the fewest steps, and the limit above them.

    Of the places that plan a speed, the one whose plan takes the fewest steps before the kick is kept (the
    first in :data:`PLACES` of those): a longer walk-up measures the walk as much as the kick.
    """
    out: list[tuple[float, tuple]] = []
    for speed in SPEEDS:
        found, fewest = None, None
        for place in PLACES:
            try:
                plan = plan_step_kick(request(foot, direction_deg, float(speed), place), CONFIG)
            except PlannerError:  # refused there (or a trajectory that failed verification): no kick there
                continue
            steps = steps_before(plan)
            if fewest is None or steps < fewest:
                found, fewest = place, steps
            if steps == 0:  # none takes fewer
                break
        if found is None:
            # the limit where the fastest planned kick was: what stops it going faster
            place = out[-1][1] if out else PLACES[0]
            try:
                plan_step_kick(request(foot, direction_deg, float(speed), place), CONFIG)
            except InfeasibleRequest as exc:
                return out, exc.limit
            except PlannerError:
                return out, "verification"
        out.append((float(speed), found))
    return out, None


def strongest_kicked(foot: str, direction_deg: float, planned: list, sim) -> dict:
    """Kick the planned speeds from the fastest down until one succeeds; its figures (``None`` if none did)."""
    from nao_kick_env.runner import run_kick

    tried = 0
    for speed, place in reversed(planned):
        tried += 1
        result, sim = run_kick(request(foot, direction_deg, speed, place), sim=sim)
        outcome = sim.metrics.outcome(sim)
        if outcome.success():
            return {"speed_mps": speed, "ball_speed_mps": outcome.ball_speed, "place": list(place),
                    "stepped": result["step"] is not None, "kicks_tried": tried}  # fmt: skip
    return {"speed_mps": None, "kicks_tried": tried}


def draw(rows: list[dict], path: Path) -> None:
    """The planned and the kicked strength against the direction, one line per foot."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8))
    for foot, color in (("left", "tab:blue"), ("right", "tab:red")):
        mine = [r for r in rows if r["foot"] == foot]
        d = [r["direction_deg"] for r in mine]
        ax.plot(d, [r["planned_mps"] or 0.0 for r in mine], "--", color=color, label=f"{foot}: planned")
        if any("kicked" in r for r in mine):
            ax.plot(d, [(r.get("kicked") or {}).get("ball_speed_mps") or 0.0 for r in mine], "o-", color=color,
                    label=f"{foot}: kicked as asked (ball speed)")  # fmt: skip
    ax.set_xlabel("direction [deg] (+ to the left)")
    ax.set_ylabel("ball speed [m/s]")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--directions", type=float, nargs="+", default=list(range(-90, 91, 15)))
    ap.add_argument("--feet", nargs="+", choices=("left", "right"), default=["left", "right"])
    ap.add_argument("--plan-only", action="store_true", help="the planner's strength only, nothing kicked")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args(argv)
    sim = None
    if not args.plan_only:
        from nao_kick_env.config import RunnerConfig
        from nao_kick_env.runner import KickSimulation

        sim = KickSimulation(RunnerConfig(planner=CONFIG))
    rows = []
    t0 = time.perf_counter()
    print("| foot | direction [deg] | planned up to [m/s] | refused above by | kicked as asked [m/s] | ball [m/s] |")
    print("| --- | --- | --- | --- | --- | --- |")
    for foot in args.feet:
        for direction in args.directions:
            planned, limit = planned_speeds(foot, direction)
            row = {"foot": foot, "direction_deg": direction, "planned_mps": planned[-1][0] if planned else None,
                   "binding_limit": limit}  # fmt: skip
            if sim is not None:
                row["kicked"] = strongest_kicked(foot, direction, planned, sim)
            rows.append(row)
            kicked = row.get("kicked") or {}
            ball = kicked.get("ball_speed_mps")
            print(f"| {foot} | {direction:+.0f} | {row['planned_mps'] or '-'} | {limit or '-'} | "
                  f"{kicked.get('speed_mps') or '-'} | {'-' if ball is None else f'{ball:.2f}'} |")  # fmt: skip
    print(f"\n{time.perf_counter() - t0:.0f} s")
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "max_kick.json").write_text(json.dumps(rows, indent=1))
        draw(rows, args.out / "max_kick.png")
        print(f"wrote {args.out / 'max_kick.json'}, {args.out / 'max_kick.png'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
