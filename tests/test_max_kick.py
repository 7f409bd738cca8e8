"""The strength benchmark (``benchmarks/max_kick.py``): the speed it reports is the fastest one planned."""

from __future__ import annotations

import json

import pytest

from nao_kick.planner import InfeasibleRequest, PlannerError, plan_step_kick


@pytest.fixture(scope="module")
def max_kick(load_benchmark):
    return load_benchmark("max_kick")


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


def test_the_robustness_benchmark_kicks_nine_tenths_of_the_strength_under_drawn_mismatches(
    load_benchmark, tmp_path, capsys, monkeypatch
):
    """``max_kick_robustness.py`` kicks each direction's request at 90 % of its strength, at the place and with the
    foot of the strength, once per episode, each episode with its own drawn mismatch, and counts every episode."""
    bench = load_benchmark("max_kick_robustness")
    strength = {"speed_mps": 1.0, "ball_speed_mps": 0.97, "place": [0.2, -0.055], "stepped": False, "kicks_tried": 1}
    row = {"foot": "right", "direction_deg": 0, "planned_mps": 1.0, "binding_limit": None, "kicked": strength}
    (tmp_path / "max_kick.json").write_text(json.dumps([row]))
    seen = []
    reset = bench.NaoKickEnv.reset

    def recording_reset(self, *, seed=None, options=None):
        out = reset(self, seed=seed, options=options)
        seen.append((options["request"], self.mismatch.latency_s, tuple(self.mismatch.friction_scale)))
        return out

    monkeypatch.setattr(bench.NaoKickEnv, "reset", recording_reset)
    assert bench.main(["--strength", str(tmp_path), "--episodes", "3"]) == 0
    assert len(seen) == 3
    for request, _, _ in seen:
        assert request.foot == "right" and list(request.ball[:2]) == [0.2, -0.055]
        assert request.velocity[0] == pytest.approx(0.9) and request.velocity[1] == pytest.approx(0.0)
    assert len({friction for _, _, friction in seen}) == 3  # a mismatch drawn per episode
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("| right | +0 |"))
    kicked, refused = (int(c) for c in line.split("|")[4:6])
    assert kicked + refused == 3
