"""Calibrate the impact model's gain tables over the workspace, and report the speed error it leaves.

Usage::

    python benchmarks/coverage.py --samples 3000 --seed 1 --kick --out DIR   # kick the workspace
    python -m studies.impact_tables DIR [DIR ...] [--fit]

Reads the kicks of ``benchmarks/coverage.py --kick`` (uniform draws over the workspace, foot ``auto``: every
planned request kicked in MuJoCo, a refused one counted there) and prints the ball's speed error (median and
p95 of ``|ball / requested - 1|``, over the kicks that touched the ball) per kicking foot and strike surface,
per outward-angle bin (``side * angle``, the kick direction from the kicking foot's forward axis towards its
outer side), per requested-speed bin and overall; and the medians of the foot's measured speed at the first
contact over the planned one and of the ball's speed over the foot's, which tell the foot's tracking apart
from the ball's contact; and the ball's direction error (p95) and its outward deflection (median of
``side * (ball direction - requested)``: + where the ball leaves more outward than asked).

With ``--fit`` it also prints the next estimate of the gain table (:mod:`nao_kick.planner.impact`) on the
configured knots. Each kick gives the gain it needed, ``ball speed / planned foot speed`` (a fixed point: the
foot's and the ball's ratios change little with the gain); each cell's gain is the median of those gains
over the kicks with a strike window weighted by the cell's bilinear-interpolation weight; the factors are the
cells' gains over the configured ``ball_speed_gain`` (the table's scale). ``gain_factor_no_window`` is the
median over the kicks without a strike window of their needed gain over the table's. The direction offsets
(``direction_offsets_deg``) are the weighted medians of the outward deflection from the aimed direction over
the kicks with a window (a run with ``--one-gain`` aims along the request; any other, with the default
offsets). Fit on one seed's kicks and check on another's.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

from nao_kick.outcome import angle_difference_deg
from nao_kick.planner import PlannerConfig
from nao_kick.planner.impact import direction_offset_deg, impact_gain, interpolate

#: Bin width of the outward angle [deg] and the requested-speed bins' edges [m/s] of the report.
ANGLE_BIN_DEG = 15.0
SPEED_EDGES = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0)


def kicks(paths: list[Path]) -> list[dict]:
    """The kicked records of ``coverage.json`` files (or their folders) that touched the ball.

    Each with ``outward_deg`` (outward angle [deg]), ``needed_gain`` (ball / planned foot speed) and
    ``window`` (whether the plan had a strike window) added.
    """
    out = []
    for path in paths:
        path = path / "coverage.json" if path.is_dir() else path
        data = json.loads(path.read_text())
        aimed = "--one-gain" not in data.get("command", "")  # else planned along the request
        cfg = PlannerConfig()
        for r in data["records"]:
            if not (r["kicked"] and r.get("ball_touched") and r.get("planned_foot_speed_mps")):
                continue
            side = 1.0 if r["kick_foot"] == "left" else -1.0
            a = np.radians(r["direction_deg"])
            outward = float(np.degrees(np.arctan2(side * np.sin(a), np.cos(a))))
            need = r["ball_speed_mps"] / r["planned_foot_speed_mps"]
            deflection = side * angle_difference_deg(r["ball_direction_deg"], r["direction_deg"])
            offset = direction_offset_deg(cfg, [np.cos(a), np.sin(a), 0.0], side) if aimed else 0.0
            out.append(
                r | {"outward_deg": outward, "needed_gain": need, "window": _window(r), "deflection_deg": deflection}
                | {"aim_offset_deg": offset}
            )  # fmt: skip
    return out


def _window(record: dict) -> bool | None:
    """Whether the kick's plan had a strike window (``None``: not recorded)."""
    steps = record.get("window_steps")
    return None if steps is None else steps[0] > 0


