"""Coverage map of the kick: which requests of the workspace are planned, kicked without a fall, successful.

Usage::

    python benchmarks/coverage.py [--nx 4 --ny 5 --nd 13 --ns 4]             # a grid, planning only
    python benchmarks/coverage.py --samples 2000 --seed 0 --kick --out DIR  # uniform draws, every plan kicked
    python benchmarks/coverage.py --samples 2000 --seed 0 --kick --workers 2 --out DIR  # kicked in 2 processes
    python benchmarks/coverage.py --samples 2000 --seed 0 --kick-samples 300 --out DIR
    python benchmarks/coverage.py --redraw DIR                               # the table and figures again from DIR
    python benchmarks/coverage.py --samples 800 --seed 3 --speed 1.0 1.8 --kick --out DIR  # faster than the workspace

The workspace (kick frame: origin on the floor between the soles, x forward, y left; soles at y = +-0.05 m) is
the ball centre x in [0.17, 0.26] m, y in [-0.10, 0.10] m, on the floor, the ball's direction in [-90, 90] deg
and its speed in [0.3, 1.0] m/s as it leaves the foot, foot ``auto``. Every request is planned
(``nao_kick.planner.plan_step_kick``, timed: from the standing stance, or after a step of the support foot
where the stance refuses; ``--no-step``: from the stance only); a refusal (``InfeasibleRequest``) is a
result, counted by its ``.limit``.
With ``--kick`` every planned request, with ``--kick-samples K`` a random K of them, is kicked in MuJoCo with
the model-based kick on the nominal model (``nao_kick_env.runner.run_kick``; ``--workers N``: in N processes,
the same records) and its outcome measured
(``nao_kick.outcome``: fall, direction and speed error, success; the foot's measured and planned horizontal
speed at the first contact and the plan's strike window, for the impact model's calibration).

A share "kicked without a fall" or "successful" is a share of all the requests: the planned share times the
share among the kicked (the two are the same count when every plan is kicked). The direction and speed
error percentiles are over the kicked, a ball never touched counting as 90 deg and 100 %
(``nao_kick.outcome.capped_errors``); so does a plan that the simulation, planning again from the measured
stance, refuses (its limit is reported apart). Writes ``DIR/coverage.json`` (every request and its result, the
summary) and, in ``--figures`` (default ``DIR``), ``coverage_polar.png`` and ``coverage_top.png``.
"""

from __future__ import annotations

import argparse
import ast
import json
import os
import sys
import time
from collections import Counter
from dataclasses import replace
from pathlib import Path

import numpy as np

from eval.stats import wilson
from nao_kick.constants import BALL_RADIUS
from nao_kick.planner import (
    InfeasibleRequest,
    InvalidRequest,
    KickRequest,
    PlannerConfig,
    PlannerError,
    StepKick,
    plan_step_kick,
)

#: The workspace the kick must cover: ``(low, high)`` of ball x, ball y [m], direction [deg], speed [m/s].
WORKSPACE = {"x_m": (0.17, 0.26), "y_m": (-0.10, 0.10), "direction_deg": (-90.0, 90.0), "speed_mps": (0.3, 1.0)}
#: The acceptance figures: shares of the requests (all, within +-45 deg), p95 errors, median planning time.
ACCEPTANCE = {"all": 0.95, "within_45": 0.99, "direction_p95_deg": 5.0, "speed_p95_pct": 10.0, "plan_ms": 2.0}
#: Width of a direction bin of the table and the polar plot [deg].
DIRECTION_BIN_DEG = 15.0
#: Bins of the figures for uniform draws: direction, speed, ball x, ball y.
FIGURE_BINS = {"direction_deg": 12, "speed_mps": 7, "x_m": 9, "y_m": 10}


def grid_cases(nx: int, ny: int, nd: int, ns: int, foot: str = "auto") -> list[dict]:
    """The grid ball x by ball y by direction by speed over :data:`WORKSPACE`, bounds included."""
    axes = [np.linspace(*WORKSPACE[k], n) for k, n in zip(WORKSPACE, (nx, ny, nd, ns), strict=True)]
    return [
        {"x_m": float(x), "y_m": float(y), "direction_deg": float(d), "speed_mps": float(s), "foot": foot}
        for x in axes[0] for y in axes[1] for d in axes[2] for s in axes[3]
    ]  # fmt: skip


