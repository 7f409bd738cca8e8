"""The kick's observable behaviour equals the stored recording bit for bit (``tests/golden``).

The recording is made with ``tools/behaviour_snapshot.py record tests/golden --benchmark`` and holds the
CLI's kick results and zero-action episodes of both environments (observations, rewards, infos). A change
that alters behaviour on purpose re-records it in the same commit and says why.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import behaviour_snapshot  # noqa: E402


@pytest.mark.slow
def test_kicks_and_episodes_equal_the_recording():
    problems = behaviour_snapshot.check(ROOT / "tests" / "golden", benchmark=False)
    assert problems == []


def test_comparison_finds_a_changed_value():
    a = {"x": [1.0, {"y": 2.0}]}
    assert behaviour_snapshot._first_difference(a, {"x": [1.0, {"y": 2.0}]}) is None
    assert behaviour_snapshot._first_difference(a, {"x": [1.0, {"y": 2.0000000001}]}) == ".x[1].y: 2.0 != 2.0000000001"