def row(name: str, rs: list[dict]) -> str:
    """One Markdown row of a group of kicks.

    Its columns: kicks, speed error median and p95 [%], ball / requested, foot / planned, ball / foot,
    direction error p95 [deg], outward deflection median [deg].
    """
    err = [abs(r["ball_speed_mps"] / r["speed_mps"] - 1.0) * 100 for r in rs]
    ratio = np.median([r["ball_speed_mps"] / r["speed_mps"] for r in rs])
    foot = [r["foot_speed_mps"] / r["planned_foot_speed_mps"] for r in rs if r.get("foot_speed_mps")]
    ball = [r["ball_speed_mps"] / r["foot_speed_mps"] for r in rs if r.get("foot_speed_mps")]
    direction = [abs(r["deflection_deg"]) for r in rs]
    return (
        f"| {name} | {len(rs)} | {np.median(err):.1f} | {np.percentile(err, 95):.1f} | {ratio:.3f} | "
        f"{np.median(foot):.3f} | {np.median(ball):.3f} | {np.percentile(direction, 95):.1f} | "
        f"{np.median([r['deflection_deg'] for r in rs]):+.1f} |"
    )


def report(rs: list[dict]) -> str:
    """The Markdown tables of the speed error per surface, outward-angle bin, speed bin, window and overall."""
    head = (
        "| kicks | speed error median [%] | p95 [%] | ball / requested | foot / planned | ball / foot "
        "| direction error p95 [deg] | outward deflection median [deg] |"
    )
    lines = []
    titles = ("kicking foot, surface", "outward angle [deg]", "requested speed [m/s]", "strike window")
    groups: list[tuple[str, dict]] = [(t, {}) for t in titles]
    for r in rs:
        groups[0][1].setdefault(f"{r['kick_foot']} {r.get('surface') or 'toe'}", []).append(r)
        lo = ANGLE_BIN_DEG * np.floor(min(r["outward_deg"], 90.0 - 1e-9) / ANGLE_BIN_DEG)
        groups[1][1].setdefault(lo, []).append(r)
        i = int(np.clip(np.searchsorted(SPEED_EDGES, r["speed_mps"], side="right") - 1, 0, len(SPEED_EDGES) - 2))
        groups[2][1].setdefault(i, []).append(r)
        groups[3][1].setdefault({True: "with", False: "without", None: "not recorded"}[r["window"]], []).append(r)
    for title, bins in groups:
        lines += [f"| {title} {head}", "| --- " * 9 + "|"]
        for key in sorted(bins):
            if title.startswith("outward"):
                name = f"[{key:+.0f}, {key + ANGLE_BIN_DEG:+.0f})"
            elif title.startswith("requested"):
                name = f"{SPEED_EDGES[key]:.1f}-{SPEED_EDGES[key + 1]:.1f}"
            else:
                name = key
            lines.append(row(name, bins[key]))
        lines.append("")
    lines += [f"| all {head}", "| --- " * 9 + "|", row("all", rs)]
    return "\n".join(lines)


def _weights(knots: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    """Linear-interpolation weight of each knot for each ``x``: ``(len(x), len(knots))``."""
    eye = np.eye(len(knots))
    return np.stack([np.interp(x, knots, eye[k]) for k in range(len(knots))], axis=1)


def _weighted_median(values: np.ndarray, weights: np.ndarray) -> float | None:
    if weights.sum() <= 0.0:
        return None
    order = np.argsort(values)
    c = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(c, 0.5 * c[-1])])


def _fill_nearest(values: np.ndarray, default: float) -> np.ndarray:
    """``values`` (1-D) with each NaN replaced by the nearest filled entry (the lower one on a tie).

    ``default`` fills every entry where none is filled.
    """
    out = values.copy()
    filled = np.flatnonzero(~np.isnan(values))
    for i in np.flatnonzero(np.isnan(values)):
        out[i] = values[filled[np.argmin(abs(filled - i))]] if len(filled) else default
    return out


