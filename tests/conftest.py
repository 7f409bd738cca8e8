"""Test configuration: headless rendering, and torch loaded before any GL context.

Importing torch (its triton backend) after MuJoCo has created an EGL context crashes the process on
these machines, so torch is imported first.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import torch  # noqa: E402, F401
import torch._dynamo  # noqa: E402, F401  (imports triton now, not after a GL context exists)
