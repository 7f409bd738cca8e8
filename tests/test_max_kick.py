"""The strength benchmark (``benchmarks/max_kick.py``): the speed it reports is the fastest one planned."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from nao_kick.planner import InfeasibleRequest, PlannerError, plan_step_kick

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def max_kick():
    spec = importlib.util.spec_from_file_location("max_kick_benchmark", BENCHMARKS / "max_kick.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_reported_strength_is_planned_and_the_next_speed_is_not(max_kick, tmp_path):
    """Forward with the right foot and 45 deg outward with the left: the reported speed is planned at the place
    recorded, 0.1 m/s more is refused at every place, by the limit reported at the place of the fastest."""
    assert (
        max_kick.main(["--plan-only", "--feet", "right", "left", "--directions", "0", "45", "--out", str(tmp_path)])
        == 0
    )
    rows = json.loads((tmp_path / "max_kick.json").read_text())
    assert len(rows) == 4 and (tmp_path / "max_kick.png").stat().st_size > 0
    for row in rows:
        foot, direction, top = row["foot"], row["direction_deg"], row["planned_mps"]
        assert top is not None and top >= 0.7
        planned, _ = max_kick.planned_speeds(foot, direction)
        speed, place = planned[-1]
        assert speed == top
        plan_step_kick(
            max_kick.request(foot, direction, speed, place), max_kick.CONFIG
        )  # planned there: raises otherwise
        for p in max_kick.PLACES:
            with pytest.raises(PlannerError):
                plan_step_kick(max_kick.request(foot, direction, round(top + 0.1, 2), p), max_kick.CONFIG)
        with pytest.raises(InfeasibleRequest) as exc:
            plan_step_kick(max_kick.request(foot, direction, round(top + 0.1, 2), place), max_kick.CONFIG)
        assert exc.value.limit == row["binding_limit"]