def fit(rs: list[dict], cfg: PlannerConfig, min_weight: float = 5.0, held: int = 0) -> dict:
    """The fitted ``gain_factors`` on ``cfg``'s knots and ``ball_speed_gain`` (see the module docstring).

    A cell with less than ``min_weight`` of kicks takes the nearest filled cell's gain along the angle. The
    first ``held`` speed columns are ``cfg``'s, not fitted: a column at a faster knot is fitted on kicks faster
    than the ones the slower columns were fitted on, without changing the table below it.
    """
    bare = [r for r in rs if r["window"] is False]
    rs = [r for r in rs if r["window"] is not False]
    wa = _weights(cfg.gain_angle_knots_deg, np.array([r["outward_deg"] for r in rs]))
    ws = _weights(cfg.gain_speed_knots_mps, np.array([r["speed_mps"] for r in rs]))
    need = np.array([r["needed_gain"] for r in rs])
    na, ns = wa.shape[1], ws.shape[1]
    gain = np.full((na, ns), np.nan)
    for i in range(na):
        for j in range(ns):
            w = wa[:, i] * ws[:, j]
            if w.sum() >= min_weight:
                gain[i, j] = _weighted_median(need, w)
    for j in range(ns):
        gain[:, j] = _fill_nearest(gain[:, j], cfg.ball_speed_gain)
    g0 = cfg.ball_speed_gain
    factors = tuple(
        tuple(mine[:held]) + tuple(round(float(v / g0), 3) for v in r[held:])
        for mine, r in zip(cfg.gain_factors, gain, strict=True)
    )
    table = replace(cfg, gain_factors=factors)
    sides = [1.0 if r["kick_foot"] == "left" else -1.0 for r in bare]
    vs = [
        [
            r["speed_mps"] * np.cos(np.radians(r["direction_deg"])),
            r["speed_mps"] * np.sin(np.radians(r["direction_deg"])),
        ]
        for r in bare
    ]
    no_window = (
        np.median([r["needed_gain"] / impact_gain(table, v, s) for r, v, s in zip(bare, vs, sides, strict=True)])
        if bare
        else 1.0
    )
    wd = _weights(cfg.direction_angle_knots_deg, np.array([r["outward_deg"] for r in rs]))
    deflection = np.array([r["deflection_deg"] + r["aim_offset_deg"] for r in rs])  # from the aim
    offsets = np.array([_weighted_median(deflection, w) if w.sum() >= min_weight else np.nan for w in wd.T])
    offsets = _fill_nearest(offsets, 0.0)
    return {
        "direction_offsets_deg": tuple(round(float(v), 1) for v in offsets),
        "straight_fast_gain": round(interpolate(cfg.gain_angle_knots_deg, gain[:, -1], 0.0), 3),
        "gain_factors": factors,
        "gain_factor_no_window": round(float(no_window), 3),
        "kicks_without_window": len(bare),
        "cell_weights": (wa.T @ ws).round(1).tolist(),
    }


def main(argv: list[str] | None = None) -> None:
    """Print the report of the given runs and, with ``--fit``, the next tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", type=Path, nargs="+", help="coverage.json files or their folders")
    ap.add_argument("--fit", action="store_true", help="print the next estimate of the tables")
    ap.add_argument("--speed-knots", type=float, nargs="+", default=None, metavar="V",
                    help="with --fit: the table's speed knots [m/s] (a knot beyond the configured ones starts from "
                    "the last column)")  # fmt: skip
    ap.add_argument("--held", type=int, default=0, metavar="K",
                    help="with --fit: keep the first K speed columns of the gain table as configured")  # fmt: skip
    args = ap.parse_args(argv)
    rs = kicks(args.runs)
    print(report(rs))
    if args.fit:
        cfg = PlannerConfig()
        if args.speed_knots:
            n = len(args.speed_knots)
            rows = tuple(tuple(r[:n]) + (r[-1],) * (n - len(r)) for r in cfg.gain_factors)
            cfg = replace(cfg, gain_speed_knots_mps=tuple(args.speed_knots), gain_factors=rows)
        print(f"\nknots: angle {cfg.gain_angle_knots_deg} deg (rows), speed {cfg.gain_speed_knots_mps} m/s")
        print(f"direction knots: {cfg.direction_angle_knots_deg} deg")
        for k, v in fit(rs, cfg, held=args.held).items():
            print(f"{k} = {v}")


if __name__ == "__main__":
    main()
