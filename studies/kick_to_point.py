"""How close the ball comes to rest to a requested point: targets 1-3 m from the ball within +-90 deg.

Usage::

    python -m studies.kick_to_point --targets 40 --seed 0 [--foot auto|planner|left|right] [--rows]

Draws the targets uniformly in distance (``--min-distance`` to ``--max-distance`` from the ball) and direction
(``-max-angle`` to ``+max-angle`` from +x), plans the kick to each with the rolling model
(``nao_kick.rolling``: the launch velocity for the rest point), kicks it in MuJoCo with the model-based
engine and lets MuJoCo roll the ball to rest (``nao_kick_env.roll``). The ball waits at the default kick
position of the foot that takes it: ``(0.20, -0.05, r)`` for the right foot, ``(0.20, +0.05, r)`` for the
left; ``--foot auto`` gives a target to the left (direction >= 0) to the right foot and one to the right to
the left foot, the pairing the planner finds feasible for angled kicks; ``--foot planner`` puts the ball
there too and lets the planner choose the foot (the request's ``foot="auto"``, as ``nao-kick kick --to``).

A target the planner refuses is a result, counted by the limit it hits, never drawn again. Over the kicked
targets it prints the median and p90 of ``|rest - target| / distance``, and the same split into the kick's
share (the rolling model's rest point for the ball's measured exit velocity against the target) and the
rolling model's share (the simulated rest point against that prediction); and over all targets, the share
whose ball came to rest within 10 % and 15 % of the distance (a refused target has no rest point, a kick that
fell does not count).
"""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import KickRequest, PlannerError
from nao_kick.rolling import launch_velocity, rest_point
from nao_kick_env.roll import roll_to_rest
from nao_kick_env.runner import KickSimulation, run_kick

#: Lateral offset of the ball from the kick frame's origin at the default kick position [m].
BALL_Y = 0.05
#: Forward position of the ball at the default kick position [m].
BALL_X = 0.20


def sample_targets(rng: np.random.Generator, n: int, distances: tuple[float, float], max_angle_deg: float):
    """``n`` targets ``(distance [m], direction [deg])``, uniform in both."""
    d = rng.uniform(*distances, size=n)
    a = rng.uniform(-max_angle_deg, max_angle_deg, size=n)
    return list(zip(d.tolist(), a.tolist(), strict=True))


def ball_and_foot(direction_deg: float, foot: str) -> tuple[np.ndarray, str]:
    """The ball's default kick position ``(3,)`` [m] and the request's kicking foot for a target direction."""
    pairing = foot if foot in ("left", "right") else ("right" if direction_deg >= 0.0 else "left")
    y = -BALL_Y if pairing == "right" else BALL_Y
    return np.array([BALL_X, y, BALL_RADIUS]), "auto" if foot == "planner" else pairing


def kick_to(sim: KickSimulation, distance: float, direction_deg: float, foot: str) -> dict:
    """Plan, kick and roll one target; the row of figures (``refused`` names the planner's limit)."""
    ball, foot = ball_and_foot(direction_deg, foot)
    u = np.array([np.cos(np.radians(direction_deg)), np.sin(np.radians(direction_deg))])
    target = ball[:2] + distance * u
    row = {"distance": distance, "direction": direction_deg, "foot": foot, "refused": None}
    velocity = launch_velocity(ball, target)
    try:
        result, sim = run_kick(KickRequest(ball=ball, velocity=velocity, foot=foot), sim=sim)
    except PlannerError as exc:
        row["refused"] = getattr(exc, "limit", None) or type(exc).__name__
        return row
    rest = roll_to_rest(sim)
    exit_v = result["ball_velocity"]
    predicted = rest.point if exit_v is None else rest_point(ball, exit_v)
    row.update(
        foot=sim.plan.kick_foot,
        speed=float(np.linalg.norm(velocity)),
        exit_speed=result["ball_speed_mps"],
        fell=result["fell"],
        touched=result["ball_touched"],
        status=rest.status,
        error=float(np.linalg.norm(rest.point - target)) / distance,
        kick_share=float(np.linalg.norm(predicted - target)) / distance,
        model_share=float(np.linalg.norm(rest.point - predicted)) / distance,
    )
    return row


def _summary(name: str, values: list[float]) -> str:
    if not values:
        return f"{name}: -"
    return f"{name}: median {np.median(values) * 100:.1f} %, p90 {np.percentile(values, 90) * 100:.1f} %"


def main(argv: list[str] | None = None) -> None:
    """Run the study and print its figures."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--targets", type=int, default=40, help="number of targets")
    p.add_argument("--seed", type=int, default=0, help="seed of the target draw")
    p.add_argument("--foot", choices=("auto", "planner", "left", "right"), default="auto")
    p.add_argument("--min-distance", type=float, default=1.0, help="[m] from the ball")
    p.add_argument("--max-distance", type=float, default=3.0, help="[m] from the ball")
    p.add_argument("--max-angle", type=float, default=90.0, help="[deg] either side of +x")
    p.add_argument("--rows", action="store_true", help="print one line per target")
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    sim = KickSimulation()
    rows = []
    targets = sample_targets(rng, args.targets, (args.min_distance, args.max_distance), args.max_angle)
    for distance, direction in targets:
        row = kick_to(sim, distance, direction, args.foot)
        rows.append(row)
        if args.rows:
            shown = {k: round(v, 3) if isinstance(v, float) else v for k, v in row.items()}
            print(shown, flush=True)
    kicked = [r for r in rows if r["refused"] is None]
    refused = Counter(r["refused"] for r in rows if r["refused"] is not None)
    print(f"targets {len(rows)}: kicked {len(kicked)}, refused by the planner {sum(refused.values())}", end="")
    print(f" ({', '.join(f'{k} {n}' for k, n in refused.most_common())})" if refused else "")
    if kicked:
        print(
            f"kicked: fell {sum(r['fell'] for r in kicked)}, ball missed {sum(not r['touched'] for r in kicked)}, "
            f"left the field {sum(r['status'] == 'left_field' for r in kicked)}, "
            f"distance {min(r['distance'] for r in kicked):.2f}-{max(r['distance'] for r in kicked):.2f} m, "
            f"direction {min(r['direction'] for r in kicked):+.0f}..{max(r['direction'] for r in kicked):+.0f} deg"
        )
    print(_summary("|rest - target| / distance", [r["error"] for r in kicked]))
    print(_summary("  kick (model rest for the exit velocity vs target)", [r["kick_share"] for r in kicked]))
    print(_summary("  rolling model (simulated rest vs that prediction)", [r["model_share"] for r in kicked]))
    for bound in (0.10, 0.15):
        within = sum(r["error"] <= bound and not r["fell"] for r in kicked)
        share = within / len(rows)
        print(f"all {len(rows)} targets: at rest within {bound:.0%} of the distance {within} ({share:.1%})")


if __name__ == "__main__":
    main()
