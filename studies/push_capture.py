"""Which pushed falls a correction could prevent: the capture point after each push against the feet.

Usage::

    python -m studies.push_capture [--episodes 200] [--seed 99] [--policy RUN_DIR]

Runs the benchmark's ``pushed`` episodes of ``--seed`` (99: the validation episodes) with the model-based kick
(or, with ``--policy``, the residual policy of a run) and, at the end of each episode's push, takes the
instantaneous capture point of the linear inverted pendulum, ``xi = c + v / omega`` with
``omega = sqrt(g / c_z)`` (``c``, ``v``: the robot's CoM and its velocity from MuJoCo, horizontal), and its
signed distance to two polygons (positive: outside, [m]):

- the **support**: the sole rectangles (``ControllerConfig.sole_x``, ``sole_y_inner``, ``sole_y_outer``) of
  the feet that carry the robot at that tick by the plan (``KickSimulation.support_at``);
- the **feet**: the convex hull of both soles where they are, the kicking foot projected to the floor: the
  support the robot would have if the kicking foot came down where it is.

The distance is the largest of the hull's facet distances (exact inside and beside an edge, less than the
Euclidean distance beyond a corner). A correction that keeps the plan's contacts moves the centre of
pressure inside the support only (plus what the upper body's angular momentum buys, about 1 cm for a NAO):
a fall whose capture point is well outside the support needs a contact the plan does not have, and a
residual on the joint targets around a fixed contact schedule cannot give it. Prints, per support at the
push's end and capture-point class, the kicked episodes and their falls.
"""

from __future__ import annotations

import argparse
from collections import Counter

import mujoco
import numpy as np
from scipy.spatial import ConvexHull

from eval.episodes import episode_seed, make_env, make_policy
from nao_kick.planner import InfeasibleRequest

GRAVITY = 9.81
#: Capture-point classes by distance outside the support polygon [m].
CLASSES = ((-np.inf, 0.0, "inside the support"), (0.0, 0.01, "0-1 cm outside"), (0.01, 0.03, "1-3 cm outside"),
           (0.03, np.inf, "over 3 cm outside"))  # fmt: skip


def sole_corners(sim, side: str, cfg) -> np.ndarray:
    """Corners ``(4, 2)`` [m, world] of a sole rectangle, projected to the floor."""
    inner, outer = cfg.sole_y_inner, cfg.sole_y_outer
    y = (-inner, outer) if side == "left" else (-outer, inner)
    local = np.array([[x, yy, 0.0] for x in cfg.sole_x for yy in y])
    return (sim.sole_position(side) + local @ sim.sole_rotation(side).T)[:, :2]


def outside(point: np.ndarray, corners: np.ndarray) -> float:
    """Signed distance [m] of ``point`` (2,) outside the convex hull of ``corners`` (n, 2): max facet distance."""
    hull = ConvexHull(corners)
    return float(np.max(hull.equations[:, :2] @ point + hull.equations[:, 2]))


def capture_point(sim) -> np.ndarray:
    """The instantaneous capture point ``(2,)`` [m, world] of the robot's CoM."""
    model, data = sim.model, sim.data
    mujoco.mj_subtreeVel(model, data)
    root = model.body("torso").id
    c, v = data.subtree_com[root], data.subtree_linvel[root]
    return c[:2] + v[:2] / np.sqrt(GRAVITY / c[2])


def episode(env, policy, seed: int) -> dict | None:
    """One pushed episode: the support and the capture point's distances at the push's end, and the fall.

    Returns:
        ``None`` for a refused request.

    """
    try:
        obs, info = env.reset(seed=seed)
    except InfeasibleRequest:
        return None
    sim = env.unwrapped.sim
    cfg = env.unwrapped.config.runner.controller
    push = info["push"]
    end = push["start_s"] + push["duration_s"]
    record = None
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(obs))
        done = terminated or truncated
        if record is None and sim.phase_tick * sim.dt >= end:
            support = sim.support_at(sim.phase_tick)
            feet = ("left", "right") if support == "double" else (support,)
            xi = capture_point(sim)
            record = {
                "support": "double" if support == "double" else "single",
                "outside_support_m": outside(xi, np.vstack([sole_corners(sim, f, cfg) for f in feet])),
                "outside_feet_m": outside(xi, np.vstack([sole_corners(sim, f, cfg) for f in ("left", "right")])),
                "impulse_ns": float(np.linalg.norm(push["force_n"]) * push["duration_s"]),
            }
    if record is None:  # the episode ended (a fall) before the push did
        record = {"support": "ended before the push's end", "outside_support_m": np.nan, "outside_feet_m": np.nan}
    record["fell"] = bool(info["fell"])
    record["end_support"] = sim.support_at(sim.phase_tick)  # where the episode ended: the fall's support
    record["end_after_push_s"] = sim.phase_tick * sim.dt - end
    return record


def classify(distance: float) -> str:
    """The capture-point class of a distance outside the support [m]."""
    for lo, hi, name in CLASSES:
        if lo <= distance < hi:
            return name
    return "no capture point"


def main(argv: list[str] | None = None) -> int:
    """Run the episodes and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=200)
    ap.add_argument("--seed", type=int, default=99)
    ap.add_argument("--policy", default=None, help="a run directory: its residual policy instead of none")
    args = ap.parse_args(argv)
    env = make_env("pushed", args.policy)
    policy = make_policy("residual" if args.policy else "model_based", args.policy, env.action_space.shape[0])
    records = [episode(env, policy, episode_seed(args.seed, i)) for i in range(args.episodes)]
    env.close()
    kicked = [r for r in records if r is not None]
    print(f"{args.episodes} pushed requests, seed {args.seed}: {args.episodes - len(kicked)} refused, "
          f"{len(kicked)} kicked, {sum(r['fell'] for r in kicked)} fell\n")  # fmt: skip
    counts: Counter = Counter()
    for r in kicked:
        counts[(r["support"], classify(r["outside_support_m"]), r["fell"])] += 1
    print("| support at the push's end | capture point | kicked | fell |")
    print("| --- | --- | --- | --- |")
    for support in ("double", "single", "ended before the push's end"):
        for name in [c[2] for c in CLASSES] + ["no capture point"]:
            fell, n = counts[(support, name, True)], counts[(support, name, True)] + counts[(support, name, False)]
            if n:
                print(f"| {support} | {name} | {n} | {fell} |")
    single_out = [r for r in kicked if r["support"] == "single" and r["outside_support_m"] >= 0.01]
    inside_feet = sum(r["outside_feet_m"] < 0 for r in single_out)
    print(f"\nsingle support, capture point over 1 cm outside the sole: {len(single_out)} "
          f"({sum(r['fell'] for r in single_out)} fell); of those, inside both feet's hull: {inside_feet}")  # fmt: skip
    print("\n| support at the push's end | support at the fall | falls | time from the push's end to the fall [s] |")
    print("| --- | --- | --- | --- |")
    falls: dict = {}
    for r in kicked:
        if r["fell"]:
            falls.setdefault((r["support"], "double" if r["end_support"] == "double" else "single"), []).append(
                r["end_after_push_s"]
            )
    for (at_push, at_fall), delays in sorted(falls.items()):
        print(f"| {at_push} | {at_fall} | {len(delays)} | median {np.median(delays):.2f} "
              f"({min(delays):.2f}-{max(delays):.2f}) |")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
