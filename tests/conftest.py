"""Test configuration: headless rendering, and torch loaded before any GL context.

Importing torch (its triton backend) after MuJoCo has created an EGL context crashes the process on
these machines, so torch is imported first.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import importlib.util  # noqa: E402
from pathlib import Path  # noqa: E402

import pytest  # noqa: E402
import torch  # noqa: E402, F401
import torch._dynamo  # noqa: E402, F401  (imports triton now, not after a GL context exists)

BENCHMARKS = Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="session")
def load_benchmark():
    """A loader of the scripts in ``benchmarks/`` (scripts, not a package): ``load_benchmark("coverage")``."""
    loaded = {}

    def load(name: str):
        if name not in loaded:
            spec = importlib.util.spec_from_file_location(f"{name}_benchmark", BENCHMARKS / f"{name}.py")
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            loaded[name] = module
        return loaded[name]

    return load
