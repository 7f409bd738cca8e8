"""The README's Python examples run as written and print sane figures; the packages export their API lightly."""

from __future__ import annotations

import contextlib
import io
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S)


def _run(code: str) -> str:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, "README.md", "exec"), {"__name__": "readme_example"})
    return out.getvalue()


def test_readme_has_the_two_examples():
    assert len(EXAMPLES) == 2
    assert all(len(code.strip().splitlines()) <= 14 for code in EXAMPLES)


def test_readme_plan_and_run_example():
    out = _run(EXAMPLES[0])
    foot, impact, samples = re.search(
        r"(left|right) foot, impact ([\d.]+) s after lift-off, (\d+) samples", out
    ).groups()
    assert foot == "right" and 0.05 < float(impact) < 1.0 and 50 < int(samples) < 400
    speed, direction = re.search(r"fell False, ball ([\d.]+) m/s at (-?[\d.]+) deg", out).groups()
    assert abs(float(speed) - 1.0) < 0.2 and abs(float(direction)) < 5.0


def test_readme_own_loop_example():
    out = _run(EXAMPLES[1])
    ticks, failures, speed = re.search(r"(\d+) ticks, (\d+) QP failures, ball ([\d.]+) m/s", out).groups()
    assert int(ticks) > 100 and int(failures) == 0 and abs(float(speed) - 1.0) < 0.2


@pytest.mark.parametrize("package", ["nao_kick", "nao_kick_env"])
def test_every_export_resolves(package):
    module = __import__(package)
    for name in module.__all__:
        assert getattr(module, name).__doc__, f"{package}.{name} has no docstring"
    assert set(module.__all__) <= set(dir(module))
    with pytest.raises(AttributeError):
        module.no_such_name  # noqa: B018


def test_importing_the_packages_loads_nothing_heavy():
    code = (
        "import sys, nao_kick, nao_kick.planner, nao_kick_env\n"
        "heavy = [m for m in ('pinocchio', 'mujoco', 'torch', 'nao_kick.kick') if m in sys.modules]\n"
        "assert not heavy, heavy\n"
        "from nao_kick import KickEngine\n"
        "assert 'pinocchio' in sys.modules and 'mujoco' not in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)
