"""The coverage map (``benchmarks/coverage.py``): its counts add up and what it prints is what it stores."""

from __future__ import annotations

import json
import re
from collections import Counter
from pathlib import Path

import pytest

from nao_kick.planner import InfeasibleRequest, PlannerConfig, plan_step_kick

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def coverage(load_benchmark):
    return load_benchmark("coverage")


@pytest.fixture(scope="module")
def small_run(coverage, tmp_path_factory):
    """A 3 x 3 x 3 x 1 grid (27 requests, some planned after a step); two of the plans kicked."""
    out = tmp_path_factory.mktemp("coverage")
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCHMARKS))  # the figures module beside the script
    lines: list[str] = []
    mp.setattr("builtins.print", lambda *a, **k: lines.append(" ".join(str(x) for x in a)))
    try:
        argv = ["--nx", "3", "--ny", "3", "--nd", "3", "--ns", "1", "--kick-samples", "2", "--out", str(out)]
        assert coverage.main(argv) == 0
    finally:
        mp.undo()
    return "\n".join(lines), json.loads((out / "coverage.json").read_text()), out


def test_planned_and_refused_add_up_to_the_requests(small_run):
    _, data, out = small_run
    records, summary = data["records"], data["summary"]
    assert len(records) == 27 == summary["all"]["requests"]
    planned = sum(r["planned"] for r in records)
    assert 2 < planned < len(records)  # refusals, plans and plans not kicked: the checks below check something
    assert planned + sum(summary["refusals"].values()) == len(records)
    assert all((r["limit"] is None) == r["planned"] for r in records)
    assert sum(r["kicked"] for r in records) == 2
    assert sum(summary["kick_refusals"].values()) == sum(bool(r.get("kick_limit")) for r in records)
    assert (out / "coverage_polar.png").stat().st_size > 0 and (out / "coverage_top.png").stat().st_size > 0


def test_refusals_are_grouped_by_the_limit_the_planner_raised(coverage, small_run):
    _, data, _ = small_run
    refused = [r for r in data["records"] if not r["planned"]]
    assert data["summary"]["refusals"] == dict(Counter(r["limit"] for r in refused))
    assert refused  # the grid reaches beyond what the kick can make
    for r in refused:
        with pytest.raises(InfeasibleRequest) as exc:
            plan_step_kick(coverage.request_of(r), PlannerConfig())
        assert exc.value.limit == r["limit"]


def test_the_printed_shares_are_the_counts_in_the_json(small_run):
    printed, data, _ = small_run
    records = data["records"]
    n = len(records)
    planned = sum(r["planned"] for r in records)
    kicked = [r for r in records if r["kicked"]]
    no_fall = sum(not r["fell"] and not r.get("kick_limit") for r in kicked)
    success = sum(r["success"] for r in kicked)
    stepped = sum(r["planned"] and "step_offset_m" in r for r in records)
    share = r"([\d.]+) % \((\d+)\)"
    planned_share = r"([\d.]+) % \((\d+), (\d+) after a step\)"
    row = re.search(rf"^\| all \| (\d+) \| {planned_share} \| (\d+) \| {share} \| {share} \|$", printed, re.M)
    assert row, printed
    assert [int(row[i]) for i in (1, 3, 4, 5, 7, 9)] == [n, planned, stepped, len(kicked), no_fall, success]
    assert float(row[2]) == pytest.approx(100 * planned / n, abs=0.05)
    assert float(row[6]) == pytest.approx(100 * planned / n * no_fall / len(kicked), abs=0.05)
    assert float(row[8]) == pytest.approx(100 * planned / n * success / len(kicked), abs=0.05)
    for limit, k in data["summary"]["refusals"].items():
        assert f"| {limit} | {k} |" in printed


def test_shares_of_a_kicked_subset_scale_by_the_planned_share(coverage):
    base = {"direction_deg": 0.0, "kick_limit": None}
    refused = [dict(base, planned=False, kicked=False) for _ in range(6)]
    unkicked = [dict(base, planned=True, kicked=False) for _ in range(2)]
    kicked = [dict(base, planned=True, kicked=True, fell=f, success=s) for f, s in ((False, True), (True, False))]
    c = coverage.counts(refused + unkicked + kicked)
    assert (c["requests"], c["planned"], c["kicked"], c["no_fall"], c["success"]) == (10, 4, 2, 1, 1)
    assert c["share"] == {"planned": 0.4, "no_fall": 0.2, "success": 0.2}
    assert coverage.counts(unkicked)["share"]["no_fall"] is None  # planned, none kicked: unknown, not 0


def test_kicking_in_two_processes_gives_the_records_of_one(coverage, small_run, tmp_path):
    """``--workers 2`` splits the kicks over two processes; each kick starts from its own reset, so every
    record (the planning time aside) is the one kicked in this process."""
    _, data, _ = small_run
    mp = pytest.MonkeyPatch()
    mp.syspath_prepend(str(BENCHMARKS))
    mp.setattr("builtins.print", lambda *a, **k: None)
    try:
        argv = ["--nx", "3", "--ny", "3", "--nd", "3", "--ns", "1", "--kick-samples", "2", "--out", str(tmp_path)]
        assert coverage.main([*argv, "--workers", "2"]) == 0
    finally:
        mp.undo()
    two = json.loads((tmp_path / "coverage.json").read_text())["records"]
    strip = [{k: v for k, v in r.items() if k != "plan_time_ms"} for r in data["records"]]
    assert sum(r["kicked"] for r in two) == 2
    assert [{k: v for k, v in r.items() if k != "plan_time_ms"} for r in two] == strip


def test_the_feet_report_counts_touches_and_the_worst_tracking_of_close_plans(load_benchmark):
    """``feet_gap``: feet that met count as touching; the worst tracking is taken over the plans that pass the
    support foot within 10 mm only (a kick planned 24 mm away that lands 2 cm off says nothing of the margin)."""
    kicks = load_benchmark("coverage_kicks")
    records = [
        {"feet_gap_m": -0.0017, "planned_feet_gap_m": 0.024},
        {"feet_gap_m": 0.0051, "planned_feet_gap_m": 0.0058},
        {"feet_gap_m": 0.0090, "planned_feet_gap_m": 0.0080},
        {"kicked": True},  # refused when planned again: no feet measured
    ]
    g = kicks.feet_gap(records)
    assert g["kicks"] == 3 and g["touched"] == 1 and g["closest"] == pytest.approx(-1.7)
    assert g["near"]["kicks"] == 2 and g["near"]["closest"] == pytest.approx(5.1)
    assert g["near"]["nearer"] == pytest.approx(0.7)
    assert kicks.feet_gap([{"kicked": True}]) is None
    assert "touching in 1 of 3 kicks" in kicks.feet_text(g)
