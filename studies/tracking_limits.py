"""What keeps the kicking foot off its planned path: the whole-body QP's binding limits during the swing.

Usage::

    python -m studies.tracking_limits [--requests 300] [--workers 2] [--flat-foot]

Plans (default planner) and kicks (nominal model, model-based kick) the first ``--requests`` of the coverage
map's 2000 uniform workspace draws (``benchmarks/coverage.py --samples 2000 --seed 0``). At every controller
tick from the kicking foot's lift-off to the ball's first touch it compares the kick-foot acceleration the QP
asks for (the plan's acceleration with the position and velocity feedback, ``ControllerConfig.kick_kp`` and
``kick_kd``) with the one its solution gives (``J q_dd + Jdot v`` of the sole frame), and notes which of the
QP's inequalities hold with equality: the motors' stall torque and torque-speed line (by limb), the support
sole's wrench cone (CoP, friction, yaw moment) and the joints' acceleration bounds (position and velocity
limits, by limb). A tick *falls short* where the QP gives the foot less than ``--short`` [m/s^2] of what it
asks, horizontally.

``--flat-foot`` asks the QP for the plan's flat foot at every tick instead of the target at the kicking ankle's
roll stop (:mod:`nao_kick.controller.ankle_stop`). Prints the falls, the successful kicks and the error p95s, and
for the kicks with and without a strike window: the kicks, the speed error (median, p95), the foot's
horizontal speed at the touch over the planned one (median), the share of kicks with a tick that falls short,
the horizontal path error at the touch (median, p95), and in the ticks that fall short, how often each limit
holds. docs/results.md, *Speed error: the kicks without a strike window*.
"""

from __future__ import annotations

import argparse
import multiprocessing
import sys
from collections import Counter
from pathlib import Path

import numpy as np

from nao_kick.controller import ControllerConfig
from nao_kick.outcome import capped_errors
from nao_kick.planner import KickPlan, PlannerConfig

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import coverage  # noqa: E402  (beside the benchmark, not a package)

#: Where a joint belongs, by the start of its name.
_LIMBS = (("Head", "head"), ("LShoulder", "arms"), ("LElbow", "arms"), ("LWrist", "arms"), ("RShoulder", "arms"),
          ("RElbow", "arms"), ("RWrist", "arms"))  # fmt: skip


def limb(joint: str, kick_foot: str) -> str:
    """``arms`` or ``head`` for a joint, else its leg and its name, e.g. ``support leg HipRoll``.

    The shared hip yaw-pitch motor counts as the support leg's.
    """
    for prefix, limb in _LIMBS:
        if joint.startswith(prefix):
            return limb
    leg = "support" if joint == "LHipYawPitch" or joint[0] != kick_foot[0].upper() else "kicking"
    return f"{leg} leg {joint[1:]}"


def active_limits(cmd, joint_names: tuple[str, ...], kick_foot: str, tol: float = 1e-7) -> set[str]:
    """The QP's inequalities of a tick's solution that hold with equality, named by kind and limb."""
    wbc = cmd.qp
    rows, lower, upper, sense = wbc.constraints
    x = np.concatenate([cmd.accelerations, *(cmd.wrenches[s] for s in wbc.support)])
    value = np.concatenate([x, rows @ x])
    tight = (sense == 0) & ((np.abs(value - upper) < tol) | (np.abs(value - lower) < tol))
    motors = [n for n in joint_names if n != "RHipYawPitch"]
    n, half = wbc.n_variables, wbc.n_two_sided // 2
    out = set()
    for i in np.flatnonzero(tight):
        if 6 <= i < wbc.nv:
            out.add(f"joint acceleration bound: {limb(joint_names[i - 6], kick_foot)}")
        elif i >= n:
            r = i - n
            if r < wbc.n_two_sided:
                kind = "stall torque" if r < half else "torque-speed line"
                out.add(f"{kind}: {limb(motors[r % half], kick_foot)}")
            else:
                out.add("support sole's wrench cone")
    return out


def trace_kick(sim, request, short: float) -> dict:
    """Kick ``request`` and trace the QP's kick-foot task from lift-off to the first touch."""
    sim.reset(request)
    engine = sim.engine
    names = engine.controller.robot.joint_names
    shortfall_ticks, limits = 0, Counter()
    error = None
    while not sim.done and not sim.metrics.ball_touched:
        k = engine.tick
        ref = engine.reference(k)
        sim.apply(sim.baseline())
        cmd = engine.last_command
        if ref.kick_frame is None or cmd is None or not isinstance(engine.plan, KickPlan):
            continue  # double support, or a step before the kick
        error = float(np.hypot(*(ref.kick_position - cmd.terms.frames[ref.kick_frame].placement.translation)[:2]))
        jac, asked = cmd.qp.tasks["kick"]  # J q_dd = asked: the plan's acceleration with its PD, less the drift
        if np.hypot(*(asked - jac @ cmd.accelerations)[:2]) > short:
            shortfall_ticks += 1
            limits.update(active_limits(cmd, names, engine.plan.kick_foot))
    while not sim.done:
        sim.apply(sim.baseline())
    result = sim.result()
    outcome = sim.metrics.outcome(sim)
    errors = capped_errors(outcome)
    speed = np.hypot(*result["impact_velocity"][:2]) if result.get("impact_velocity") else None
    planned = np.hypot(*result["planned_impact_velocity"][:2]) if result.get("planned_impact_velocity") else None
    return {
        "window": bool(sim.plan.window_steps[0] > 0),
        "fell": bool(outcome.fell),
        "touched": bool(outcome.touched),
        "speed_error_pct": 100 * errors[1] if outcome.touched else None,
        "direction_error_deg": errors[0] if outcome.touched else None,
        "success": bool(outcome.success()),
        "foot_ratio": speed / planned if speed is not None and planned else None,
        "path_error_mm": None if error is None else 1e3 * error,
        "shortfall_ticks": shortfall_ticks,
        "limits": dict(limits),
    }  # fmt: skip


