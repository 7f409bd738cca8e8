"""Test configuration: headless rendering, and torch loaded before any GL context.

Importing torch (its triton backend) after MuJoCo has created an EGL context crashes the process on
these machines, so torch is imported first.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import functools  # noqa: E402
import importlib.util  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
import torch  # noqa: E402, F401
import torch._dynamo  # noqa: E402, F401  (imports triton now, not after a GL context exists)

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@functools.cache
def _load_benchmark(name: str):
    """The script ``benchmarks/<name>.py`` loaded as a module, once."""
    spec = importlib.util.spec_from_file_location(f"{name}_benchmark", BENCHMARKS / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def load_benchmark():
    """A loader of the scripts in ``benchmarks/`` (scripts, not a package): ``load_benchmark("coverage")``."""
    return _load_benchmark