def uniform_cases(n: int, rng: np.random.Generator, foot: str = "auto", space: dict | None = None) -> list[dict]:
    """``n`` requests drawn uniformly and independently over ``space`` (default :data:`WORKSPACE`)."""
    draws = {k: rng.uniform(lo, hi, n) for k, (lo, hi) in (space or WORKSPACE).items()}
    return [{k: float(v[i]) for k, v in draws.items()} | {"foot": foot} for i in range(n)]


def request_of(case: dict) -> KickRequest:
    """The ball-form kick request of a case (ball on the floor, its velocity as it leaves the foot)."""
    a = np.radians(case["direction_deg"])
    velocity = case["speed_mps"] * np.array([np.cos(a), np.sin(a), 0.0])
    return KickRequest(ball=[case["x_m"], case["y_m"], BALL_RADIUS], velocity=velocity, foot=case["foot"])


def plan_case(case: dict, config: PlannerConfig) -> dict:
    """Plan one case and time it [ms]; the record of the case with ``planned`` and the refusal's ``limit``.

    A trajectory that fails the planner's own verification counts as refused with limit ``"verification"``.
    """
    request = request_of(case)
    limit = None
    t0 = time.perf_counter()
    try:
        plan = plan_step_kick(request, config)
    except InfeasibleRequest as exc:
        limit, plan = exc.limit, None
    except InvalidRequest:  # a bug of this tool, not a result
        raise
    except PlannerError:  # ConstraintViolation: no valid trajectory
        limit, plan = "verification", None
    ms = (time.perf_counter() - t0) * 1e3
    record = dict(case, planned=plan is not None, limit=limit, plan_time_ms=ms, kicked=False)
    if isinstance(plan, StepKick):
        record["step_offset_m"], plan = plan.offset.tolist(), plan.kick
    if plan is not None:
        record |= {"kick_foot": plan.kick_foot, "surface": getattr(plan, "surface", None) or "toe"}
    return record


def counts(records: list[dict]) -> dict:
    """Requests, planned, kicked, kicked without a fall, successful among ``records``, and the shares.

    The shares of ``no_fall`` and ``success`` are shares of all the requests, estimated as the planned share
    times the share among the kicked; ``None`` where planned requests exist but none was kicked.
    """
    c = {
        "requests": len(records),
        "planned": sum(r["planned"] for r in records),
        "stepped": sum(r["planned"] and "step_offset_m" in r for r in records),
        "fell_in_step": sum(bool((r.get("step") or {}).get("fell")) for r in records),
        "kicked": sum(r["kicked"] for r in records),
        "no_fall": sum(r["kicked"] and not r["fell"] and not r.get("kick_limit") for r in records),
        "success": sum(r["kicked"] and r["success"] for r in records),
    }
    n = c["requests"]
    shares: dict = {"planned": c["planned"] / n if n else None}
    for key in ("no_fall", "success"):
        if c["planned"] == 0:
            shares[key] = 0.0 if n else None
        else:
            shares[key] = shares["planned"] * c[key] / c["kicked"] if c["kicked"] else None
    c["share"] = shares
    c["planned_ci95"] = wilson(c["planned"], n)
    every = c["kicked"] == c["planned"]  # every plan kicked: the shares are plain rates with Wilson intervals
    c["no_fall_ci95"] = wilson(c["no_fall"], n) if every else None
    c["success_ci95"] = wilson(c["success"], n) if every else None
    return c


def _p(values: list[float], q: float) -> float | None:
    return float(np.percentile(values, q)) if values else None