def _trace_all(job: tuple[list, float, float | None]) -> list[dict]:
    """Trace ``requests`` in one simulation (``ControllerConfig.ankle_stop_margin`` as given)."""
    from nao_kick.controller import ControllerConfig
    from nao_kick_env.config import RunnerConfig
    from nao_kick_env.runner import KickSimulation

    requests, short, margin = job
    sim = KickSimulation(RunnerConfig(controller=ControllerConfig(ankle_stop_margin=margin)))
    return [trace_kick(sim, request, short) for request in requests]


def _pct(values: list, q: float, digits: int = 1) -> str:
    values = [v for v in values if v is not None]
    return f"{np.percentile(values, q):.{digits}f}" if values else "-"


def main(argv: list[str] | None = None) -> int:
    """Print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--requests", type=int, default=300, help="the first N of the 2000 draws (default 300)")
    ap.add_argument("--workers", type=int, default=2, help="processes to kick in")
    ap.add_argument("--short", type=float, default=2.0, help="a tick falls short by more than this [m/s^2]")
    flat = "the plan's flat foot as the orientation target at every tick (ControllerConfig.ankle_stop_margin None)"
    ap.add_argument("--flat-foot", action="store_true", help=flat)
    args = ap.parse_args(argv)
    margin = None if args.flat_foot else ControllerConfig().ankle_stop_margin
    cases = coverage.uniform_cases(2000, np.random.default_rng(0))[: args.requests]
    config = PlannerConfig()
    planned = [c for c in cases if coverage.plan_case(c, config)["planned"]]
    requests = [coverage.request_of(c) for c in planned]
    jobs = [(requests[w :: args.workers], args.short, margin) for w in range(args.workers)]
    with multiprocessing.get_context("spawn").Pool(args.workers) as pool:
        done = pool.map(_trace_all, jobs)
    traces: list[dict] = [{}] * len(requests)
    for w, part in enumerate(done):
        traces[w :: args.workers] = part
    target = "the flat foot" if margin is None else f"the ankle's stop less {margin} rad"
    print(f"the first {len(cases)} of 2000 uniform workspace draws (seed 0), nominal model: {len(requests)} kicked")
    touched = [t for t in traces if t["touched"]]
    direction = _pct([t["direction_error_deg"] for t in touched], 95)
    speed = _pct([t["speed_error_pct"] for t in touched], 95)
    print(
        f"foot target {target}: fell {sum(t['fell'] for t in traces)}, successful {sum(t['success'] for t in traces)}"
        f", direction error p95 {direction} deg, speed error p95 {speed} %\n"
    )
    print(
        f"| strike window | kicks | fell | speed error median / p95 [%] | foot speed at the touch / planned, median "
        f"| kicks with a tick short by > {args.short:g} m/s^2 | path error at the touch median / p95 [mm] |"
    )
    print("| --- " * 7 + "|")
    for window in (True, False):
        rows = [t for t in traces if t["window"] == window and t["touched"]]
        errors = [t["speed_error_pct"] for t in rows]
        short = sum(t["shortfall_ticks"] > 0 for t in rows)
        print(
            f"| {'with' if window else 'without'} | {len(rows)} | {sum(t['fell'] for t in rows)} | "
            f"{_pct(errors, 50)} / {_pct(errors, 95)} | {_pct([t['foot_ratio'] for t in rows], 50, 2)} | "
            f"{short} ({100 * short / max(len(rows), 1):.0f} %) | "
            f"{_pct([t['path_error_mm'] for t in rows], 50)} / {_pct([t['path_error_mm'] for t in rows], 95)} |"
        )
    ticks = sum(t["shortfall_ticks"] for t in traces)
    limits = Counter()
    for t in traces:
        limits.update(t["limits"])
    print(f"\nin the {ticks} ticks that fall short (of {len(traces)} kicks), the limits that hold with equality:\n")
    print("| limit | ticks | share |")
    print("| --- | --- | --- |")
    for name, count in limits.most_common():
        print(f"| {name} | {count} | {100 * count / max(ticks, 1):.0f} % |")
    small = [t["speed_error_pct"] for t in traces if t["touched"] and t["shortfall_ticks"] == 0]
    large = [t["speed_error_pct"] for t in traces if t["touched"] and t["shortfall_ticks"] > 0]
    print(f"\nspeed error p95: kicks without a short tick {_pct(small, 95)} % ({len(small)}), "
          f"with {_pct(large, 95)} % ({len(large)})")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
