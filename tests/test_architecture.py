"""The architecture the project holds itself to: one-way imports, small modules, no private names across modules."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("nao_kick", "nao_kick_env", "policies", "train", "eval", "studies", "nao_kick_cli")
#: What each layer may not import (a real robot's loop runs the bottom layer: no simulator, no learning).
FORBIDDEN = {
    "nao_kick": (
        "mujoco",
        "gymnasium",
        "stable_baselines3",
        "torch",
        "onnx",
        "onnxruntime",
        "nao_kick_env",
        "policies",
        "train",
        "eval",
        "studies",
        "nao_kick_cli",
    ),  # fmt: skip
    "nao_kick_env": (
        "stable_baselines3",
        "torch",
        "onnx",
        "onnxruntime",
        "policies",
        "train",
        "eval",
        "studies",
        "nao_kick_cli",
    ),  # fmt: skip
}


def _python_files(package: str) -> list[Path]:
    return sorted((ROOT / package).rglob("*.py"))


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_layers_import_only_downwards(package):
    """Each module of a layer, imported alone in a fresh interpreter, loads nothing of the layers above it."""
    modules = [
        ".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__") for p in _python_files(package)
    ]
    code = (
        "import importlib, sys\n"
        f"bad = {{}}\nfor name in {modules!r}:\n"
        "    before = set(sys.modules)\n"
        "    importlib.import_module(name)\n"
        f"    hit = [m for m in {FORBIDDEN[package]!r} if m in sys.modules]\n"
        "    if hit: bad[name] = hit; break\n"
        "assert not bad, bad\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_no_import_statement_reaches_up_a_layer(package):
    """Not even inside a function: no import statement of a layer names a package above it."""
    above = {m for m in FORBIDDEN[package] if m in PACKAGES}
    found = []
    for p in _python_files(package):
        for node in ast.walk(ast.parse(p.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [node.module]
            found += [f"{p.relative_to(ROOT)}: {n}" for n in names if n.split(".")[0] in above]
    assert found == []


def test_no_module_over_400_lines():
    long = {
        str(p.relative_to(ROOT)): n
        for pkg in PACKAGES
        for p in _python_files(pkg)
        if (n := len(p.read_text().splitlines())) > 400
    }
    assert long == {}


def test_no_private_name_is_imported_across_modules():
    found = []
    for pkg in (*PACKAGES, "tests", "benchmarks", "tools"):
        for p in _python_files(pkg):
            for node in ast.walk(ast.parse(p.read_text())):
                if isinstance(node, ast.ImportFrom):
                    found += [f"{p.relative_to(ROOT)}: {node.module}.{a.name}" for a in node.names if a.name[0] == "_"]
    assert found == []


def test_ruff_check_and_format_are_clean():
    ruff = Path(sys.executable).with_name("ruff")
    for args in (["check", "."], ["format", "--check", "."]):
        done = subprocess.run([str(ruff), *args], cwd=ROOT, capture_output=True, text=True)
        assert done.returncode == 0, done.stdout + done.stderr
