"""The residual's gain across training seeds: the t interval over seeds and the aggregation of paired results."""

from __future__ import annotations

import json

import numpy as np
import pytest

from eval import seeds


def test_across_seeds_is_the_student_t_interval():
    r = seeds.across_seeds([1.0, 2.0, 4.0])
    sd = np.std([1.0, 2.0, 4.0], ddof=1)
    assert r["mean"] == pytest.approx(7 / 3)
    assert r["ci95"][1] - r["mean"] == pytest.approx(4.303 * sd / np.sqrt(3))
    assert np.isnan(seeds.across_seeds([1.0])["ci95"][0])


def _paired(shift: float) -> dict:
    metric = {"mean": shift, "ci95": [shift - 0.1, shift + 0.1], "significant": abs(shift) > 0.1}
    return {c: {m: dict(metric) for m in seeds.METRICS} | {"episodes": 10} for c in ("nominal", "pushed")}


def test_main_aggregates_stored_benchmarks(tmp_path):
    out = tmp_path / "seeds"
    for name, shift in (("runA", -0.3), ("runB", -0.1), ("runC", 0.1)):
        d = out / name
        d.mkdir(parents=True)
        (d / "paired.json").write_text(json.dumps(_paired(shift)))
        want = {
            "policy": str(tmp_path / name),
            "episodes": 10,
            "seed": 5,
            "conditions": ["nominal", "pushed"],
            "steps": True,
        }
        (d / "meta.json").write_text(json.dumps(want))
    argv = ["--policies", *(str(tmp_path / n) for n in ("runA", "runB", "runC")), "--episodes", "10",
            "--seed", "5", "--out", str(out), "--conditions", "nominal", "pushed"]  # fmt: skip
    assert seeds.main(argv) == 0  # the stored benchmarks are used: no run directory exists
    agg = json.loads((out / "seeds.json").read_text())
    assert set(agg) == {"nominal", "pushed"}
    assert agg["pushed"]["fell"]["across"]["mean"] == pytest.approx(-0.1)
    assert list(agg["pushed"]["fell"]["per_seed"]) == ["runA", "runB", "runC"]
    assert "**-0.300**" in (out / "seeds.md").read_text() and (out / "seeds.png").stat().st_size > 0