def summarize(records: list[dict]) -> dict:
    """The summary of a run: counts and shares per group, refusals by limit, error and planning-time figures."""
    from coverage_kicks import feet_gap  # beside this script

    within = [r for r in records if abs(r["direction_deg"]) <= 45.0 + 1e-9]
    bins: dict[str, list] = {}
    for r in records:
        lo = DIRECTION_BIN_DEG * np.floor(r["direction_deg"] / DIRECTION_BIN_DEG)
        lo = min(lo, WORKSPACE["direction_deg"][1] - DIRECTION_BIN_DEG)
        close = ")" if lo + DIRECTION_BIN_DEG < WORKSPACE["direction_deg"][1] else "]"
        bins.setdefault(f"[{lo:+.0f}, {lo + DIRECTION_BIN_DEG:+.0f}{close}", []).append(r)
    feet: dict[str, list] = {}
    for r in records:
        if r["planned"]:
            feet.setdefault(f"{r['kick_foot']} {r['surface']}", []).append(r)
    kicked = [r for r in records if r["kicked"]]
    times = [r["plan_time_ms"] for r in records]
    planned_times = [r["plan_time_ms"] for r in records if r["planned"]]
    return {
        "all": counts(records),
        "within_45": counts(within),
        "direction_bins": {
            k: counts(v) for k, v in sorted(bins.items(), key=lambda kv: float(kv[0][1:].split(",")[0]))
        },
        "foot_surface": {k: counts(v) | {"requests_all": len(records)} for k, v in sorted(feet.items())},
        "refusals": dict(Counter(r["limit"] for r in records if not r["planned"]).most_common()),
        "kick_refusals": dict(Counter(r["kick_limit"] for r in records if r.get("kick_limit")).most_common()),
        "direction_error_p95_deg": _p([r["direction_error_deg"] for r in kicked], 95),
        "speed_error_p95_pct": _p([r["speed_error_pct"] for r in kicked], 95),
        "plan_time_ms": {"median": _p(times, 50), "p90": _p(times, 90)},
        "plan_time_planned_ms": {"median": _p(planned_times, 50), "p90": _p(planned_times, 90)},
        "feet_gap_mm": feet_gap(kicked),
    }


def _pct(share: float | None) -> str:
    return "-" if share is None else f"{100 * share:.1f} %"


