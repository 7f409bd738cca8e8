"""The benchmark's headline tables: ``eval.report.headline_table`` and ``python -m eval.report DIR``."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from eval.report import headline_table

ROOT = Path(__file__).resolve().parents[1]


def _cell(mean, lo, hi):
    return {"mean": mean, "ci95": [lo, hi]}


def _controller(success, fall, direction, speed, tracking_m, failures):
    return {
        "requests": 14,
        "refused": 4,
        "episodes": 10,
        "success_rate": _cell(*success),
        "fall_rate": _cell(*fall),
        "ball_touched_rate": _cell(1.0, 0.7, 1.0),
        "direction_error_deg_mean": _cell(*direction),
        "direction_error_deg_p95": _cell(9.0, 8.0, 10.0),
        "speed_error_pct_mean": _cell(*speed),
        "speed_error_pct_p95": _cell(9.0, 8.0, 10.0),
        "foot_tracking_rmse_m": _cell(tracking_m, 0.0, 1.0),
        "controller_failures": failures,
    }


def _diff(mean, lo, hi, significant):
    return {"mean": mean, "ci95": [lo, hi], "significant": significant}


RESULTS = {
    "nominal": {
        "model_based": _controller((0.9, 0.6, 0.98), (0.0, 0.0, 0.28), (1.234, 1.0, 1.5), (4.0, 3.0, 5.0), 0.00166, 0),
        "residual": _controller((1.0, 0.72, 1.0), (0.1, 0.018, 0.4), (0.5, 0.4, 0.6), (2.125, 1.9, 2.5), 0.001654, 2),
    }
}
PAIRED = {
    "nominal": {
        "episodes": 10,
        "direction_error_deg": _diff(-0.734, -0.9, -0.5, True),
        "speed_error_pct": _diff(-1.875, -3.0, 0.25, False),
        "foot_tracking_rmse_m": _diff(-6e-6, -3e-5, 1.6e-5, False),
        "fell": _diff(0.1, 0.0, 0.3, False),
        "success": _diff(0.1, -0.1, 0.3, False),
    }
}

HEADER = (
    "| condition | controller | refused | success | falls | direction error [deg] | speed error [%] | "
    "foot tracking rmse [mm] | controller failures |\n"
    "| --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
)
ROWS = (
    "| nominal | model-based | 4 / 14 | 0.900 [0.600, 0.980] | 0.000 [0.000, 0.280] | 1.23 [1.00, 1.50] | "
    "4.00 [3.00, 5.00] | 1.66 | 0 |\n"
    "| nominal | residual | 4 / 14 | 1.000 [0.720, 1.000] | 0.100 [0.018, 0.400] | 0.50 [0.40, 0.60] | "
    "2.12 [1.90, 2.50] | 1.65 | 2 |\n"
)
PAIRED_TABLE = (
    "\n"
    "| condition: residual - model-based | episodes | speed error [%] | direction error [deg] | "
    "foot tracking rmse [mm] | success | falls |\n"
    "| --- | --- | --- | --- | --- | --- | --- |\n"
    "| nominal | 10 | -1.88 [-3.00, +0.25] | **-0.73** [-0.90, -0.50] | -0.006 [-0.030, +0.016] | "
    "+0.100 [-0.100, +0.300] | +0.100 [+0.000, +0.300] |\n"
)


def test_headline_table_of_a_hand_made_result():
    assert headline_table(RESULTS) == HEADER + ROWS
    assert headline_table(RESULTS, {}) == HEADER + ROWS
    assert headline_table(RESULTS, PAIRED) == HEADER + ROWS + PAIRED_TABLE


def _numbers(cell: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+\.?\d*", cell)]


@pytest.mark.slow
def test_report_cli_prints_the_shipped_results():
    out = subprocess.run([sys.executable, "-m", "eval.report", "eval/results"], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout  # fmt: skip
    results = json.loads((ROOT / "eval" / "results" / "results.json").read_text())
    paired = json.loads((ROOT / "eval" / "results" / "paired.json").read_text())
    assert out == headline_table(results, paired)
    labels = {"model-based": "model_based", "residual": "residual"}
    rows = [line.split(" | ") for line in out.splitlines() if line.startswith("| ") and "---" not in line]
    checked = 0
    for cells in rows:
        condition, controller = cells[0].lstrip("| "), cells[1]
        if controller not in labels:
            continue
        r = results[condition][labels[controller]]
        columns = (("success_rate", 1.0, 3), ("fall_rate", 1.0, 3), ("direction_error_deg_mean", 1.0, 2),
                   ("speed_error_pct_mean", 1.0, 2))  # fmt: skip
        assert cells[2] == f"{r['refused']} / {r['requests']}"
        for cell, (key, scale, decimals) in zip(cells[3:7], columns, strict=True):
            want = [r[key]["mean"], *r[key]["ci95"]]
            for got, w in zip(_numbers(cell), want, strict=True):
                assert abs(got - w * scale) <= 0.5 * 10**-decimals + 1e-12, (condition, controller, key)
        assert abs(float(cells[7]) - 1e3 * r["foot_tracking_rmse_m"]["mean"]) <= 0.005 + 1e-12
        assert int(cells[8].rstrip(" |")) == r["controller_failures"]
        checked += 1
    assert checked == sum(len(v) for v in results.values()) == 6  # three conditions, two controllers


def test_task_sets_of_the_benchmark():
    """The benchmark's two task sets raise a refusal instead of drawing again; an unknown one is an error."""
    from eval.episodes import task_config

    ws, nat = task_config("workspace"), task_config("natural")
    assert ws.placement == "workspace" and ws.foot == "auto" and ws.direction_deg == (-90.0, 90.0)
    assert nat.placement == "natural" and nat.foot == "both" and nat.direction_deg == (-45.0, 45.0)
    assert ws.max_retries == nat.max_retries == 0
    with pytest.raises(ValueError, match="tasks"):
        task_config("everything")