def table(summary: dict, load: dict) -> str:
    """The printed report of a summary (Markdown tables)."""
    from coverage_kicks import feet_text  # beside this script

    lines = [
        "| group | requests | planned (of which after a step) | kicked | kicked without a fall | successful |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    groups = [("all", summary["all"]), ("within +-45 deg", summary["within_45"])]
    groups += [(f"direction {k}", v) for k, v in summary["direction_bins"].items()]
    for name, c in groups:
        s = c["share"]
        lines.append(
            f"| {name} | {c['requests']} | {_pct(s['planned'])} ({c['planned']}, {c['stepped']} after a step) | "
            f"{c['kicked']} | "
            f"{_pct(s['no_fall'])} ({c['no_fall']}) | {_pct(s['success'])} ({c['success']}) |"
        )
    lines += ["", "| kicking foot, surface | planned (of all requests) | kicked | without a fall | successful |"]
    lines.append("| --- | --- | --- | --- | --- |")
    for name, c in summary["foot_surface"].items():
        k = c["kicked"]
        lines.append(
            f"| {name} | {_pct(c['planned'] / c['requests_all'])} ({c['planned']}) | {k} | "
            f"{c['no_fall']} / {k} | {c['success']} / {k} |"
        )
    lines += ["", "| refused by limit | requests |", "| --- | --- |"]
    lines += [f"| {k} | {v} |" for k, v in summary["refusals"].items()]
    again = summary["kick_refusals"].items()
    lines += [f"| {k} (when kicked, planned again from the measured stance) | {v} |" for k, v in again]
    d, s = summary["direction_error_p95_deg"], summary["speed_error_p95_pct"]
    t, tp = summary["plan_time_ms"], summary["plan_time_planned_ms"]
    lines += [
        "",
        f"direction error p95 over the kicked: {'-' if d is None else f'{d:.2f} deg'}; "
        f"speed error p95: {'-' if s is None else f'{s:.1f} %'}",
        f"planning time: median {t['median']:.3f} ms, p90 {t['p90']:.3f} ms "
        f"(planned only: median {tp['median'] or float('nan'):.3f} ms, p90 {tp['p90'] or float('nan'):.3f} ms)",
        "feet over the kicks: " + feet_text(summary.get("feet_gap_mm")),
        "load average (1, 5, 15 min): " + "; ".join(f"{k} {v[0]:.2f} {v[1]:.2f} {v[2]:.2f}" for k, v in load.items()),
        "acceptance: " + acceptance(summary),
    ]
    return "\n".join(lines)


def acceptance(summary: dict) -> str:
    """One line: each acceptance figure of :data:`ACCEPTANCE` against its bound, ``ok`` or ``FAIL``.

    The shares carry their Wilson 95 % interval where every plan was kicked.
    """
    a, d, s = ACCEPTANCE, summary["direction_error_p95_deg"], summary["speed_error_p95_pct"]
    every, within = summary["all"], summary["within_45"]
    checks = [
        ("kicked without a fall", every["share"]["no_fall"], every["no_fall_ci95"], a["all"], ">="),
        ("same within +-45 deg", within["share"]["no_fall"], within["no_fall_ci95"], a["within_45"], ">="),
        ("direction p95 [deg]", d, None, a["direction_p95_deg"], "<="),
        ("speed p95 [%]", s, None, a["speed_p95_pct"], "<="),
        ("median planning [ms]", summary["plan_time_ms"]["median"], None, a["plan_ms"], "<="),
    ]
    out = []
    for name, value, ci, bound, op in checks:
        ok = value is not None and (value >= bound if op == ">=" else value <= bound)
        shown = "-" if value is None else f"{value:.3g}" + ("" if ci is None else f" [{ci[0]:.3f}, {ci[1]:.3f}]")
        out.append(f"{name} {shown} {op} {bound:g} {'ok' if ok else 'FAIL'}")
    return "; ".join(out)


def _edges(values: np.ndarray, key: str) -> np.ndarray:
    """Bin edges for ``key``: around each grid value, or :data:`FIGURE_BINS` even bins for uniform draws."""
    lo, hi = WORKSPACE[key]
    u = np.unique(np.round(values, 9))
    if len(u) > FIGURE_BINS[key] * 2 or len(u) < 2:
        return np.linspace(lo, hi, FIGURE_BINS[key] + 1)
    mid = 0.5 * (u[1:] + u[:-1])
    return np.concatenate([[u[0] - (mid[0] - u[0])], mid, [u[-1] + (u[-1] - mid[-1])]])


def binned_shares(records: list[dict], keys: tuple[str, str]) -> tuple[np.ndarray, np.ndarray, dict]:
    """Edges of ``keys`` and the planned / no-fall / success share per 2-D cell (-1 empty, NaN not kicked)."""
    va, vb = (np.array([r[k] for r in records]) for k in keys)
    ea, eb = _edges(va, keys[0]), _edges(vb, keys[1])
    ia = np.clip(np.searchsorted(ea, va, side="right") - 1, 0, len(ea) - 2)
    ib = np.clip(np.searchsorted(eb, vb, side="right") - 1, 0, len(eb) - 2)
    shares = {k: np.full((len(ea) - 1, len(eb) - 1), -1.0) for k in ("planned", "no_fall", "success")}
    cells: dict[tuple[int, int], list] = {}
    for r, a, b in zip(records, ia, ib, strict=True):
        cells.setdefault((int(a), int(b)), []).append(r)
    for (a, b), rs in cells.items():
        share = counts(rs)["share"]
        for k in shares:
            shares[k][a, b] = np.nan if share[k] is None else share[k]
    return ea, eb, shares


def draw(records: list[dict], figures: Path, label: str) -> list[Path]:
    """Write ``coverage_polar.png`` and ``coverage_top.png`` into ``figures``; returns their paths."""
    from coverage_figures import polar_figure, top_figure  # beside this script

    figures.mkdir(parents=True, exist_ok=True)
    kicked = any(r["kicked"] for r in records)
    names = ("planned", "no_fall", "success") if kicked else ("planned",)
    ed, es, sd = binned_shares(records, ("direction_deg", "speed_mps"))
    ey, ex, sp = binned_shares(records, ("y_m", "x_m"))
    cfg = PlannerConfig()
    soles = {"left": tuple(cfg.left_sole[:2]), "right": tuple(cfg.right_sole[:2])}
    return [
        polar_figure(ed, es, {k: sd[k] for k in names}, f"direction x speed, {label}", figures / "coverage_polar.png"),
        top_figure(ey, ex, {k: sp[k] for k in names}, soles, f"ball position, {label}", figures / "coverage_top.png"),
    ]


def run(
    cases: list[dict], kick: int | None, rng: np.random.Generator, config: PlannerConfig, workers: int = 1
) -> tuple[list, dict]:
    """Plan every case, kick ``kick`` random planned ones (``None``: all) in ``workers`` processes.

    Returns ``(records, load averages)``; the planning is timed in this process, before any kicking.
    """
    load = {"start": os.getloadavg()}
    for case in cases[:5]:  # warm the planner's caches (not counted)
        plan_case(case, config)
    records = [plan_case(c, config) for c in cases]
    load["after planning"] = os.getloadavg()
    planned = [i for i, r in enumerate(records) if r["planned"]]
    if kick != 0 and planned:
        from coverage_kicks import kick_records  # beside this script

        chosen = planned if kick is None or kick >= len(planned) else sorted(rng.choice(planned, kick, replace=False))
        chosen = [int(i) for i in chosen]
        kicked = kick_records([records[i] for i in chosen], [request_of(records[i]) for i in chosen], config, workers)
        for i, record in zip(chosen, kicked, strict=True):
            records[i] = record
        load["after kicking"] = os.getloadavg()
    return records, load


def main(argv: list[str] | None = None) -> int:
    """Command line entry point."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for name, n in (("--nx", 4), ("--ny", 5), ("--nd", 13), ("--ns", 4)):
        ap.add_argument(name, type=int, default=n, help=f"grid points of {name[2:]} (default {n})")
    ap.add_argument("--samples", type=int, default=None, help="draw N uniform requests instead of the grid")
    ap.add_argument("--seed", type=int, default=0, help="seed of the draws and of the kicked subset")
    ap.add_argument("--foot", choices=("left", "right", "auto"), default="auto")
    ap.add_argument("--speed", nargs=2, type=float, default=None, metavar=("LO", "HI"),
                    help="with --samples: draw the ball speed in [LO, HI] m/s instead of the workspace's")  # fmt: skip
    ap.add_argument("--kick", action="store_true", help="kick every planned request in MuJoCo")
    ap.add_argument("--kick-samples", type=int, default=None, metavar="K", help="kick K random planned requests")
    ap.add_argument("--workers", type=int, default=1, help="processes to kick in (the same records as one)")
    one = "plan with one impact gain G for every kick (the gain table flat) and along the requested direction (no"
    one += " direction offsets) instead of the calibrated model"
    ap.add_argument("--one-gain", type=float, default=None, metavar="G", help=one)
    ap.add_argument("--step", action=argparse.BooleanOptionalAction, default=True,
                    help="a step of the support foot first where the stance refuses (default: on)")  # fmt: skip
    ap.add_argument("--set", nargs="+", default=(), metavar="FIELD=VALUE",
                    help="planner settings other than the defaults, e.g. joint_speed_preferred=1.0")  # fmt: skip
    ap.add_argument("--out", type=Path, default=None, help="write coverage.json (and the figures) here")
    ap.add_argument("--figures", type=Path, default=None, help="write the PNGs here (default: --out)")
    ap.add_argument("--redraw", type=Path, default=None, metavar="DIR", help="print, draw DIR/coverage.json again")
    args = ap.parse_args(argv)
    if args.redraw is not None:
        data = json.loads((args.redraw / "coverage.json").read_text())
        print(table(summarize(data["records"]), data["load"]))
        for path in draw(data["records"], args.figures or args.redraw, data["label"]):
            print(f"wrote {path}")
        return 0
    rng = np.random.default_rng(args.seed)
    space = WORKSPACE if args.speed is None else WORKSPACE | {"speed_mps": tuple(args.speed)}
    if args.samples is not None:
        cases = uniform_cases(args.samples, rng, args.foot, space)
        label = f"{args.samples} uniform draws, seed {args.seed}"
        label += "" if args.speed is None else f", speed {args.speed[0]:g}-{args.speed[1]:g} m/s"
    else:
        cases = grid_cases(args.nx, args.ny, args.nd, args.ns, args.foot)
        label = f"grid {args.nx} x {args.ny} x {args.nd} x {args.ns}"
    kick = None if args.kick else (args.kick_samples or 0)
    t0 = time.perf_counter()
    config = PlannerConfig()
    if args.one_gain is not None:
        flat = tuple((1.0,) * len(config.gain_speed_knots_mps) for _ in config.gain_angle_knots_deg)
        config = replace(config, ball_speed_gain=args.one_gain, gain_factors=flat, gain_factor_no_window=1.0)
        config = replace(config, direction_offsets_deg=(0.0,) * len(config.direction_angle_knots_deg))
    config = replace(config, step=replace(config.step, enabled=args.step))
    for item in args.set:
        name, _, value = item.partition("=")
        config = replace(config, **{name: ast.literal_eval(value)})
    records, load = run(cases, kick, rng, config, args.workers)
    summary = summarize(records)
    print(f"{label}, foot {args.foot}, {time.perf_counter() - t0:.0f} s\n")
    print(table(summary, load))
    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
        command = " ".join(["benchmarks/coverage.py", *(sys.argv[1:] if argv is None else argv)])
        data = {"command": command, "label": label, "workspace": space, "load": load}
        data |= {"summary": summary, "records": records}
        (args.out / "coverage.json").write_text(json.dumps(data, indent=1))
        print(f"\nwrote {args.out / 'coverage.json'}")
        for path in draw(records, args.figures or args.out, label):
            print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
